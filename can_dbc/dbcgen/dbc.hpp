// hlad_dbc_parser: a strict parser for the subset of the Vector DBC format hlad uses, plus the
// semantic checks the code generator relies on. Host-only library (std::string, exceptions off
// is not required here), kept apart from hlad-dbcgen's main so a libFuzzer target can call
// parse_dbc() on arbitrary bytes.
//
// Supported: VERSION, NS_, BS_, BU_, BO_ (11-bit ids, dlc 0..8), SG_ (Intel @1 / Motorola @0,
// signed/unsigned, 1..32 bits, factor, offset, [min|max], unit, receivers), CM_ (network, BU_,
// BO_, SG_), BA_DEF_ / BA_DEF_DEF_ / BA_ (INT, HEX, FLOAT, STRING, ENUM), VAL_, VAL_TABLE_.
// BO_TX_BU_, SIG_GROUP_, EV_, ENVVAR_DATA_ are skipped. Not supported (reported as errors):
// multiplexed signals, extended (29-bit) ids, float signals (SIG_VALTYPE_), signals > 32 bits.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hlad::dbc {

// An exact decimal number from the DBC text (num/den, den > 0, reduced).
struct Rational {
  int64_t num = 0;
  int64_t den = 1;
  bool is_zero() const { return num == 0; }
  bool is_one() const { return num == den; }
  double to_double() const { return static_cast<double>(num) / static_cast<double>(den); }
};

struct ValueName {
  int64_t value = 0;
  std::string name;
};

struct Signal {
  std::string name;
  int line = 0;
  unsigned start_bit = 0;  // DBC start bit: LSB for Intel, MSB (sawtooth numbering) for Motorola
  unsigned length = 0;
  bool motorola = false;   // @0
  bool is_signed = false;  // -
  Rational factor;
  Rational offset;
  Rational minimum;
  Rational maximum;
  std::string minimum_text, maximum_text, factor_text, offset_text;
  std::string unit;
  std::vector<std::string> receivers;
  std::string comment;
  std::vector<ValueName> values;  // VAL_
  // Derived by check_dbc():
  int64_t raw_min = 0;  // the [min|max] range in raw units (ceil/floor), within the bit width
  int64_t raw_max = 0;
  unsigned first_bit = 0;  // lowest occupied bit, little-endian numbering (byte*8 + bit)
  uint64_t bit_mask = 0;   // occupied bits, little-endian numbering
};

struct Message {
  uint32_t id = 0;
  int line = 0;
  std::string name;
  unsigned dlc = 0;
  std::string sender;
  std::vector<Signal> signals;
  std::string comment;
  int64_t cycle_time_ms = 0;  // GenMsgCycleTime
  int64_t timeout_ms = 0;     // HladMsgTimeout
  bool e2e = false;           // has COUNTER and CHECKSUM (derived by check_dbc)
  int64_t data_id = 0;        // HladSecOcDataId (0: none)
  bool secured = false;       // has FRESHNESS and MAC, SecOC profile 1 (derived by check_dbc)
};

struct AttributeDef {
  std::string object;  // "", "BU_", "BO_", "SG_", "EV_"
  std::string name;
  std::string type;  // INT HEX FLOAT STRING ENUM
  double min = 0, max = 0;
  std::vector<std::string> enum_values;
  std::string default_text;
  bool has_default = false;
  int line = 0;
};

struct Database {
  std::string file;
  std::string version;
  std::vector<std::string> nodes;
  std::vector<Message> messages;
  std::vector<AttributeDef> attributes;
  std::string comment;
  int64_t baudrate = 0;  // network attribute "Baudrate" (bit/s), 0 if absent
};

struct Error {
  std::string file;
  int line = 0;
  std::string what;
  std::string to_string() const { return file + ":" + std::to_string(line) + ": " + what; }
};

// Parses DBC text. Returns false with *error set on the first syntax error. file names the
// source in error messages.
bool parse_dbc(const std::string& text, const std::string& file, Database* db, Error* error);

// The rules the generator relies on (ids, dlc, bit layout, overlaps, ranges representable in
// the bit width and in Q16, E2E signal placement, attribute values). Fills the derived fields.
bool check_dbc(Database* db, Error* error);

// Reads and parses and checks a file.
bool load_dbc(const std::string& path, Database* db, Error* error);

// Field representation of a signal in the generated code.
enum class FieldKind { kBool, kInt, kQ16 };
FieldKind field_kind(const Signal& s);

// Names in the generated code: ECU_SteeringCmd -> EcuSteeringCmd (struct), STEER_ANGLE_REQ ->
// steer_angle_req (field), MODE + "DEGRADED" -> kModeDegraded (value constant).
std::string camel(const std::string& s);
std::string snake(const std::string& s);

}  // namespace hlad::dbc
