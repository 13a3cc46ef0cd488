// DBC tokenizer, parser and semantic checks (see dbc.hpp for the supported subset).
#include "can_dbc/dbcgen/dbc.hpp"

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace hlad::dbc {
namespace {

enum class Tok { kIdent, kNumber, kString, kPunct, kEnd };

struct Token {
  Tok kind = Tok::kEnd;
  std::string text;
  int line = 0;
  int col = 0;  // 0 = first column of its line
};

// Splits the text into identifiers, numbers (with sign), strings and single punctuation chars.
bool tokenize(const std::string& s, const std::string& file, std::vector<Token>* out, Error* err) {
  int line = 1;
  int col = 0;
  size_t i = 0;
  auto fail = [&](const std::string& what) {
    *err = Error{file, line, what};
    return false;
  };
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      col = 0;
      ++i;
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r') {
      ++i;
      ++col;
      continue;
    }
    Token t;
    t.line = line;
    t.col = col;
    const size_t begin = i;
    if (c == '"') {
      ++i;
      std::string v;
      while (i < s.size() && s[i] != '"') {
        if (s[i] == '\\' && i + 1 < s.size()) ++i;  // \" and \\ escapes
        if (s[i] == '\n') ++line;
        v += s[i++];
      }
      if (i >= s.size()) {
        *err = Error{file, t.line, "unterminated string"};
        return false;
      }
      ++i;
      t.kind = Tok::kString;
      t.text = v;
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_')) ++i;
      t.kind = Tok::kIdent;
      t.text = s.substr(begin, i - begin);
    } else if (std::isdigit(static_cast<unsigned char>(c)) ||
               ((c == '-' || c == '+' || c == '.') && i + 1 < s.size() &&
                (std::isdigit(static_cast<unsigned char>(s[i + 1])) || s[i + 1] == '.'))) {
      ++i;
      while (i < s.size()) {
        const char d = s[i];
        if (std::isalnum(static_cast<unsigned char>(d)) || d == '.' ||
            ((d == '-' || d == '+') && (s[i - 1] == 'e' || s[i - 1] == 'E'))) {
          ++i;
        } else {
          break;
        }
      }
      t.kind = Tok::kNumber;
      t.text = s.substr(begin, i - begin);
    } else if (std::string(":|@()[],;+-").find(c) != std::string::npos) {
      ++i;
      t.kind = Tok::kPunct;
      t.text = std::string(1, c);
    } else {
      return fail(std::string("unexpected character '") + c + "'");
    }
    col += static_cast<int>(i - begin);
    out->push_back(t);
  }
  Token end;
  end.kind = Tok::kEnd;
  end.line = line;
  out->push_back(end);
  return true;
}

int64_t gcd64(int64_t a, int64_t b) {
  if (a < 0) a = -a;
  if (b < 0) b = -b;
  while (b != 0) {
    const int64_t t = a % b;
    a = b;
    b = t;
  }
  return a == 0 ? 1 : a;
}

// Exact decimal: [+-]digits[.digits][e[+-]digits]; limited to 17 significant digits.
bool parse_rational(const std::string& t, Rational* r) {
  size_t i = 0;
  bool neg = false;
  if (i < t.size() && (t[i] == '+' || t[i] == '-')) neg = t[i++] == '-';
  __int128 num = 0;
  int64_t den = 1;
  int digits = 0;
  bool any = false, dot = false;
  for (; i < t.size(); ++i) {
    const char c = t[i];
    if (std::isdigit(static_cast<unsigned char>(c))) {
      any = true;
      if (num != 0 || c != '0') ++digits;
      if (digits > 18) return false;
      num = num * 10 + (c - '0');
      if (dot) {
        if (den > 100000000000000000LL) return false;
        den *= 10;
      }
    } else if (c == '.' && !dot) {
      dot = true;
    } else {
      break;
    }
  }
  if (!any) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    bool eneg = false;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) eneg = t[i++] == '-';
    if (i >= t.size()) return false;
    int e = 0;
    for (; i < t.size(); ++i) {
      if (!std::isdigit(static_cast<unsigned char>(t[i]))) return false;
      e = e * 10 + (t[i] - '0');
      if (e > 18) return false;
    }
    for (int k = 0; k < e; ++k) {
      if (eneg) {
        if (den > 100000000000000000LL) return false;
        den *= 10;
      } else {
        num *= 10;
      }
    }
  }
  if (i != t.size()) return false;
  if (num > static_cast<__int128>(INT64_MAX)) return false;
  int64_t n = static_cast<int64_t>(num);
  const int64_t g = gcd64(n, den);
  r->num = (neg ? -n : n) / g;
  r->den = den / g;
  return true;
}

