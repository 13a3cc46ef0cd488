#include "firmware/fixed/isqrt_words.hpp"

namespace hlad::fx::kernel {
namespace {

// floor(sqrt(v)) and v - root^2 for a 32-bit v, one result bit per step (16 steps).
uint32_t isqrt32(uint32_t v, uint32_t* rem) {
  uint32_t root = 0;
  uint32_t bit = 1U << 30;
  for (int i = 0; i < 16; ++i) {  // bounded: 16 result bits
    if (v >= root + bit) {
      v -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  *rem = v;
  return root;
}

}  // namespace

uint32_t isqrt64_words(uint64_t v) {
  if (v == 0U) {
    return 0U;
  }
  // Normalised: n = v 4^k with one of its top two bits set, so the high word's root s1 >= 2^15.
  const int lz = v >> 32 != 0U ? __builtin_clz(static_cast<uint32_t>(v >> 32))
                               : 32 + __builtin_clz(static_cast<uint32_t>(v));
  const int k = lz / 2;
  const uint64_t n = v << (2 * k);
  const uint32_t hi = static_cast<uint32_t>(n >> 32);
  const uint32_t lo = static_cast<uint32_t>(n);
  uint32_t r1 = 0;
  const uint32_t s1 = isqrt32(hi, &r1);  // 2^15 <= s1 < 2^16, r1 <= 2 s1
  // Karatsuba's step with base 2^16 (Zimmermann, "Karatsuba Square Root", 1999):
  // (q, u) = divmod(r1 2^16 + a1, 2 s1), s = s1 2^16 + q, r = u 2^16 + a0 - q^2, one correction.
  // r1 2^16 + a1 < 2^33: halved for the 32-bit UDIV, its low bit put back into the remainder.
  const uint32_t a1 = lo >> 16;
  const uint32_t a0 = lo & 0xFFFFU;
  const uint32_t half = (r1 << 15) + (a1 >> 1);
  const uint32_t q = half / s1;
  const uint32_t u = 2U * (half - q * s1) + (a1 & 1U);  // < 2 s1
  int64_t s = (int64_t{s1} << 16) + q;
  int64_t r = (int64_t{u} << 16) + a0 - int64_t{q} * q;
  if (r < 0) {  // one correction (the remainder is taken again below, for the rounding)
    s -= 1;
  }
  const uint32_t root = static_cast<uint32_t>(static_cast<uint64_t>(s) >> k);  // floor(sqrt(v)) < 2^32
  // Round to nearest as isqrt64: v >= (root + 1/2)^2 exactly when v - root^2 exceeds root.
  const uint64_t remainder = v - uint64_t{root} * root;
  return remainder > root && root < 0xFFFFFFFFU ? root + 1U : root;
}

}  // namespace hlad::fx::kernel
