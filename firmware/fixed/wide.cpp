#include "firmware/fixed/wide.hpp"

#include "firmware/fixed/fixed.hpp"

namespace hlad::wide {

int64_t mul_shift(int64_t a, int32_t b, int s) {
  if (a == 0 || b == 0) {
    return 0;
  }
  const bool negative = (a < 0) != (b < 0);
  const uint64_t ma = fixed_detail::magnitude(a);  // <= 2^63
  const uint64_t mb = fixed_detail::magnitude(b);  // <= 2^31
  // ma * mb = hi * 2^32 + lo with hi, lo the partial products of ma's halves (each < 2^63).
  const uint64_t lo = (ma & 0xFFFFFFFFU) * mb;
  const uint64_t hi = (ma >> 32) * mb;
  // 96-bit product as upper (bits 32..95, < 2^63 + 2^33) and low32 (bits 0..31).
  const uint64_t upper = hi + (lo >> 32);
  const uint64_t low32 = lo & 0xFFFFFFFFU;
  uint64_t mag = 0;
  if (s >= 96) {
    return 0;
  }
  if (s >= 32) {
    const int t = s - 32;
    const uint64_t round_bit = t == 0 ? (low32 >> 31) & 1U : (upper >> (t - 1)) & 1U;
    mag = (t >= 64 ? 0U : (upper >> t)) + round_bit;
  } else {
    const int up = 32 - s;  // upper must be shifted left by up bits
    if ((upper >> (63 - up)) != 0U) {
      mag = ~uint64_t{0};  // beyond int64: saturate
    } else {
      const uint64_t round_bit = s == 0 ? 0U : (low32 >> (s - 1)) & 1U;
      mag = (upper << up) + (low32 >> s) + round_bit;
    }
  }
  return fixed_detail::with_sign(mag, negative);
}

}  // namespace hlad::wide