class Parser {
 public:
  Parser(const std::vector<Token>& toks, Database* db, Error* err) : t_(toks), db_(db), err_(err) {}

  bool run() {
    while (peek().kind != Tok::kEnd) {
      const Token& k = peek();
      if (k.kind != Tok::kIdent) return fail(k, "expected a keyword, found '" + k.text + "'");
      const std::string kw = k.text;
      if (kw == "VERSION") {
        next();
        std::string v;
        if (!string(&v)) return false;
        db_->version = v;
      } else if (kw == "NS_") {
        next();
        if (!punct(":")) return false;
        while (peek().kind == Tok::kIdent && peek().col > 0) next();  // indented list of names
      } else if (kw == "BS_") {
        next();
        if (!punct(":")) return false;
        const int line = t_[pos_ - 1].line;
        while (peek().kind != Tok::kEnd && peek().line == line) next();
      } else if (kw == "BU_") {
        next();
        if (!punct(":")) return false;
        const int line = t_[pos_ - 1].line;
        while (peek().kind == Tok::kIdent && peek().line == line) db_->nodes.push_back(next().text);
      } else if (kw == "BO_") {
        if (!message()) return false;
      } else if (kw == "SG_") {
        return fail(k, "SG_ outside a BO_ block");
      } else if (kw == "CM_") {
        if (!comment()) return false;
      } else if (kw == "BA_DEF_") {
        if (!attribute_def()) return false;
      } else if (kw == "BA_DEF_DEF_") {
        if (!attribute_default()) return false;
      } else if (kw == "BA_") {
        if (!attribute()) return false;
      } else if (kw == "VAL_") {
        if (!value_table(true)) return false;
      } else if (kw == "VAL_TABLE_") {
        if (!value_table(false)) return false;
      } else if (kw == "SIG_VALTYPE_") {
        return fail(k, "float signals (SIG_VALTYPE_) are not supported");
      } else if (kw == "BO_TX_BU_" || kw == "SIG_GROUP_" || kw == "EV_" || kw == "ENVVAR_DATA_" ||
                 kw == "BA_DEF_REL_" || kw == "BA_REL_" || kw == "BA_DEF_DEF_REL_" || kw == "SGTYPE_" ||
                 kw == "SIG_TYPE_REF_" || kw == "CAT_DEF_" || kw == "CAT_" || kw == "FILTER" ||
                 kw == "BU_SG_REL_" || kw == "BU_EV_REL_" || kw == "BU_BO_REL_" || kw == "SG_MUL_VAL_") {
        if (!skip_statement()) return false;
      } else {
        return fail(k, "unknown keyword '" + kw + "'");
      }
    }
    return true;
  }

 private:
  const Token& peek() const { return t_[pos_]; }
  const Token& next() { return t_[pos_ < t_.size() - 1 ? pos_++ : pos_]; }

  bool fail(const Token& at, const std::string& what) {
    *err_ = Error{db_->file, at.line, what};
    return false;
  }
  static std::string show(const Token& t) {
    return t.kind == Tok::kEnd ? std::string("end of file") : "'" + t.text + "'";
  }
  bool punct(const char* p) {
    const Token& t = peek();
    if (t.kind != Tok::kPunct || t.text != p) {
      return fail(t, std::string("expected '") + p + "', found " + show(t));
    }
    next();
    return true;
  }
  bool ident(std::string* out, const char* what) {
    const Token& t = peek();
    if (t.kind != Tok::kIdent) return fail(t, std::string("expected ") + what + ", found " + show(t));
    *out = next().text;
    return true;
  }
  bool string(std::string* out) {
    const Token& t = peek();
    if (t.kind != Tok::kString) return fail(t, "expected a string, found " + show(t));
    *out = next().text;
    return true;
  }
  bool number_text(std::string* out, const char* what) {
    const Token& t = peek();
    if (t.kind != Tok::kNumber) return fail(t, std::string("expected ") + what + ", found " + show(t));
    *out = next().text;
    return true;
  }
  bool rational(Rational* r, std::string* text, const char* what) {
    const Token& t = peek();
    std::string s;
    if (!number_text(&s, what)) return false;
    if (!parse_rational(s, r)) return fail(t, std::string("bad number '") + s + "' for " + what);
    // Bounds that keep the exact range arithmetic of check_dbc() inside __int128.
    if (r->num >= (int64_t{1} << 53) || r->num <= -(int64_t{1} << 53) || r->den > 1000000000) {
      return fail(t, std::string("number '") + s + "' for " + what + " is too large or too precise");
    }
    if (text) *text = s;
    return true;
  }
  bool integer(int64_t* v, const char* what) {
    const Token& t = peek();
    Rational r;
    if (!rational(&r, nullptr, what)) return false;
    if (r.den != 1) return fail(t, std::string(what) + " must be an integer, found '" + t.text + "'");
    *v = r.num;
    return true;
  }
  bool skip_statement() {
    const Token& start = next();
    while (!(peek().kind == Tok::kPunct && peek().text == ";")) {
      if (peek().kind == Tok::kEnd) return fail(start, "missing ';' after " + start.text);
      next();
    }
    next();
    return true;
  }
  bool semicolon(const Token& start) {
    if (peek().kind == Tok::kPunct && peek().text == ";") {
      next();
      return true;
    }
    // Reported on the line of the statement's last token, where the ';' belongs.
    return fail(pos_ > 0 ? t_[pos_ - 1] : start,
                "missing ';' after " + start.text + " (found " + show(peek()) + ")");
  }

