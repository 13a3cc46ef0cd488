// hlad-dbcgen: turns the DBC into the firmware CAN codec (see can_dbc/README.md).
//   hlad-dbcgen IN.dbc --header OUT.hpp --source OUT.cpp [--ops OUT_ops.hpp]
//               [--namespace NS] [--include NAME] [--report]
//   hlad-dbcgen IN.dbc --check          (parse and check only)
// The generated code uses integer rational arithmetic only (no floating point at run time):
//   unpack: q16 = round((raw * A + B) / C)   with A/C = factor * 2^16, B/C = offset * 2^16
//   pack:   raw = round((q16 * P - Q) / R)   with P/R = 1 / (factor * 2^16), Q/R = offset / factor
// (exact reduced fractions of the DBC's decimal factor and offset, int64, round half away from
// zero), then the raw value is clamped to the DBC's [min|max].
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "can_dbc/dbcgen/dbc.hpp"

namespace {

using hlad::dbc::camel;
using hlad::dbc::Database;
using hlad::dbc::FieldKind;
using hlad::dbc::Message;
using hlad::dbc::Signal;
using hlad::dbc::snake;

std::string base_name(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string one_line(const std::string& s) {
  std::string out;
  for (char c : s) out += (c == '\n' || c == '\r') ? ' ' : c;
  return out;
}

std::string c_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += (c == '\n') ? ' ' : c;
  }
  return out + "\"";
}

std::string int_type(const Signal& s) {
  const unsigned bits = s.length <= 8 ? 8 : (s.length <= 16 ? 16 : 32);
  return std::string(s.is_signed ? "int" : "uint") + std::to_string(bits) + "_t";
}

std::string field_type(const Signal& s) {
  switch (hlad::dbc::field_kind(s)) {
    case FieldKind::kBool:
      return "bool";
    case FieldKind::kInt:
      return int_type(s);
    case FieldKind::kQ16:
      return "hlad::Q16";
  }
  return "";
}

std::string lit(int64_t v) {
  if (v == INT64_MIN) return "INT64_MIN";
  return "INT64_C(" + std::to_string(v) + ")";
}

int64_t gcd(int64_t a, int64_t b) {
  if (a < 0) a = -a;
  if (b < 0) b = -b;
  while (b) {
    const int64_t t = a % b;
    a = b;
    b = t;
  }
  return a;
}

struct Conversion {
  int64_t a = 0, b = 0, c = 1;  // unpack
  int64_t p = 0, q = 0, r = 1;  // pack
};

// True when a decoder's numerator raw * a + b, over the signal's raw range, and its rounding term
// c / 2 stay below 2^31 in magnitude: the decode then runs in 32-bit words (round_div32).
bool fits_int32(const Signal& s, const Conversion& k) {
  const __int128 lim = (static_cast<__int128>(1) << 31) - 1;
  const __int128 n0 = static_cast<__int128>(s.raw_min) * k.a + k.b;
  const __int128 n1 = static_cast<__int128>(s.raw_max) * k.a + k.b;
  const __int128 half = k.c / 2;
  auto mag = [](__int128 v) { return v < 0 ? -v : v; };
  return k.c > 0 && k.c <= lim && mag(n0) + half <= lim && mag(n1) + half <= lim;
}

// True when a decoder too wide for fits_int32 splits exactly into 32-bit words: with a = q c + r,
// raw a + b = c (raw q) + (raw r + b), and an odd c leaves no tie, so the rounding of the sum's
// quotient is raw q plus the rounding of (raw r + b) / c (split_div32); every term below 2^31.
bool splits_int32(const Signal& s, const Conversion& k) {
  const __int128 lim = (static_cast<__int128>(1) << 31) - 1;
  if (k.c <= 0 || k.c > lim || k.c % 2 == 0) return false;
  const __int128 q = k.a / k.c, r = k.a % k.c;
  auto mag = [](__int128 v) { return v < 0 ? -v : v; };
  for (const __int128 e : {static_cast<__int128>(s.raw_min), static_cast<__int128>(s.raw_max)}) {
    const __int128 whole = mag(e * q), rest = mag(e * r + k.b) + k.c / 2;
    if (mag(e) > lim || whole > lim || rest > lim || whole + rest / k.c + 1 > lim) return false;
  }
  return true;
}

