// The raw result of mul<>(a, b) for a right shift of the product whose result fits int32, in 32-bit
// words: the rounding as one multiply-accumulate (SMLAL) onto the rounding term instead of mul<>'s
// rounding through the magnitude and its saturation (two branches and a 64-bit shift a product on
// the M4).
#pragma once

#include <cstdint>

namespace hlad::fx {

// round(x y / 2^S) ties away from zero is floor((x y + 2^(S-1) - [x y < 0]) / 2^S); the bias takes
// the sign from the operands' (x ^ y < 0), which differs from the product's only for x y = 0, where
// both give 0. |x y| <= 2^62, so the sum cannot overflow. The caller bounds the result within
// int32 (where mul<> does not saturate); beyond, the result is mul<>'s modulo 2^32.
template <int S>
inline int32_t mul_smlal(int32_t x, int32_t y) {
  static_assert(S > 0 && S < 32, "a right shift of the product");
  const int64_t acc = ((int64_t{1} << (S - 1)) - ((x ^ y) < 0 ? 1 : 0)) + static_cast<int64_t>(x) * y;
  return static_cast<int32_t>(acc >> S);
}

}  // namespace hlad::fx