  Message* find_message(int64_t id) {
    for (auto& m : db_->messages) {
      if (m.id == id) return &m;
    }
    return nullptr;
  }
  Signal* find_signal(Message* m, const std::string& name) {
    for (auto& s : m->signals) {
      if (s.name == name) return &s;
    }
    return nullptr;
  }
  bool message_ref(const Token& at, Message** m) {
    int64_t id = 0;
    if (!integer(&id, "a message id")) return false;
    *m = find_message(id);
    if (!*m) return fail(at, "unknown message id " + std::to_string(id));
    return true;
  }
  bool signal_ref(const Token& at, Message** m, Signal** s) {
    if (!message_ref(at, m)) return false;
    std::string name;
    if (!ident(&name, "a signal name")) return false;
    *s = find_signal(*m, name);
    if (!*s) return fail(at, "unknown signal '" + name + "' in message " + (*m)->name);
    return true;
  }

  bool message() {
    const Token& start = next();
    Message m;
    m.line = start.line;
    int64_t id = 0;
    if (!integer(&id, "a message id")) return false;
    if (id < 0) return fail(start, "negative message id");
    if (id > 0x7FF) {
      return fail(start, "message id " + std::to_string(id) +
                             " is not an 11-bit standard id "
                             "(extended ids are not supported)");
    }
    m.id = static_cast<uint32_t>(id);
    if (!ident(&m.name, "a message name")) return false;
    if (!punct(":")) return false;
    int64_t dlc = 0;
    if (!integer(&dlc, "the message length")) return false;
    if (dlc < 0 || dlc > 8) {
      return fail(start, "message " + m.name + " length " + std::to_string(dlc) +
                             " is not a classic CAN length (0..8)");
    }
    m.dlc = static_cast<unsigned>(dlc);
    if (!ident(&m.sender, "the sender node")) return false;
    for (const auto& other : db_->messages) {
      if (other.id == m.id)
        return fail(start, "duplicate message id " + std::to_string(id) + " (also " + other.name + ")");
      if (other.name == m.name) return fail(start, "duplicate message name " + m.name);
    }
    while (peek().kind == Tok::kIdent && peek().text == "SG_") {
      if (!signal(&m)) return false;
    }
    db_->messages.push_back(m);
    return true;
  }

  bool signal(Message* m) {
    const Token& start = next();
    Signal s;
    s.line = start.line;
    if (!ident(&s.name, "a signal name")) return false;
    if (peek().kind == Tok::kIdent) {
      return fail(peek(), "multiplexed signal " + s.name + " ('" + peek().text + "') is not supported");
    }
    if (!punct(":")) return false;
    int64_t v = 0;
    if (!integer(&v, "the start bit")) return false;
    if (v < 0 || v > 63)
      return fail(start, "start bit " + std::to_string(v) + " of " + s.name + " is outside 0..63");
    s.start_bit = static_cast<unsigned>(v);
    if (!punct("|")) return false;
    if (!integer(&v, "the signal length")) return false;
    if (v < 1 || v > 32) {
      return fail(start,
                  "signal " + s.name + " length " + std::to_string(v) + " is not supported (1..32 bits)");
    }
    s.length = static_cast<unsigned>(v);
    if (!punct("@")) return false;
    // "@1+" tokenizes as number "1" then '+', "@0-" as "0" then '-'.
    const Token& order = peek();
    std::string ot;
    if (!number_text(&ot, "the byte order (0 or 1)")) return false;
    if (ot != "0" && ot != "1")
      return fail(order, "byte order must be 0 (Motorola) or 1 (Intel), found '" + ot + "'");
    s.motorola = ot == "0";
    const Token& sign = peek();
    if (sign.kind != Tok::kPunct || (sign.text != "+" && sign.text != "-")) {
      return fail(sign, "expected '+' (unsigned) or '-' (signed) after the byte order, found " + show(sign));
    }
    s.is_signed = next().text == "-";
    if (!punct("(")) return false;
    if (!rational(&s.factor, &s.factor_text, "the factor")) return false;
    if (!punct(",")) return false;
    if (!rational(&s.offset, &s.offset_text, "the offset")) return false;
    if (!punct(")")) return false;
    if (!punct("[")) return false;
    if (!rational(&s.minimum, &s.minimum_text, "the minimum")) return false;
    if (!punct("|")) return false;
    if (!rational(&s.maximum, &s.maximum_text, "the maximum")) return false;
    if (!punct("]")) return false;
    if (!string(&s.unit)) return false;
    std::string r;
    if (!ident(&r, "a receiver node")) return false;
    s.receivers.push_back(r);
    while (peek().kind == Tok::kPunct && peek().text == ",") {
      next();
      if (!ident(&r, "a receiver node")) return false;
      s.receivers.push_back(r);
    }
    if (find_signal(m, s.name)) return fail(start, "duplicate signal " + s.name + " in message " + m->name);
    m->signals.push_back(s);
    return true;
  }