bool conversion(const Signal& s, Conversion* k, std::string* why) {
  const __int128 fn = s.factor.num, fd = s.factor.den, on = s.offset.num, od = s.offset.den;
  __int128 a = fn * od * 65536, b = on * fd * 65536, c = fd * od;
  __int128 p = fd * od, q = on * fd * 65536, r = 65536 * od * fn;
  const __int128 lim = static_cast<__int128>(1) << 62;
  const __int128 max_raw = std::max<int64_t>(std::abs(s.raw_min), std::abs(s.raw_max));
  if (a * max_raw + (b < 0 ? -b : b) >= lim ||
      p * (static_cast<__int128>(1) << 31) + (q < 0 ? -q : q) >= lim || c >= lim || r >= lim) {
    *why = "factor/offset of " + s.name + " overflow the int64 codec arithmetic";
    return false;
  }
  int64_t g = gcd(gcd(static_cast<int64_t>(a), static_cast<int64_t>(b)), static_cast<int64_t>(c));
  k->a = static_cast<int64_t>(a) / g;
  k->b = static_cast<int64_t>(b) / g;
  k->c = static_cast<int64_t>(c) / g;
  g = gcd(gcd(static_cast<int64_t>(p), static_cast<int64_t>(q)), static_cast<int64_t>(r));
  k->p = static_cast<int64_t>(p) / g;
  k->q = static_cast<int64_t>(q) / g;
  k->r = static_cast<int64_t>(r) / g;
  return true;
}

// Shift of the raw field in the little-endian (Intel) or big-endian (Motorola) 64-bit frame word.
unsigned shift_of(const Signal& s) {
  if (!s.motorola) return s.start_bit;
  const unsigned be_msb = 8 * (s.start_bit / 8) + (7 - s.start_bit % 8);
  return 64 - be_msb - s.length;
}

std::string describe(const Signal& s) {
  std::ostringstream o;
  o << s.length << " bit " << (s.is_signed ? "signed" : "unsigned") << " "
    << (s.motorola ? "Motorola" : "Intel") << " @" << s.start_bit << ", (" << s.factor_text << ","
    << s.offset_text << ") [" << s.minimum_text << "|" << s.maximum_text << "]";
  if (!s.unit.empty()) o << " " << s.unit;
  return o.str();
}

uint8_t crc_table_entry(unsigned i) {
  unsigned crc = i;
  for (int b = 0; b < 8; ++b) crc = (crc & 0x80u) ? ((crc << 1) ^ 0x1Du) & 0xFFu : (crc << 1) & 0xFFu;
  return static_cast<uint8_t>(crc);
}

