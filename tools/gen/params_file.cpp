#include "tools/gen/params_file.hpp"

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace hlad::paramfile {
namespace {

std::string trim(const std::string& s) {
  size_t b = 0;
  size_t e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

bool parse_number(const std::string& text, double* out) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end == text.c_str() || *end != '\0') return false;
  if (!(v == v) || v > 1e300 || v < -1e300) return false;  // NaN and infinities are not values
  *out = v;
  return true;
}

std::string where(const std::string& path, int line) {
  return path + ":" + std::to_string(line) + ": ";
}

}  // namespace

const Section* File::section(const std::string& name) const {
  for (const auto& s : sections) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

Section* File::section(const std::string& name) {
  for (auto& s : sections) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

std::vector<const Section*> File::models() const {
  std::vector<const Section*> out;
  for (const auto& s : sections) {
    if (s.is_model) out.push_back(&s);
  }
  return out;
}

std::optional<double> File::value(const std::string& sec, const std::string& name) const {
  const Section* s = section(sec);
  if (!s) return std::nullopt;
  for (const auto& e : s->entries) {
    if (e.name == name) return e.value;
  }
  return std::nullopt;
}

bool parse(const std::string& path, const std::string& text, File* out, std::string* error) {
  File file;
  file.path = path;
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  std::set<std::string> section_names;
  while (std::getline(in, raw)) {
    ++line_no;
    file.lines.push_back(raw);
    const std::string line = trim(raw);
    if (line.empty() || line[0] == '#') continue;
    if (line[0] == '[') {
      if (line.back() != ']') {
        *error = where(path, line_no) + "section header needs a closing ']'";
        return false;
      }
      std::string inner = trim(line.substr(1, line.size() - 2));
      Section s;
      s.line = line_no;
      if (inner.rfind("model ", 0) == 0) {
        s.is_model = true;
        s.name = trim(inner.substr(6));
        if (s.name.empty()) {
          *error = where(path, line_no) + "model section needs a name: [model NAME]";
          return false;
        }
      } else {
        s.name = inner;
        if (!is_identifier(s.name)) {
          *error = where(path, line_no) + "section name '" + s.name + "' is not an identifier";
          return false;
        }
      }
      if (!section_names.insert(s.name).second) {
        *error = where(path, line_no) + "section '" + s.name + "' appears twice";
        return false;
      }
      file.sections.push_back(s);
      continue;
    }
    if (file.sections.empty()) {
      *error = where(path, line_no) + "entry before the first [section]";
      return false;
    }
    const size_t eq = line.find('=');
    const size_t hash = line.find('#');
    if (eq == std::string::npos || (hash != std::string::npos && hash < eq)) {
      *error = where(path, line_no) + "expected 'name = value  # unit | source'";
      return false;
    }
    if (hash == std::string::npos) {
      *error = where(path, line_no) + "missing '# unit | source' after the value";
      return false;
    }
    Entry e;
    e.line = line_no;
    e.name = trim(line.substr(0, eq));
    e.value_text = trim(line.substr(eq + 1, hash - eq - 1));
    const std::string meta = line.substr(hash + 1);
    const size_t bar = meta.find('|');
    if (bar == std::string::npos) {
      *error = where(path, line_no) + "comment must be '# unit | source'";
      return false;
    }
    e.unit = trim(meta.substr(0, bar));
    e.source = trim(meta.substr(bar + 1));
    if (!is_identifier(e.name)) {
      *error = where(path, line_no) + "'" + e.name + "' is not an identifier";
      return false;
    }
    if (!parse_number(e.value_text, &e.value)) {
      // A reference "section.name" to an entry defined earlier: the value lives in one place.
      const size_t dot = e.value_text.find('.');
      const std::string ref_sec = dot == std::string::npos ? "" : e.value_text.substr(0, dot);
      const std::string ref_name = dot == std::string::npos ? "" : e.value_text.substr(dot + 1);
      if (!is_identifier(ref_sec) || !is_identifier(ref_name)) {
        *error = where(path, line_no) + "value '" + e.value_text + "' of " + e.name +
                 " is not a number (nor a reference section.name)";
        return false;
      }
      const Section* target = file.section(ref_sec);
      const Entry* found = nullptr;
      if (target && !target->is_model) {
        for (const auto& t : target->entries) {
          if (t.name == ref_name) found = &t;
        }
      }
      if (!found) {
        *error = where(path, line_no) + e.name + " refers to " + e.value_text +
                 ", which is not defined earlier in a non-model section";
        return false;
      }
      if (!found->ref.empty()) {
        *error = where(path, line_no) + e.name + " refers to " + e.value_text + ", itself a reference";
        return false;
      }
      if (found->unit != e.unit) {
        *error = where(path, line_no) + e.name + " [" + e.unit + "] refers to " + e.value_text + " [" +
                 found->unit + "]: the units differ";
        return false;
      }
      e.value = found->value;
      e.ref = e.value_text;
    }
    if (e.unit.empty() || e.source.empty()) {
      *error = where(path, line_no) + e.name + " needs both a unit ('-' if none) and a source";
      return false;
    }
    Section& s = file.sections.back();
    for (const auto& other : s.entries) {
      if (other.name == e.name) {
        *error = where(path, line_no) + e.name + " is defined twice in [" + s.name + "] (first at line " +
                 std::to_string(other.line) + ")";
        return false;
      }
    }
    s.entries.push_back(e);
  }
  // Every model section must define the same names: they fill one struct.
  const auto models = file.models();
  for (size_t m = 1; m < models.size(); ++m) {
    const Section& a = *models[0];
    const Section& b = *models[m];
    for (const auto& e : a.entries) {
      bool found = false;
      for (const auto& f : b.entries) found = found || f.name == e.name;
      if (!found) {
        *error = where(path, b.line) + "model " + b.name + " lacks " + e.name + " (defined for " + a.name +
                 " at line " + std::to_string(e.line) + ")";
        return false;
      }
    }
    for (const auto& f : b.entries) {
      bool found = false;
      for (const auto& e : a.entries) found = found || f.name == e.name;
      if (!found) {
        *error = where(path, f.line) + f.name + " is defined for " + b.name + " but not for " + a.name;
        return false;
      }
    }
  }
  *out = std::move(file);
  return true;
}

bool load(const std::string& path, File* out, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(path, ss.str(), out, error);
}

std::string format_value(double value) {
  char buf[64];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, value);
    if (std::strtod(buf, nullptr) == value) break;
  }
  return buf;
}