  bool comment() {
    const Token& start = next();
    std::string text;
    if (peek().kind == Tok::kString) {
      string(&db_->comment);
    } else {
      std::string what;
      if (!ident(&what, "BU_, BO_, SG_, EV_ or a string")) return false;
      if (what == "BO_") {
        Message* m = nullptr;
        if (!message_ref(start, &m)) return false;
        if (!string(&m->comment)) return false;
      } else if (what == "SG_") {
        Message* m = nullptr;
        Signal* s = nullptr;
        if (!signal_ref(start, &m, &s)) return false;
        if (!string(&s->comment)) return false;
      } else if (what == "BU_" || what == "EV_") {
        std::string name;
        if (!ident(&name, "a name")) return false;
        if (!string(&text)) return false;
      } else {
        return fail(start, "CM_ of unknown object type '" + what + "'");
      }
    }
    return semicolon(start);
  }

  bool attribute_def() {
    const Token& start = next();
    AttributeDef a;
    a.line = start.line;
    if (peek().kind == Tok::kIdent) {
      a.object = next().text;
      if (a.object != "BU_" && a.object != "BO_" && a.object != "SG_" && a.object != "EV_") {
        return fail(start, "BA_DEF_ of unknown object type '" + a.object + "'");
      }
    }
    if (!string(&a.name)) return false;
    if (!ident(&a.type, "an attribute type")) return false;
    if (a.type == "INT" || a.type == "HEX" || a.type == "FLOAT") {
      Rational lo, hi;
      if (!rational(&lo, nullptr, "the attribute minimum")) return false;
      if (!rational(&hi, nullptr, "the attribute maximum")) return false;
      a.min = lo.to_double();
      a.max = hi.to_double();
      if (a.min > a.max) return fail(start, "attribute " + a.name + " minimum above maximum");
    } else if (a.type == "ENUM") {
      std::string v;
      if (!string(&v)) return false;
      a.enum_values.push_back(v);
      while (peek().kind == Tok::kPunct && peek().text == ",") {
        next();
        if (!string(&v)) return false;
        a.enum_values.push_back(v);
      }
    } else if (a.type != "STRING") {
      return fail(start, "unknown attribute type '" + a.type + "'");
    }
    for (const auto& o : db_->attributes) {
      if (o.name == a.name) return fail(start, "duplicate attribute definition " + a.name);
    }
    db_->attributes.push_back(a);
    return semicolon(start);
  }

  AttributeDef* find_attribute(const std::string& name) {
    for (auto& a : db_->attributes) {
      if (a.name == name) return &a;
    }
    return nullptr;
  }

  // Reads an attribute value and checks it against its definition.
  bool attribute_value(const Token& at, const AttributeDef& def, std::string* text, double* value) {
    const Token& t = peek();
    if (def.type == "STRING") return string(text);
    if (def.type == "ENUM" && t.kind == Tok::kString) {
      if (!string(text)) return false;
      for (size_t i = 0; i < def.enum_values.size(); ++i) {
        if (def.enum_values[i] == *text) {
          *value = static_cast<double>(i);
          return true;
        }
      }
      return fail(at, "value \"" + *text + "\" is not one of attribute " + def.name + "'s values");
    }
    Rational r;
    if (!rational(&r, text, "the attribute value")) return false;
    *value = r.to_double();
    if ((def.type == "INT" || def.type == "HEX") && r.den != 1) {
      return fail(at, "attribute " + def.name + " is INT, found '" + *text + "'");
    }
    if (def.type == "ENUM") {
      if (r.den != 1 || r.num < 0 || r.num >= static_cast<int64_t>(def.enum_values.size())) {
        return fail(at, "value " + *text + " is not an index of attribute " + def.name + "'s values");
      }
    } else if (*value < def.min || *value > def.max) {
      return fail(at, "attribute " + def.name + " value " + *text + " outside its range [" + format(def.min) +
                          "|" + format(def.max) + "]");
    }
    return true;
  }
  static std::string format(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  }