void write_header(std::ostream& o, const Database& db, const std::string& ns) {
  o << "// Generated by hlad-dbcgen from " << base_name(db.file)
    << ". Do not edit: change the DBC.\n"
       "// Physical values: hlad::Q16 for scaled signals, integers/bool otherwise. No heap, no\n"
       "// exceptions, no floating point (integer rational scaling, round to nearest).\n"
       "#pragma once\n\n#include <cstddef>\n#include <cstdint>\n\n#include \"firmware/fixed/units.hpp\"\n\n"
       "namespace "
    << ns << " {\n\n";
  o << "inline constexpr uint32_t kBitrate = " << (db.baudrate ? db.baudrate : 500000) << "u;  // bit/s\n\n";
  o << "enum class DecodeStatus : uint8_t {\n  kOk = 0,\n  kBadLength = 1,   // dlc != kLength\n"
       "  kOutOfRange = 2,  // a raw value outside the DBC [min|max]; fields filled, clamped\n};\n\n";
  o << "// CRC-8/SAE-J1850: poly 0x1D, init 0xFF, xorout 0xFF, not reflected (check \"123456789\" -> 0x4B).\n"
       "uint8_t crc8_sae_j1850(const uint8_t* data, size_t n);\n"
       "// E2E CHECKSUM: the CRC over id >> 8, id & 0xFF, then data[0 .. dlc-2] (CHECKSUM is the last "
       "byte).\n"
       "uint8_t e2e_checksum(uint32_t id, const uint8_t* data, uint8_t dlc);\n"
       "void e2e_seal(uint32_t id, uint8_t* data, uint8_t dlc);\n"
       "bool e2e_checksum_ok(uint32_t id, const uint8_t* data, uint8_t dlc);\n\n";
  for (const auto& m : db.messages) {
    const std::string sn = camel(m.name);
    o << "// " << m.name << " (0x" << std::hex << m.id << std::dec << ", " << m.sender
      << "): " << one_line(m.comment) << "\n";
    o << "struct " << sn << " {\n";
    o << "  static constexpr uint32_t kId = 0x" << std::hex << m.id << std::dec << "u;\n";
    o << "  static constexpr uint8_t kLength = " << m.dlc << ";\n";
    o << "  static constexpr uint32_t kPeriodMs = " << m.cycle_time_ms << ";\n";
    o << "  static constexpr uint32_t kTimeoutMs = " << m.timeout_ms << ";  // 0 = not supervised\n";
    o << "  static constexpr bool kHasE2E = " << (m.e2e ? "true" : "false") << ";\n";
    o << "  static constexpr const char* kName = " << c_string(m.name) << ";\n";
    o << "  static constexpr bool kSecured = " << (m.secured ? "true" : "false")
      << ";  // FRESHNESS + MAC (firmware/secoc)\n";
    o << "  static constexpr uint16_t kDataId = " << m.data_id << "u;  // HladSecOcDataId, 0 = none\n";
    for (const auto& s : m.signals) {
      const FieldKind k = hlad::dbc::field_kind(s);
      if (k == FieldKind::kQ16) continue;
      for (const auto& v : s.values) {
        o << "  static constexpr " << field_type(s) << " k" << camel(s.name) << camel(v.name) << " = "
          << (k == FieldKind::kBool ? (v.value ? "true" : "false") : std::to_string(v.value)) << ";\n";
      }
    }
    for (const auto& s : m.signals) {
      o << "  " << field_type(s) << " " << snake(s.name) << "{};  // " << describe(s) << ": "
        << one_line(s.comment) << "\n";
    }
    o << "};\n";
    o << "void pack(const " << sn << "& m, uint8_t (&data)[8]);\n";
    o << "DecodeStatus unpack(const uint8_t* data, uint8_t dlc, " << sn << "* out);\n\n";
  }
  o << "struct MessageInfo {\n  uint32_t id;\n  uint8_t length;\n  uint32_t period_ms;\n  uint32_t "
       "timeout_ms;\n"
       "  bool e2e;\n  const char* name;\n  bool secured;\n  uint16_t data_id;\n};\n";
  o << "inline constexpr MessageInfo kMessages[] = {\n";
  for (const auto& m : db.messages) {
    o << "    {0x" << std::hex << m.id << std::dec << "u, " << m.dlc << ", " << m.cycle_time_ms << ", "
      << m.timeout_ms << ", " << (m.e2e ? "true" : "false") << ", " << c_string(m.name) << ", "
      << (m.secured ? "true" : "false") << ", " << m.data_id << "u},\n";
  }
  o << "};\ninline constexpr int kMessageCount = static_cast<int>(sizeof(kMessages) / "
       "sizeof(kMessages[0]));\n\n";
  o << "// Every signal's layout and scaling (raw range in raw units; physical = raw * factor + offset).\n"
       "enum class FieldKind : uint8_t { kBool, kInt, kQ16 };\n"
       "struct SignalInfo {\n  uint32_t message_id;\n  const char* name;\n  uint8_t start_bit;  // DBC start "
       "bit\n"
       "  uint8_t length;\n  bool motorola;\n  bool is_signed;\n  FieldKind kind;\n  int64_t raw_min;\n"
       "  int64_t raw_max;\n  int64_t factor_num;\n  int64_t factor_den;\n  int64_t offset_num;\n"
       "  int64_t offset_den;\n  const char* unit;\n};\n";
  o << "inline constexpr SignalInfo kSignals[] = {\n";
  for (const auto& m : db.messages) {
    for (const auto& s : m.signals) {
      const char* kind = hlad::dbc::field_kind(s) == FieldKind::kBool  ? "kBool"
                         : hlad::dbc::field_kind(s) == FieldKind::kInt ? "kInt"
                                                                       : "kQ16";
      o << "    {0x" << std::hex << m.id << std::dec << "u, " << c_string(s.name) << ", " << s.start_bit
        << ", " << s.length << ", " << (s.motorola ? "true" : "false") << ", "
        << (s.is_signed ? "true" : "false") << ", FieldKind::" << kind << ", " << lit(s.raw_min) << ", "
        << lit(s.raw_max) << ", " << s.factor.num << ", " << s.factor.den << ", " << s.offset.num << ", "
        << s.offset.den << ", " << c_string(s.unit) << "},\n";
    }
  }
  o << "};\ninline constexpr int kSignalCount = static_cast<int>(sizeof(kSignals) / "
       "sizeof(kSignals[0]));\n\n";
  o << "}  // namespace " << ns << "\n";
}