bool set_value(File* file, const std::string& section, const std::string& name, double value,
               const std::string& source, std::string* error) {
  Section* s = file->section(section);
  if (!s) {
    *error = file->path + ": no section [" + section + "]";
    return false;
  }
  for (auto& e : s->entries) {
    if (e.name != name) continue;
    if (!e.ref.empty()) {
      *error = file->path + ": " + name + " in [" + section + "] refers to " + e.ref + "; set that";
      return false;
    }
    e.value = value;
    e.value_text = format_value(value);
    if (!source.empty()) e.source = source;
    std::string& line = file->lines[static_cast<size_t>(e.line - 1)];
    const size_t eq = line.find('=');
    const size_t hash = line.find('#');
    std::string value_field = " " + e.value_text;
    const size_t old_width = hash - eq - 1;
    if (value_field.size() + 2 <= old_width)
      value_field.append(old_width - value_field.size(), ' ');
    else
      value_field += "  ";
    line = line.substr(0, eq + 1) + value_field + "# " + e.unit + " | " + e.source;
    return true;
  }
  *error = file->path + ": no " + name + " in [" + section + "]";
  return false;
}

bool save(const File& file, std::string* error) {
  std::ofstream out(file.path);
  if (!out) {
    *error = file.path + ": cannot write";
    return false;
  }
  for (const auto& l : file.lines) out << l << '\n';
  return static_cast<bool>(out);
}

bool set_note(File* file, const std::string& section, const std::string& tag,
              const std::vector<std::string>& note, std::string* error) {
  Section* s = file->section(section);
  if (!s) {
    *error = file->path + ": no section [" + section + "]";
    return false;
  }
  // The section's lines: from its header to the next header (or the end).
  const size_t header = static_cast<size_t>(s->line - 1);
  size_t end = file->lines.size();
  for (const auto& other : file->sections) {
    const size_t l = static_cast<size_t>(other.line - 1);
    if (l > header && l < end) end = l;
  }
  size_t first = header + 1, count = 0;
  for (size_t i = header + 1; i < end; ++i) {
    if (trim(file->lines[i]).rfind("# " + tag, 0) != 0) continue;
    first = i;
    count = 1;
    while (first + count < end && file->lines[first + count].rfind("#   ", 0) == 0) ++count;
    break;
  }
  const auto at = file->lines.begin() + static_cast<std::ptrdiff_t>(first);
  file->lines.erase(at, at + static_cast<std::ptrdiff_t>(count));
  file->lines.insert(file->lines.begin() + static_cast<std::ptrdiff_t>(first), note.begin(), note.end());
  const int shift = static_cast<int>(note.size()) - static_cast<int>(count);
  const int after = static_cast<int>(first + count);  // 1-based line numbers beyond the old block
  for (auto& sec : file->sections) {
    if (sec.line > after) sec.line += shift;
    for (auto& e : sec.entries) {
      if (e.line > after) e.line += shift;
    }
  }
  return true;
}

}  // namespace hlad::paramfile
