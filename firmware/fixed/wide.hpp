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

// round(sum_i w_i s_i / 2^S), ties away from zero, for S in [1, 31], |w_i| < 2^62, |s_i| < 2^30,
// at most four terms, the caller proving |sum / 2^S| < 2^62. w = h 2^31 + l with h = w >> 31
// (|h| <= 2^31) and l in [0, 2^31): each term is two 32 x 32 -> 64 multiply-accumulates (SMLAL)
// into exact int64 sums (|h s|, l s < 2^61 each, four of them < 2^63), so the sum is exact and
// rounded once. For one term it is mul_shift_le32 (the same rational, the same tie rule).
template <int S>
struct Dot {
  static_assert(S >= 1 && S <= 31, "the low sum's fraction must fit below 2^31");
  int64_t high = 0;  // sum h_i s_i
  int64_t low = 0;   // sum l_i s_i
  constexpr void add(int64_t w, int32_t s) {
    high += static_cast<int64_t>(static_cast<int32_t>(w >> 31)) * s;
    low += static_cast<int64_t>(static_cast<int32_t>(w & 0x7FFFFFFF)) * s;
  }
  // (high 2^31 + low) / 2^S = t + f / 2^S with t = high 2^(31-S) + (low >> S), f = low mod 2^S in
  // [0, 2^S): the sum is negative exactly when t is, and a tie (f = 2^(S-1)) rounds away from zero.
  constexpr int64_t result() const {
    const int64_t t = high * (int64_t{1} << (31 - S)) + (low >> S);
    const int64_t f = low & ((int64_t{1} << S) - 1);
    const int64_t half = int64_t{1} << (S - 1);
    return t + ((f > half || (f == half && t >= 0)) ? 1 : 0);
  }
};

namespace detail {
constexpr int64_t dot24_of(int64_t w0, int32_t s0, int64_t w1, int32_t s1) {
  Dot<24> d;
  d.add(w0, s0);
  d.add(w1, s1);
  return d.result();
}
}  // namespace detail
// Ties of both signs and the range ends (hand-worked): 2^23 / 2^24 = 0.5 -> 1, -0.5 -> -1;
// 0.75 - 0.25 = 0.5 -> 1 (two terms, one rounding); (2^62 - 1) 2^23 / 2^24 = 2^61 - 0.5 -> 2^61
// and its negative; the largest terms, (2^62 - 1)(2^30 - 1) twice with opposite signs, cancel.
static_assert(detail::dot24_of(int64_t{1} << 23, 1, 0, 0) == 1, "a positive tie rounds up");
static_assert(detail::dot24_of(int64_t{1} << 23, -1, 0, 0) == -1, "a negative tie rounds down");
static_assert(detail::dot24_of((int64_t{1} << 23) - 1, 1, 0, 0) == 0, "below the tie: 0");
static_assert(detail::dot24_of(int64_t{3} << 22, 1, int64_t{1} << 22, -1) == 1, "one rounding of the sum");
static_assert(detail::dot24_of((int64_t{1} << 62) - 1, 1 << 23, 0, 0) == (int64_t{1} << 61), "the top, +");
static_assert(detail::dot24_of(-(int64_t{1} << 62) + 1, 1 << 23, 0, 0) == -(int64_t{1} << 61), "the top, -");
static_assert(detail::dot24_of((int64_t{1} << 62) - 1, (1 << 30) - 1, -((int64_t{1} << 62) - 1),
                               (1 << 30) - 1) == 0,
              "the largest terms, exact");

}  // namespace hlad::wide