bool write_source(std::ostream& o, const Database& db, const std::string& ns, const std::string& include,
                  std::string* why) {
  o << "// Generated by hlad-dbcgen from " << base_name(db.file)
    << ". Do not edit: change the DBC.\n"
       "#include \""
    << include
    << "\"\n\n"
       "namespace "
    << ns << " {\nnamespace {\n\n";
  o << "constexpr uint8_t kCrcTable[256] = {";
  for (unsigned i = 0; i < 256; ++i) {
    if (i % 16 == 0) o << "\n   ";
    char buf[8];
    std::snprintf(buf, sizeof buf, " 0x%02X,", crc_table_entry(i));
    o << buf;
  }
  o << "\n};\n\n";
  o << R"(constexpr uint64_t mask_of(unsigned len) { return len >= 64u ? ~uint64_t{0} : (uint64_t{1} << len) - 1u; }

// The byte loops unrolled even where the codec is built for size (the cycle decodes 16 frames):
// the two word loads and the stores they fold to.
[[maybe_unused]] uint64_t load_le(const uint8_t* d, uint8_t n) {
  uint64_t v = 0;
#pragma GCC unroll 8
  for (unsigned i = 0; i < 8u; ++i) {
    if (i < n) v |= static_cast<uint64_t>(d[i]) << (8u * i);
  }
  return v;
}

[[maybe_unused]] uint64_t load_be(const uint8_t* d, uint8_t n) {
  uint64_t v = 0;
#pragma GCC unroll 8
  for (unsigned i = 0; i < 8u; ++i) {
    if (i < n) v |= static_cast<uint64_t>(d[i]) << (56u - 8u * i);
  }
  return v;
}

void store(uint64_t le, uint64_t be, uint8_t (&data)[8]) {
#pragma GCC unroll 8
  for (unsigned i = 0; i < 8u; ++i) {
    data[i] = static_cast<uint8_t>(((le >> (8u * i)) | (be >> (56u - 8u * i))) & 0xFFu);
  }
}

[[maybe_unused]] int64_t get_u(uint64_t word, unsigned shift, unsigned len) {
  return static_cast<int64_t>((word >> shift) & mask_of(len));
}

[[maybe_unused]] int64_t get_s(uint64_t word, unsigned shift, unsigned len) {
  uint64_t r = (word >> shift) & mask_of(len);
  if ((r >> (len - 1u)) & 1u) r |= ~mask_of(len);  // sign extension
  return static_cast<int64_t>(r);
}

uint64_t put(int64_t raw, unsigned shift, unsigned len) {
  return (static_cast<uint64_t>(raw) & mask_of(len)) << shift;
}

// Round half away from zero; d > 0.
[[maybe_unused]] int64_t round_div(int64_t n, int64_t d) {
  return n >= 0 ? (n + d / 2) / d : -((-n + d / 2) / d);
}

// The same in 32-bit words, for a decoder whose numerator over the raw range keeps |n| + d / 2 below
// 2^31 (fits32, asserted beside each call): a division by a constant the compiler does by a multiply.
[[maybe_unused]] int32_t round_div32(int32_t n, int32_t d) {
  return n >= 0 ? (n + d / 2) / d : -((-n + d / 2) / d);
}

// The numerator's two ends n0, n1 and the divisor d of a 32-bit decode: |n| + d / 2 <= 2^31 - 1.
[[maybe_unused]] constexpr bool fits32(int64_t n0, int64_t n1, int64_t d) {
  return d > 0 && d <= INT32_MAX && n0 - d / 2 >= -INT32_MAX && n0 + d / 2 <= INT32_MAX &&
         n1 - d / 2 >= -INT32_MAX && n1 + d / 2 <= INT32_MAX;
}

// round_div(raw (q c + r) + b, c) for an odd c (no tie: the rounding commutes with adding raw q).
[[maybe_unused]] int32_t split_div32(int32_t raw, int64_t q, int64_t r, int64_t b, int64_t c) {
  return static_cast<int32_t>(raw * q) +
         round_div32(static_cast<int32_t>(raw * r + b), static_cast<int32_t>(c));
}

// The raw range [lo, hi] and the split q, r, b, c of a split_div32 decode: every term below 2^31.
[[maybe_unused]] constexpr bool splits32(int64_t lo, int64_t hi, int64_t q, int64_t r, int64_t b, int64_t c) {
  return c % 2 == 1 && lo >= -INT32_MAX && hi <= INT32_MAX && lo * q >= -INT32_MAX && lo * q <= INT32_MAX &&
         hi * q >= -INT32_MAX && hi * q <= INT32_MAX && fits32(lo * r + b, hi * r + b, c) &&
         (lo * q < 0 ? -lo * q : lo * q) + ((lo * r + b < 0 ? -(lo * r + b) : lo * r + b) + c / 2) / c + 1 <=
             INT32_MAX &&
         (hi * q < 0 ? -hi * q : hi * q) + ((hi * r + b < 0 ? -(hi * r + b) : hi * r + b) + c / 2) / c + 1 <=
             INT32_MAX;
}

[[maybe_unused]] int64_t clamp(int64_t v, int64_t lo, int64_t hi) { return v < lo ? lo : (v > hi ? hi : v); }

// Clamps a decoded raw value to its range and records a violation.
int64_t check(int64_t raw, int64_t lo, int64_t hi, bool* bad) {
  if (raw < lo || raw > hi) *bad = true;
  return clamp(raw, lo, hi);
}

[[maybe_unused]] int32_t sat32(int64_t v) {
  return static_cast<int32_t>(clamp(v, INT64_C(-2147483648), INT64_C(2147483647)));
}

uint8_t crc_update(uint8_t crc, uint8_t byte) { return kCrcTable[static_cast<uint8_t>(crc ^ byte)]; }

}  // namespace

