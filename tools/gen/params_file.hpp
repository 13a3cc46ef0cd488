// The model parameter file (firmware/params/hlad.params): parse, look up, update and write back.
// Host only. Shared by the code generator (paramgen), the calibration and the reports.
//
// Format, one item a line:
//   # comment                      kept as is when the file is written back
//   [section]                      a struct of its own: [road] -> params::Road kRoad
//   [model NAME]                   every model section shares struct params::Model
//   name = value  # unit | source  value is a decimal number; unit and source are required
//   name = section.name  # ...     the value of an entry defined earlier in [section] (no value lives twice)
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hlad::paramfile {

struct Entry {
  std::string name;
  double value = 0.0;
  std::string value_text;  // as written in the file (written back unchanged unless updated)
  std::string ref;         // "section.name" when the value refers to an earlier entry (one value, one place)
  std::string unit;
  std::string source;
  int line = 0;
};

struct Section {
  std::string name;  // "road", or the model's name for model sections ("HLM-A")
  bool is_model = false;
  std::vector<Entry> entries;
  int line = 0;
};

struct File {
  std::string path;
  std::vector<std::string> lines;  // the original text, for writing back
  std::vector<Section> sections;

  const Section* section(const std::string& name) const;
  Section* section(const std::string& name);
  std::vector<const Section*> models() const;
  std::optional<double> value(const std::string& section, const std::string& name) const;
};

// Parses the file; on error returns false and sets `error` to "path:line: what is wrong".
bool parse(const std::string& path, const std::string& text, File* out, std::string* error);
bool load(const std::string& path, File* out, std::string* error);

// Sets a value (and its source) in memory and in the text lines, keeping the layout.
bool set_value(File* file, const std::string& section, const std::string& name, double value,
               const std::string& source, std::string* error);
bool save(const File& file, std::string* error);

// Replaces the comment block of [section] that starts with "# TAG" (with its continuation lines,
// "#   ...") by `note` (whole comment lines), or inserts `note` after the section's header; the
// entries' line numbers follow the lines that moved.
bool set_note(File* file, const std::string& section, const std::string& tag,
              const std::vector<std::string>& note, std::string* error);

// Shortest decimal text that reads back as exactly `value`.
std::string format_value(double value);

}  // namespace hlad::paramfile
