// Independent oracles for the generated CAN codec: a bit-serial CRC-8/SAE-J1850 (the codec uses
// a table), DBC bit extraction walking the frame bit by bit per the DBC definition (the codec
// uses 64-bit word shifts), and physical values in double precision (the codec uses integer
// rationals). Plus the table-driven round trip shared by both codec tests.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace can_oracle {

// CRC-8/SAE-J1850 as an LFSR, one message bit at a time, MSB first: x^8 + x^4 + x^3 + x^2 + 1.
inline uint8_t crc8_bitwise(const uint8_t* d, size_t n) {
  unsigned crc = 0xFFu;
  for (size_t i = 0; i < n; ++i) {
    for (int b = 7; b >= 0; --b) {
      const unsigned in = (d[i] >> b) & 1u;
      const unsigned top = (crc >> 7) & 1u;
      crc = (crc << 1) & 0xFFu;
      if (top ^ in) crc ^= 0x1Du;
    }
  }
  return static_cast<uint8_t>(crc ^ 0xFFu);
}

// The E2E checksum by its definition: CRC over id >> 8, id & 0xFF, then the payload bytes other
// than the last (CHECKSUM) byte.
inline uint8_t e2e_oracle(uint32_t id, const uint8_t* data, unsigned dlc) {
  uint8_t buf[10] = {static_cast<uint8_t>(id >> 8), static_cast<uint8_t>(id & 0xFFu)};
  for (unsigned i = 0; i + 1 < dlc; ++i) buf[2 + i] = data[i];
  return crc8_bitwise(buf, 2 + (dlc > 0 ? dlc - 1 : 0));
}

inline unsigned frame_bit(const uint8_t* d, unsigned n) {
  return (d[n / 8] >> (n % 8)) & 1u;
}

// Next bit position when walking a Motorola signal from its MSB (DBC sawtooth numbering).
inline unsigned motorola_next(unsigned n) {
  return (n % 8 == 0) ? n + 15 : n - 1;
}

// Raw bits of a signal, walked one bit at a time from the DBC start bit.
inline uint64_t get_raw(const uint8_t* d, unsigned start, unsigned len, bool motorola) {
  uint64_t v = 0;
  unsigned n = start;
  for (unsigned k = 0; k < len; ++k) {
    if (motorola) {
      v = (v << 1) | frame_bit(d, n);
      n = motorola_next(n);
    } else {
      v |= static_cast<uint64_t>(frame_bit(d, start + k)) << k;
    }
  }
  return v;
}

// Writes a signal's raw bits, walked one bit at a time from the DBC start bit (get_raw's inverse).
inline void set_raw(uint8_t* d, unsigned start, unsigned len, bool motorola, uint64_t v) {
  unsigned n = start;
  for (unsigned k = 0; k < len; ++k) {
    const unsigned pos = motorola ? n : start + k;
    const unsigned bit = static_cast<unsigned>(motorola ? (v >> (len - 1 - k)) & 1u : (v >> k) & 1u);
    d[pos / 8] = static_cast<uint8_t>((d[pos / 8] & ~(1u << (pos % 8))) | (bit << (pos % 8)));
    if (motorola) n = motorola_next(n);
  }
}

// The frame bits a signal occupies (bit n of the frame = bit n%8 of byte n/8).
inline uint64_t occupied(unsigned start, unsigned len, bool motorola) {
  uint64_t m = 0;
  unsigned n = start;
  for (unsigned k = 0; k < len; ++k) {
    m |= uint64_t{1} << (motorola ? n : start + k);
    if (motorola) n = motorola_next(n);
  }
  return m;
}

inline int64_t to_signed(uint64_t raw, unsigned len, bool is_signed) {
  if (is_signed && ((raw >> (len - 1)) & 1u)) return static_cast<int64_t>(raw) - (int64_t{1} << len);
  return static_cast<int64_t>(raw);
}