uint8_t crc8_sae_j1850(const uint8_t* data, size_t n) {
  uint8_t crc = 0xFFu;
  for (size_t i = 0; i < n; ++i) crc = crc_update(crc, data[i]);
  return static_cast<uint8_t>(crc ^ 0xFFu);
}

uint8_t e2e_checksum(uint32_t id, const uint8_t* data, uint8_t dlc) {
  uint8_t crc = 0xFFu;
  crc = crc_update(crc, static_cast<uint8_t>((id >> 8) & 0xFFu));
  crc = crc_update(crc, static_cast<uint8_t>(id & 0xFFu));
  const unsigned n = dlc > 8u ? 7u : (dlc == 0u ? 0u : dlc - 1u);
  for (unsigned i = 0; i < n; ++i) crc = crc_update(crc, data[i]);
  return static_cast<uint8_t>(crc ^ 0xFFu);
}

void e2e_seal(uint32_t id, uint8_t* data, uint8_t dlc) {
  if (dlc == 0u || dlc > 8u) return;
  data[dlc - 1u] = e2e_checksum(id, data, dlc);
}

bool e2e_checksum_ok(uint32_t id, const uint8_t* data, uint8_t dlc) {
  if (dlc == 0u || dlc > 8u) return false;
  return data[dlc - 1u] == e2e_checksum(id, data, dlc);
}

)";
  for (const auto& m : db.messages) {
    const std::string sn = camel(m.name);
    bool any_le = false, any_be = false;
    for (const auto& s : m.signals) (s.motorola ? any_be : any_le) = true;
    // pack
    o << "void pack(const " << sn << "& m, uint8_t (&data)[8]) {\n";
    o << "  uint64_t le = 0;\n  uint64_t be = 0;\n";
    for (const auto& s : m.signals) {
      const std::string word = s.motorola ? "be" : "le";
      const std::string f = "m." + snake(s.name);
      const std::string tail = ", " + std::to_string(shift_of(s)) + "u, " + std::to_string(s.length) + "u);";
      const std::string range = ", " + lit(s.raw_min) + ", " + lit(s.raw_max) + ")";
      if (m.e2e && s.name == "CHECKSUM") {
        o << "  // CHECKSUM stays 0 here: e2e_seal() writes it.\n";
        continue;
      }
      switch (hlad::dbc::field_kind(s)) {
        case FieldKind::kBool:
          o << "  " << word << " |= put(" << f << " ? 1 : 0" << tail << "\n";
          break;
        case FieldKind::kInt:
          o << "  " << word << " |= put(clamp(static_cast<int64_t>(" << f << ")" << range << tail << "\n";
          break;
        case FieldKind::kQ16: {
          Conversion k;
          if (!conversion(s, &k, why)) return false;
          o << "  " << word << " |= put(clamp(round_div(static_cast<int64_t>(" << f << ".raw()) * "
            << lit(k.p) << " - " << lit(k.q) << ", " << lit(k.r) << ")" << range << tail << "\n";
          break;
        }
      }
    }
    if (!any_le) o << "  static_cast<void>(le);\n";
    if (!any_be) o << "  static_cast<void>(be);\n";
    o << "  store(le, be, data);\n}\n\n";
    // unpack
    o << "DecodeStatus unpack(const uint8_t* data, uint8_t dlc, " << sn << "* out) {\n";
    o << "  if (dlc != " << sn << "::kLength) return DecodeStatus::kBadLength;\n";
    if (any_le) o << "  const uint64_t le = load_le(data, dlc);\n";
    if (any_be) o << "  const uint64_t be = load_be(data, dlc);\n";
    if (!any_le && !any_be) o << "  static_cast<void>(data);\n  static_cast<void>(out);\n";
    o << "  bool bad = false;\n";
    for (const auto& s : m.signals) {
      const std::string get = std::string(s.is_signed ? "get_s(" : "get_u(") + (s.motorola ? "be" : "le") +
                              ", " + std::to_string(shift_of(s)) + "u, " + std::to_string(s.length) + "u)";
      const std::string raw = "check(" + get + ", " + lit(s.raw_min) + ", " + lit(s.raw_max) + ", &bad)";
      const std::string f = "out->" + snake(s.name);
      switch (hlad::dbc::field_kind(s)) {
        case FieldKind::kBool:
          o << "  " << f << " = " << raw << " != 0;\n";
          break;
        case FieldKind::kInt:
          o << "  " << f << " = static_cast<" << int_type(s) << ">(" << raw << ");\n";
          break;
        case FieldKind::kQ16: {
          Conversion k;
          if (!conversion(s, &k, why)) return false;
          if (fits_int32(s, k)) {
            o << "  static_assert(fits32(" << lit(s.raw_min) << " * " << lit(k.a) << " + " << lit(k.b) << ", "
              << lit(s.raw_max) << " * " << lit(k.a) << " + " << lit(k.b) << ", " << lit(k.c) << "), \""
              << s.name << ": 32-bit decode\");\n";
            o << "  " << f << " = hlad::Q16::from_raw(round_div32(static_cast<int32_t>(" << raw << " * "
              << lit(k.a) << " + " << lit(k.b) << "), static_cast<int32_t>(" << lit(k.c) << ")));\n";
          } else if (splits_int32(s, k)) {
            const std::string q = lit(k.a / k.c), r = lit(k.a % k.c);
            o << "  static_assert(splits32(" << lit(s.raw_min) << ", " << lit(s.raw_max) << ", " << q << ", "
              << r << ", " << lit(k.b) << ", " << lit(k.c) << "), \"" << s.name << ": 32-bit decode\");\n";
            o << "  " << f << " = hlad::Q16::from_raw(split_div32(static_cast<int32_t>(" << raw << "), " << q
              << ", " << r << ", " << lit(k.b) << ", " << lit(k.c) << "));\n";
          } else {
            o << "  " << f << " = hlad::Q16::from_raw(sat32(round_div(" << raw << " * " << lit(k.a) << " + "
              << lit(k.b) << ", " << lit(k.c) << ")));\n";
          }
          break;
        }
      }
    }
    o << "  return bad ? DecodeStatus::kOutOfRange : DecodeStatus::kOk;\n}\n\n";
  }
  o << "}  // namespace " << ns << "\n";
  return true;
}