  bool attribute_default() {
    const Token& start = next();
    std::string name;
    if (!string(&name)) return false;
    AttributeDef* def = find_attribute(name);
    if (!def) return fail(start, "default for undefined attribute \"" + name + "\"");
    double v = 0;
    if (!attribute_value(start, *def, &def->default_text, &v)) return false;
    def->has_default = true;
    return semicolon(start);
  }

  bool attribute() {
    const Token& start = next();
    std::string name;
    if (!string(&name)) return false;
    AttributeDef* def = find_attribute(name);
    if (!def) return fail(start, "value for undefined attribute \"" + name + "\" (no BA_DEF_)");
    std::string text;
    double v = 0;
    std::string object;
    if (peek().kind == Tok::kIdent) object = next().text;
    if (object != def->object) {
      return fail(start, "attribute \"" + name + "\" is defined for '" + def->object +
                             "' objects, used on '" + object + "'");
    }
    Message* m = nullptr;
    Signal* s = nullptr;
    if (object == "BO_") {
      if (!message_ref(start, &m)) return false;
    } else if (object == "SG_") {
      if (!signal_ref(start, &m, &s)) return false;
    } else if (object == "BU_" || object == "EV_") {
      std::string n;
      if (!ident(&n, "a name")) return false;
    }
    if (!attribute_value(start, *def, &text, &v)) return false;
    if (m && !s) {
      if (name == "GenMsgCycleTime") m->cycle_time_ms = static_cast<int64_t>(v);
      if (name == "HladMsgTimeout") m->timeout_ms = static_cast<int64_t>(v);
      if (name == "HladSecOcDataId") m->data_id = static_cast<int64_t>(v);
    }
    if (object.empty() && name == "Baudrate") db_->baudrate = static_cast<int64_t>(v);
    return semicolon(start);
  }

  bool value_table(bool for_signal) {
    const Token& start = next();
    std::vector<ValueName>* out = nullptr;
    std::vector<ValueName> discard;
    if (for_signal) {
      Message* m = nullptr;
      Signal* s = nullptr;
      if (!signal_ref(start, &m, &s)) return false;
      out = &s->values;
    } else {
      std::string name;
      if (!ident(&name, "a value table name")) return false;
      out = &discard;
    }
    while (peek().kind == Tok::kNumber) {
      ValueName vn;
      if (!integer(&vn.value, "a value")) return false;
      if (!string(&vn.name)) return false;
      for (const auto& o : *out) {
        if (o.value == vn.value)
          return fail(start, "duplicate value " + std::to_string(vn.value) + " in value table");
      }
      out->push_back(vn);
    }
    return semicolon(start);
  }

  const std::vector<Token>& t_;
  size_t pos_ = 0;
  Database* db_;
  Error* err_;
};

__int128 floor_div(__int128 n, __int128 d) {  // d > 0
  __int128 q = n / d;
  if ((n % d != 0) && (n < 0)) --q;
  return q;
}
__int128 ceil_div(__int128 n, __int128 d) {
  return -floor_div(-n, d);
}

// (x - offset) / factor as a reduced fraction n/d with d > 0 (exact).
void raw_of(const Rational& x, const Signal& s, __int128* n, __int128* d) {
  *n = (static_cast<__int128>(x.num) * s.offset.den - static_cast<__int128>(s.offset.num) * x.den) *
       s.factor.den;
  *d = static_cast<__int128>(x.den) * s.offset.den * s.factor.num;
}

bool fail_at(Database* db, Error* err, int line, const std::string& what) {
  *err = Error{db->file, line, what};
  return false;
}

}  // namespace

// Names in the generated code (see dbc.hpp).
namespace {
std::string camel_part(const std::string& p) {
  bool all_upper = true;
  for (char c : p) {
    if (std::islower(static_cast<unsigned char>(c))) all_upper = false;
  }
  std::string out;
  for (size_t i = 0; i < p.size(); ++i) {
    const auto c = static_cast<unsigned char>(p[i]);
    if (i == 0) {
      out += static_cast<char>(std::toupper(c));
    } else {
      out += all_upper ? static_cast<char>(std::tolower(c)) : static_cast<char>(c);
    }
  }
  return out;
}

}  // namespace

// ECU_SteeringCmd -> EcuSteeringCmd, VEH_ObjMotion_0 -> VehObjMotion0, LEFT -> Left.
std::string camel(const std::string& s) {
  std::string out, part;
  for (char c : s) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      part += c;
    } else {
      out += camel_part(part);
      part.clear();
    }
  }
  return out + camel_part(part);
}