// Physical value of a raw value, as the codec's field representation: Q16 raw (round to
// nearest, half away from zero) for scaled signals, else the integer itself.
template <typename Sig>
int64_t field_of_raw(const Sig& s, int64_t raw) {
  if (static_cast<int>(s.kind) != 2) return raw;
  const double phys =
      static_cast<double>(raw) * static_cast<double>(s.factor_num) / static_cast<double>(s.factor_den) +
      static_cast<double>(s.offset_num) / static_cast<double>(s.offset_den);
  return std::llround(phys * 65536.0);
}

inline uint64_t xorshift(uint64_t* s) {
  *s ^= *s << 13;
  *s ^= *s >> 7;
  *s ^= *s << 17;
  return *s;
}

struct RoundTripResult {
  int signal_checks = 0;
  int failures = 0;
};

// For every message: all signals at their raw minimum, at their raw maximum, then `random_frames`
// frames of uniformly random raw values. Each frame: field values from the double oracle -> pack
// -> every signal's bits read back by the bit walker must equal the chosen raw (CHECKSUM: 0,
// pack leaves it to e2e_seal), unoccupied bits must be 0 -> unpack must give kOk and the same
// field values.
template <typename Sig, size_t NS, typename Ops, size_t NM>
RoundTripResult round_trip_all(const Sig (&sigs)[NS], const Ops (&ops)[NM], int random_frames) {
  RoundTripResult r;
  uint64_t seed = 0x9E3779B97F4A7C15ull;
  for (size_t mi = 0; mi < NM; ++mi) {
    const Ops& op = ops[mi];
    for (int frame = 0; frame < random_frames + 2; ++frame) {
      int64_t raw[64];
      int64_t values[64];
      int64_t back[64];
      uint64_t used = 0;
      for (int k = 0; k < op.signal_count; ++k) {
        const Sig& s = sigs[op.first_signal + k];
        const uint64_t span = static_cast<uint64_t>(s.raw_max - s.raw_min) + 1u;
        raw[k] = frame == 0   ? s.raw_min
                 : frame == 1 ? s.raw_max
                              : s.raw_min + static_cast<int64_t>(xorshift(&seed) % span);
        values[k] = field_of_raw(s, raw[k]);
        used |= occupied(s.start_bit, s.length, s.motorola);
      }
      uint8_t data[8];
      std::memset(data, 0xA5, sizeof data);
      op.pack(values, data);
      for (int k = 0; k < op.signal_count; ++k) {
        const Sig& s = sigs[op.first_signal + k];
        const bool is_checksum = std::strcmp(s.name, "CHECKSUM") == 0;
        const int64_t want = is_checksum ? 0 : raw[k];
        const int64_t got =
            to_signed(get_raw(data, s.start_bit, s.length, s.motorola), s.length, s.is_signed);
        ++r.signal_checks;
        if (got != want) {
          ++r.failures;
          std::printf("%s.%s: packed raw %lld, expected %lld (frame %d)\n", op.name, s.name,
                      static_cast<long long>(got), static_cast<long long>(want), frame);
        }
        if (is_checksum) values[k] = 0;
      }
      for (unsigned n = 0; n < 64; ++n) {
        if (!((used >> n) & 1u) && frame_bit(data, n)) {
          ++r.failures;
          std::printf("%s: unused bit %u set\n", op.name, n);
        }
      }
      const auto st2 = op.unpack(data, op.length, back);
      if (static_cast<int>(st2) != 0) {
        ++r.failures;
        std::printf("%s: unpack status %d (frame %d)\n", op.name, static_cast<int>(st2), frame);
      }
      for (int k = 0; k < op.signal_count; ++k) {
        if (back[k] != values[k]) {
          ++r.failures;
          std::printf("%s.%s: unpacked %lld, expected %lld (frame %d)\n", op.name,
                      sigs[op.first_signal + k].name, static_cast<long long>(back[k]),
                      static_cast<long long>(values[k]), frame);
        }
      }
    }
  }
  return r;
}

}  // namespace can_oracle