// Test/tool face: pack/unpack any message from an array of field values (Q16 raw, integer, 0/1).
void write_ops(std::ostream& o, const Database& db, const std::string& ns, const std::string& include) {
  o << "// Generated by hlad-dbcgen from " << base_name(db.file)
    << ". Host tests and tools only.\n"
       "#pragma once\n\n#include \""
    << include << "\"\n\nnamespace " << ns
    << " {\n\n"
       "struct MessageOps {\n  uint32_t id;\n  uint8_t length;\n  const char* name;\n  int first_signal;  // "
       "index into kSignals\n"
       "  int signal_count;\n  void (*pack)(const int64_t* values, uint8_t (&data)[8]);\n"
       "  DecodeStatus (*unpack)(const uint8_t* data, uint8_t dlc, int64_t* values);\n};\n\n"
       "namespace ops_detail {\n";
  for (const auto& m : db.messages) {
    const std::string sn = camel(m.name);
    o << "inline void pack_" << sn << "(const int64_t* v, uint8_t (&data)[8]) {\n  " << sn << " m;\n";
    for (size_t i = 0; i < m.signals.size(); ++i) {
      const Signal& s = m.signals[i];
      const std::string f = "m." + snake(s.name);
      switch (hlad::dbc::field_kind(s)) {
        case FieldKind::kBool:
          o << "  " << f << " = v[" << i << "] != 0;\n";
          break;
        case FieldKind::kInt:
          o << "  " << f << " = static_cast<" << int_type(s) << ">(v[" << i << "]);\n";
          break;
        case FieldKind::kQ16:
          o << "  " << f << " = hlad::Q16::from_raw(static_cast<int32_t>(v[" << i << "]));\n";
          break;
      }
    }
    if (m.signals.empty()) o << "  static_cast<void>(v);\n";
    o << "  pack(m, data);\n}\n";
    o << "inline DecodeStatus unpack_" << sn << "(const uint8_t* data, uint8_t dlc, int64_t* v) {\n  " << sn
      << " m;\n  const DecodeStatus st = unpack(data, dlc, &m);\n";
    for (size_t i = 0; i < m.signals.size(); ++i) {
      const Signal& s = m.signals[i];
      const std::string f = "m." + snake(s.name);
      if (hlad::dbc::field_kind(s) == FieldKind::kQ16) {
        o << "  v[" << i << "] = " << f << ".raw();\n";
      } else {
        o << "  v[" << i << "] = static_cast<int64_t>(" << f << ");\n";
      }
    }
    if (m.signals.empty()) o << "  static_cast<void>(v);\n";
    o << "  return st;\n}\n";
  }
  o << "}  // namespace ops_detail\n\ninline constexpr MessageOps kMessageOps[] = {\n";
  int first = 0;
  for (const auto& m : db.messages) {
    const std::string sn = camel(m.name);
    o << "    {0x" << std::hex << m.id << std::dec << "u, " << m.dlc << ", " << c_string(m.name) << ", "
      << first << ", " << m.signals.size() << ", ops_detail::pack_" << sn << ", ops_detail::unpack_" << sn
      << "},\n";
    first += static_cast<int>(m.signals.size());
  }
  o << "};\n\n}  // namespace " << ns << "\n";
}

