#include "firmware/road/lanes.hpp"

namespace hlad::road {

// floor(offset / width) of Q16's rounded quotient, from one 32-bit division: with n = a w + b,
// the quotient rounded to Q16 (ties away from zero) floors to a + 1 exactly when b is within
// w / 2^17 of w (w - b <= floor(w / 2^17)), else to a; a negative n gives 0 while its quotient
// rounds to 0 (2^17 |n| < w), else a lane below 0. The quotient's saturation only meets
// k >= count. Widths <= 0 take the Q16 division itself.
int lane_of(const Lanes& l, Meters y) {
  const Meters offset = y - l.right_lane_centre + l.lane_width.div_int(2);
  const int32_t w = l.lane_width.raw();
  int k = -1;
  if (w <= 0) {
    k = (offset / l.lane_width).floor_int();
  } else if (offset.raw() >= 0) {
    const uint32_t n = static_cast<uint32_t>(offset.raw());
    const uint32_t uw = static_cast<uint32_t>(w);
    const uint32_t a = n / uw;
    const uint32_t b = n - a * uw;
    const uint32_t up = uw - b <= (uw >> 17) ? 1U : 0U;
    k = a + up < static_cast<uint32_t>(kMaxLanes) ? static_cast<int>(a + up) : kMaxLanes;
  } else {
    const uint32_t m = 0U - static_cast<uint32_t>(offset.raw());
    k = m <= (static_cast<uint32_t>(w) - 1U) >> 17 ? 0 : -1;
  }
  return (k < 0 || k >= l.count) ? -1 : k;
}

Meters nearest_lane_centre(const Lanes& l, Meters y) {
  Meters best = l.right_lane_centre;
  Meters best_d = abs(y - best);
  for (int k = 1; k < kMaxLanes && k < l.count; ++k) {  // bounded
    const Meters c = lane_centre(l, k);
    const Meters d = abs(y - c);
    if (d < best_d) {
      best = c;
      best_d = d;
    }
  }
  return best;
}

}  // namespace hlad::road
