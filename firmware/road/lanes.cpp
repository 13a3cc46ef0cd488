#include "firmware/road/lanes.hpp"

namespace hlad::road {

int lane_of(const Lanes& l, Meters y) {
  const Q16 offset = (y - l.right_lane_centre + l.lane_width.div_int(2)) / l.lane_width;
  const int k = offset.floor_int();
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