// Bits of a classic standard-id data frame with worst-case stuffing.
long frame_bits(unsigned dlc) {
  return 47 + 8 * static_cast<long>(dlc) + (34 + 8 * static_cast<long>(dlc) - 1) / 4;
}

void report(const Database& db) {
  const double bitrate = static_cast<double>(db.baudrate ? db.baudrate : 500000);
  double total = 0;
  std::printf("%-22s %6s %4s %7s %8s %4s %6s %10s\n", "message", "id", "dlc", "period", "timeout", "e2e",
              "secoc", "bit/s");
  for (const auto& m : db.messages) {
    const double bps =
        m.cycle_time_ms > 0 ? frame_bits(m.dlc) * 1000.0 / static_cast<double>(m.cycle_time_ms) : 0.0;
    total += bps;
    std::printf("%-22s 0x%03X %4u %5lldms %6lldms %4s %6s %10.0f\n", m.name.c_str(), m.id, m.dlc,
                static_cast<long long>(m.cycle_time_ms), static_cast<long long>(m.timeout_ms),
                m.e2e ? "yes" : "no", m.secured ? "yes" : "no", bps);
  }
  std::printf("bus load (worst-case stuffing): %.0f bit/s of %.0f = %.2f %%\n", total, bitrate,
              100.0 * total / bitrate);
}

