// Rounded quotients of a 32-bit value scaled by 2^S in 32-bit words on the M4's UDIV: divide_round's
// result for the operands below, without libgcc's 64-bit division (the vehicle model's tan(beta)
// and yaw rates, three a steered step). Header-only: inlined into the speed-built sources.
#pragma once

#include <cstdint>

namespace hlad::fx::kernel {

// round(num * 2^S / den), ties up, for 0 <= num <= den, 0 < den < 2^32 and 16 <= S <= 31 (the
// quotient is at most 2^S). Long division in base 2^16 (Knuth's algorithm D) with the divisor
// shifted until its top bit is set: each digit's estimate from the divisor's upper half is then at
// most 2 too big, and testing it against both halves makes it exact. The dividend n 2^S = u1 2^32
// + u0 has u1 = n >> (32 - S) < d and u0's low half 0 (S >= 16): two quotient digits.
template <int S>
inline uint32_t div_unit_words(uint32_t num, uint32_t den) {
  static_assert(S >= 16 && S <= 31, "two digits and u1 < d");
  const int s = __builtin_clz(den);
  const uint32_t d = den << s;
  const uint32_t n = num << s;  // <= d: fits
  const uint32_t dh = d >> 16;  // >= 2^15 (d's top bit is set)
  const uint32_t dl = d & 0xFFFFU;
  const uint32_t u1 = n >> (32 - S);
  const uint32_t u0h = (n << S) >> 16;  // u0's digits: u0h, then 0
  uint32_t q1 = u1 / dh;
  uint32_t rhat = u1 - q1 * dh;
  for (int i = 0; i < 2 && (q1 > 0xFFFFU || q1 * dl > ((rhat << 16) | u0h)); ++i) {  // at most 2
    --q1;
    rhat += dh;
    if (rhat > 0xFFFFU) {
      break;
    }
  }
  const uint32_t r1 = ((u1 << 16) | u0h) - q1 * d;  // the true remainder is < d: exact mod 2^32
  uint32_t q0 = r1 / dh;
  rhat = r1 - q0 * dh;
  for (int i = 0; i < 2 && (q0 > 0xFFFFU || q0 * dl > (rhat << 16)); ++i) {  // at most 2
    --q0;
    rhat += dh;
    if (rhat > 0xFFFFU) {
      break;
    }
  }
  const uint32_t r = (r1 << 16) - q0 * d;  // remainder of n 2^S, 2^s times the true one
  const uint32_t q = (q1 << 16) + q0;
  return q + (r >= d - r ? 1U : 0U);  // r >= d/2 without overflow: ties up, as divide_round
}

// round(num * 2^16 / den), ties up, for num < 2^30 and 2^15 <= den < 2^24 (the quotient is below
// 2^31): the integer part, then two digits of 8 bits, each remainder times 2^8 below 2^32.
inline uint32_t div_shift16_words(uint32_t num, uint32_t den) {
  uint32_t q = num / den;
  uint32_t r = num - q * den;
  for (int i = 0; i < 2; ++i) {  // two digits of 8 bits
    const uint32_t t = r << 8;
    const uint32_t digit = t / den;
    r = t - digit * den;
    q = (q << 8) + digit;
  }
  return q + (r >= den - r ? 1U : 0U);  // r >= den/2 without overflow: ties up
}

}  // namespace hlad::fx::kernel
