// The distance kernels the APF (Eq. 23) and the cost's gap terms (Eq. 28/32) share, sized for the
// Cortex-M4: 32x32->64 multiplies (SMULL/UMULL) and one 32-bit UDIV, no 64-bit division (a
// __udivmoddi4 call costs ~100 instructions there).
#pragma once

#include <cstdint>

#include "firmware/fixed/units.hpp"

namespace hlad::decision {

// |a| in Q8, clamped to 255 m: beyond it the gap term is < 1.6e-5 * omega_s and the APF exponent
// is far past its cut, so the clamp changes no decision; Q8 squares then fit 32 bits.
inline constexpr uint32_t kDistClampQ8 = 255U << 8;
inline uint32_t q8_of(uint32_t magnitude_q16) {
  const uint32_t m = (magnitude_q16 >> 8) + ((magnitude_q16 >> 7) & 1U);  // rounded, no overflow
  return m > kDistClampQ8 ? kDistClampQ8 : m;
}
inline uint32_t abs_q8(Meters a) {
  return q8_of(static_cast<uint32_t>(fixed_detail::magnitude(a.raw())));
}
inline uint32_t sq_q8(uint32_t m_q8) {
  return (m_q8 * m_q8 + 128U) >> 8;
}  // <= 2^32 - 2^25

// 1 / (dx^2 + dy^2 + eps) in Q24 (Eq. 28/32 with Eq. 30/34); eps >= 1 m^2 keeps it <= 2^24.
inline uint32_t inv_gap_q24(uint32_t dx2_q8, uint32_t dy2_q8, uint32_t eps_q8) {
  return 0xFFFFFFFFU / (dx2_q8 + dy2_q8 + eps_q8);  // the sum is <= 3.4e7 in Q8
}
inline uint32_t inv_gap_q24(Meters dx, Meters dy, uint32_t eps_q8) {
  return inv_gap_q24(sq_q8(abs_q8(dx)), sq_q8(abs_q8(dy)), eps_q8);
}

}  // namespace hlad::decision