bool write_file(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  if (!out) {
    std::fprintf(stderr, "hlad-dbcgen: cannot write %s\n", path.c_str());
    return false;
  }
  out << content;
  return static_cast<bool>(out);
}

}  // namespace

int main(int argc, char** argv) {
  std::string in, header, source, ops, ns = "hlad::can", include = "hlad/can_codec.hpp";
  bool check_only = false, want_report = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) return false;
      *out = argv[++i];
      return true;
    };
    bool ok = true;
    if (a == "--header")
      ok = value(&header);
    else if (a == "--source")
      ok = value(&source);
    else if (a == "--ops")
      ok = value(&ops);
    else if (a == "--namespace")
      ok = value(&ns);
    else if (a == "--include")
      ok = value(&include);
    else if (a == "--check")
      check_only = true;
    else if (a == "--report")
      want_report = true;
    else if (!a.empty() && a[0] != '-' && in.empty())
      in = a;
    else
      ok = false;
    if (!ok) {
      in.clear();
      break;
    }
  }
  if (in.empty() || (!check_only && !want_report && (header.empty() || source.empty()))) {
    std::fprintf(
        stderr,
        "usage: hlad-dbcgen IN.dbc --header OUT.hpp --source OUT.cpp [--ops OUT.hpp] "
        "[--namespace NS] [--include NAME] [--report]\n       hlad-dbcgen IN.dbc --check|--report\n");
    return 2;
  }
  Database db;
  hlad::dbc::Error err;
  if (!hlad::dbc::load_dbc(in, &db, &err)) {
    std::fprintf(stderr, "%s\n", err.to_string().c_str());
    return 1;
  }
  if (want_report) report(db);
  if (check_only || header.empty()) return 0;
  std::ostringstream h, c, p;
  write_header(h, db, ns);
  std::string why;
  if (!write_source(c, db, ns, include, &why)) {
    std::fprintf(stderr, "%s:1: %s\n", in.c_str(), why.c_str());
    return 1;
  }
  if (!write_file(header, h.str()) || !write_file(source, c.str())) return 1;
  if (!ops.empty()) {
    write_ops(p, db, ns, include);
    if (!write_file(ops, p.str())) return 1;
  }
  return 0;
}