std::string snake(const std::string& s) {
  std::string out;
  for (char c : s) out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

FieldKind field_kind(const Signal& s) {
  if (s.factor.is_one() && s.offset.is_zero()) {
    return (s.length == 1 && !s.is_signed) ? FieldKind::kBool : FieldKind::kInt;
  }
  return FieldKind::kQ16;
}

bool parse_dbc(const std::string& text, const std::string& file, Database* db, Error* error) {
  db->file = file;
  std::vector<Token> toks;
  if (!tokenize(text, file, &toks, error)) return false;
  Parser p(toks, db, error);
  return p.run();
}

namespace {

bool is_cpp_keyword(const std::string& s) {
  static const char* const kWords[] = {
      "alignas",   "alignof",  "and",      "and_eq",    "asm",          "auto",          "bitand",
      "bitor",     "bool",     "break",    "case",      "catch",        "char",          "char16_t",
      "char32_t",  "class",    "compl",    "const",     "constexpr",    "const_cast",    "continue",
      "decltype",  "default",  "delete",   "do",        "double",       "dynamic_cast",  "else",
      "enum",      "explicit", "export",   "extern",    "false",        "float",         "for",
      "friend",    "goto",     "if",       "inline",    "int",          "long",          "mutable",
      "namespace", "new",      "noexcept", "not",       "not_eq",       "nullptr",       "operator",
      "or",        "or_eq",    "private",  "protected", "public",       "register",      "reinterpret_cast",
      "return",    "short",    "signed",   "sizeof",    "static",       "static_assert", "static_cast",
      "struct",    "switch",   "template", "this",      "thread_local", "throw",         "true",
      "try",       "typedef",  "typeid",   "typename",  "union",        "unsigned",      "using",
      "virtual",   "void",     "volatile", "wchar_t",   "while",        "xor",           "xor_eq"};
  for (const char* w : kWords) {
    if (s == w) return true;
  }
  return false;
}

// The C++ names the generator will emit must be valid and distinct.
bool check_names(Database* db, Error* err) {
  std::set<std::string> structs = {"MessageInfo", "SignalInfo", "DecodeStatus", "FieldKind", "MessageOps"};
  for (const auto& m : db->messages) {
    const std::string sn = camel(m.name);
    if (sn.empty() || std::isdigit(static_cast<unsigned char>(sn[0]))) {
      return fail_at(db, err, m.line, "message name " + m.name + " gives no valid C++ struct name");
    }
    if (!structs.insert(sn).second) {
      return fail_at(db, err, m.line,
                     "message " + m.name + " maps to C++ struct " + sn +
                         ", which another message or the codec already uses");
    }
    std::set<std::string> fields;
    std::set<std::string> constants = {"kId",     "kLength", "kPeriodMs", "kTimeoutMs",
                                       "kHasE2E", "kName",   "kSecured",  "kDataId"};
    for (const auto& s : m.signals) {
      const std::string f = snake(s.name);
      if (f[0] == '_' || is_cpp_keyword(f)) {
        return fail_at(db, err, s.line,
                       "signal " + s.name + " of " + m.name + " gives the C++ field name '" + f +
                           "', which is reserved");
      }
      if (!fields.insert(f).second) {
        return fail_at(db, err, s.line,
                       "signal " + s.name + " of " + m.name + " maps to field '" + f +
                           "', which another signal already uses");
      }
      for (const auto& v : s.values) {
        const std::string k = "k" + camel(s.name) + camel(v.name);
        if (!constants.insert(k).second) {
          return fail_at(db, err, s.line,
                         "VAL_ " + std::to_string(v.value) + " \"" + v.name + "\" of " + s.name +
                             " maps to constant " + k + ", which is already used in " + sn);
        }
      }
    }
  }
  return true;
}

}  // namespace

// SecOC profile 1 (firmware/secoc): a message is secured exactly when it has FRESHNESS and MAC;
// then the layout is fixed (payload bits 0..19, FRESHNESS 20..27, MAC 28..51, then the E2E
// COUNTER and CHECKSUM) and it carries a data id of its own.
static bool check_secured(Database* db, Error* err, Message* m, std::set<int64_t>* data_ids) {
  const Signal* fv = nullptr;
  const Signal* mac = nullptr;
  for (const auto& s : m->signals) {
    if (s.name == "FRESHNESS") fv = &s;
    if (s.name == "MAC") mac = &s;
  }
  if (fv == nullptr && mac == nullptr) {
    if (m->data_id != 0) {
      return fail_at(db, err, m->line, m->name + " has a HladSecOcDataId but no FRESHNESS and MAC");
    }
    return true;
  }
  if ((fv == nullptr) != (mac == nullptr)) {
    return fail_at(
        db, err, m->line,
        m->name + " has " + (fv ? "FRESHNESS without MAC" : "MAC without FRESHNESS") + " (SecOC needs both)");
  }
  const auto field = [](const Signal& s, unsigned start, unsigned length) {
    return !s.motorola && !s.is_signed && s.start_bit == start && s.length == length &&
           field_kind(s) == FieldKind::kInt;
  };
  if (!field(*fv, 20, 8)) {
    return fail_at(db, err, fv->line, "FRESHNESS of " + m->name + " must be 8-bit unsigned Intel at bit 20");
  }
  if (!field(*mac, 28, 24)) {
    return fail_at(db, err, mac->line, "MAC of " + m->name + " must be 24-bit unsigned Intel at bit 28");
  }
  if (m->dlc != 8 || !m->e2e) {
    return fail_at(db, err, m->line,
                   "secured message " + m->name + " must be 8 bytes with COUNTER and CHECKSUM");
  }
  for (const auto& s : m->signals) {
    if (&s != fv && &s != mac && s.name != "COUNTER" && s.name != "CHECKSUM" && (s.bit_mask >> 20) != 0U) {
      return fail_at(
          db, err, s.line,
          "signal " + s.name + " of secured message " + m->name + " lies outside the payload bits 0..19");
    }
  }
  if (m->data_id == 0)
    return fail_at(db, err, m->line, "secured message " + m->name + " has no HladSecOcDataId");
  if (!data_ids->insert(m->data_id).second) {
    return fail_at(db, err, m->line,
                   "HladSecOcDataId " + std::to_string(m->data_id) + " of " + m->name + " is used twice");
  }
  m->secured = true;
  return true;
}

bool check_dbc(Database* db, Error* err) {
  if (db->messages.empty()) return fail_at(db, err, 1, "no messages (BO_) in the file");
  std::set<int64_t> data_ids;
  if (!check_names(db, err)) return false;
  std::set<std::string> nodes(db->nodes.begin(), db->nodes.end());
  for (auto& m : db->messages) {
    if (m.sender != "Vector__XXX" && !nodes.count(m.sender)) {
      return fail_at(db, err, m.line, "sender " + m.sender + " of " + m.name + " is not a node in BU_");
    }
    if (m.cycle_time_ms < 0 || m.timeout_ms < 0) {
      return fail_at(db, err, m.line, "negative cycle time or timeout for " + m.name);
    }
    if (m.timeout_ms != 0 && m.timeout_ms < m.cycle_time_ms) {
      return fail_at(db, err, m.line, "timeout of " + m.name + " is shorter than its cycle time");
    }
    uint64_t used = 0;
    const Signal* counter = nullptr;
    const Signal* checksum = nullptr;
    for (auto& s : m.signals) {
      const std::string where = "signal " + s.name + " of " + m.name;
      for (const auto& r : s.receivers) {
        if (r != "Vector__XXX" && !nodes.count(r)) {
          return fail_at(db, err, s.line, "receiver " + r + " of " + where + " is not a node in BU_");
        }
      }
      // Bit layout in little-endian numbering (bit b of byte k = 8k + b).
      uint64_t mask = 0;
      if (!s.motorola) {
        if (s.start_bit + s.length > 8 * m.dlc) {
          return fail_at(db, err, s.line,
                         where + " (bits " + std::to_string(s.start_bit) + ".." +
                             std::to_string(s.start_bit + s.length - 1) + ") does not fit in " +
                             std::to_string(m.dlc) + " bytes");
        }
        for (unsigned b = 0; b < s.length; ++b) mask |= uint64_t{1} << (s.start_bit + b);
        s.first_bit = s.start_bit;
      } else {
        // Motorola: start bit is the MSB; walk down the sawtooth (bit 7 of a byte -> bit 0, then
        // bit 7 of the next byte).
        const unsigned be_msb = 8 * (s.start_bit / 8) + (7 - s.start_bit % 8);
        if (be_msb + s.length > 8 * m.dlc) {
          return fail_at(db, err, s.line,
                         where + " (Motorola, start bit " + std::to_string(s.start_bit) + ", " +
                             std::to_string(s.length) + " bits) does not fit in " + std::to_string(m.dlc) +
                             " bytes");
        }
        unsigned lowest = 64;
        for (unsigned k = 0; k < s.length; ++k) {
          const unsigned be = be_msb + k;
          const unsigned le = 8 * (be / 8) + (7 - be % 8);
          mask |= uint64_t{1} << le;
          if (le < lowest) lowest = le;
        }
        s.first_bit = lowest;
      }
      if (mask & used) return fail_at(db, err, s.line, where + " overlaps another signal");
      used |= mask;
      s.bit_mask = mask;
      // Scale, offset and range.
      if (s.factor.num <= 0)
        return fail_at(db, err, s.line, "factor of " + where + " must be positive, found " + s.factor_text);
      const int64_t bit_lo = s.is_signed ? -(int64_t{1} << (s.length - 1)) : 0;
      const int64_t bit_hi = s.is_signed ? (int64_t{1} << (s.length - 1)) - 1 : (int64_t{1} << s.length) - 1;
      if (s.minimum.is_zero() && s.maximum.is_zero()) {
        s.raw_min = bit_lo;  // [0|0]: no range given, the bit width is the range
        s.raw_max = bit_hi;
      } else {
        if (static_cast<__int128>(s.minimum.num) * s.maximum.den >
            static_cast<__int128>(s.maximum.num) * s.minimum.den) {
          return fail_at(db, err, s.line,
                         "minimum " + s.minimum_text + " above maximum " + s.maximum_text + " for " + where);
        }
        __int128 n = 0, d = 0;
        raw_of(s.minimum, s, &n, &d);
        const __int128 lo = ceil_div(n, d);
        raw_of(s.maximum, s, &n, &d);
        const __int128 hi = floor_div(n, d);
        if (lo < bit_lo || hi > bit_hi) {
          return fail_at(db, err, s.line,
                         "range [" + s.minimum_text + "|" + s.maximum_text + "] of " + where +
                             " is not representable in " + std::to_string(s.length) + " bits " +
                             (s.is_signed ? "signed" : "unsigned") + " with factor " + s.factor_text +
                             " and offset " + s.offset_text);
        }
        if (lo > hi) return fail_at(db, err, s.line, "range of " + where + " contains no raw value");
        s.raw_min = static_cast<int64_t>(lo);
        s.raw_max = static_cast<int64_t>(hi);
      }
      if (field_kind(s) == FieldKind::kQ16) {
        // Q16 carries the physical value: +-32767 range, and a resolution fine enough that
        // raw -> Q16 -> raw is exact (factor >= 2^-15).
        const double lo = s.raw_min * s.factor.to_double() + s.offset.to_double();
        const double hi = s.raw_max * s.factor.to_double() + s.offset.to_double();
        if (lo < -32767.0 || hi > 32767.0) {
          return fail_at(db, err, s.line, "physical range of " + where + " does not fit Q16 (+-32767)");
        }
        if (s.factor.to_double() < 1.0 / 32768.0) {
          return fail_at(
              db, err, s.line,
              "factor " + s.factor_text + " of " + where + " is finer than Q16 can carry (>= 2^-15)");
        }
        if (s.factor.den > (int64_t{1} << 20) || s.offset.den > (int64_t{1} << 20) ||
            s.factor.num > (int64_t{1} << 20)) {
          return fail_at(db, err, s.line,
                         "factor/offset of " + where + " too precise for the fixed-point codec");
        }
      }
      for (const auto& v : s.values) {
        if (v.value < bit_lo || v.value > bit_hi) {
          return fail_at(db, err, s.line,
                         "VAL_ value " + std::to_string(v.value) + " of " + where + " does not fit its bits");
        }
      }
      if (s.name == "COUNTER") counter = &s;
      if (s.name == "CHECKSUM") checksum = &s;
    }
    if ((counter == nullptr) != (checksum == nullptr)) {
      return fail_at(db, err, m.line,
                     m.name + " has " + (counter ? "COUNTER without CHECKSUM" : "CHECKSUM without COUNTER") +
                         " (E2E needs both)");
    }
    if (counter) {
      if (counter->length != 4 || counter->is_signed || field_kind(*counter) != FieldKind::kInt) {
        return fail_at(db, err, counter->line,
                       "COUNTER of " + m.name + " must be 4-bit unsigned with factor 1, offset 0");
      }
      const uint64_t last_byte = uint64_t{0xFF} << (8 * (m.dlc - 1));
      if (checksum->length != 8 || checksum->is_signed || field_kind(*checksum) != FieldKind::kInt ||
          checksum->bit_mask != last_byte) {
        return fail_at(db, err, checksum->line,
                       "CHECKSUM of " + m.name + " must be 8-bit unsigned in the last byte (byte " +
                           std::to_string(m.dlc - 1) + ")");
      }
      m.e2e = true;
    }
    if (!check_secured(db, err, &m, &data_ids)) return false;
  }
  return true;
}

bool load_dbc(const std::string& path, Database* db, Error* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = Error{path, 0, "cannot open file"};
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (!parse_dbc(ss.str(), path, db, error)) return false;
  return check_dbc(db, error);
}

}  // namespace hlad::dbc
