// The square root of a 64-bit word in 32-bit words: kernel::isqrt64's result (the root rounded to
// nearest) from one 32-bit root of the high word and one Karatsuba step on the M4's UDIV, instead
// of isqrt64's 32 steps on 64-bit words.
#pragma once

#include <cstdint>

#include "firmware/fixed/fixed.hpp"

namespace hlad::fx {
namespace kernel {
// round(sqrt(v)) as isqrt64 rounds it: v >= (root + 1/2)^2 rounds up, at most 2^32 - 1.
uint32_t isqrt64_words(uint64_t v);
}  // namespace kernel

// fx::sqrt (fixmath.hpp) on isqrt64_words: the same result; x <= 0 gives 0.
template <typename R, int F>
Fixed<R, F> sqrt_words(Fixed<R, F> x) {
  static_assert(F <= 32, "sqrt needs raw << F to fit 63 bits");
  if (x.raw() <= 0) {
    return Fixed<R, F>::zero();
  }
  const uint64_t scaled = static_cast<uint64_t>(static_cast<int64_t>(x.raw())) << F;
  return Fixed<R, F>::from_wide_raw(static_cast<int64_t>(kernel::isqrt64_words(scaled)));
}

}  // namespace hlad::fx
