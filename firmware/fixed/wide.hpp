// Wide-integer helpers for kernels that keep their own raw formats beyond Fixed's operators (the
// steering's 48-fraction-bit states, the game's Q8 squares and Q10 cost sums): int64 products,
// their roundings and saturations, and one 96-bit product. No __int128 (arm-none-eabi has none).
#pragma once

#include <cstdint>
#include <limits>

namespace hlad::wide {

// (a * b + 2^(s-1)) >> s: the product rounded half up (ties towards +infinity), s in [1, 62].
// The caller guarantees that a * b + 2^(s-1) fits int64 (the ranges are proved where it is used).
constexpr int64_t mul_round_up(int64_t a, int64_t b, int s) {
  return (a * b + (int64_t{1} << (s - 1))) >> s;
}

// a + b saturated to the int64 range.
constexpr int64_t add_sat(int64_t a, int64_t b) {
  constexpr int64_t kMax = std::numeric_limits<int64_t>::max();
  constexpr int64_t kMin = std::numeric_limits<int64_t>::min();
  if (b > 0 && a > kMax - b) return kMax;
  if (b < 0 && a < kMin - b) return kMin;
  return a + b;
}

constexpr int64_t clamp(int64_t v, int64_t lo, int64_t hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

// round(a * b / 2^s), ties away from zero, saturated to int64; s in [0, 95] (s >= 96 gives 0).
// The 96-bit product is built from 32-bit halves.
int64_t mul_shift(int64_t a, int32_t b, int s);

// mul_shift for s in [1, 32] where the caller has proved |a * b / 2^s| < 2^62 (no saturation): the
// same result from two 32 x 32 -> 64 products instead of the general 96-bit path. With a = hi 2^32
// + lo (hi signed, lo unsigned), a b / 2^s = hi b 2^(32-s) + lo b / 2^s: only the second term has
// bits to drop; rounded half up, then a tie of a negative product one lower (ties away from zero).
constexpr int64_t mul_shift_le32(int64_t a, int32_t b, int s) {
  const int64_t high = static_cast<int64_t>(static_cast<int32_t>(a >> 32)) * b;
  const int64_t low = static_cast<int64_t>(static_cast<uint32_t>(a & 0xFFFFFFFFU)) * b;  // |.| < 2^63
  const int64_t half = int64_t{1} << (s - 1);
  const bool tie = (static_cast<uint64_t>(low) & ((uint64_t{1} << s) - 1U)) == static_cast<uint64_t>(half);
  const bool negative = (a < 0) != (b < 0);  // a tie has a, b != 0
  return high * (int64_t{1} << (32 - s)) + ((low + half) >> s) - (tie && negative ? 1 : 0);
}

}  // namespace hlad::wide
