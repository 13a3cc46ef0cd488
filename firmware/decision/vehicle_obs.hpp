// One tracked vehicle as the decision sees it (ground frame, CG), and the default footprint used
// where the object list reports none.
#pragma once

#include <cstdint>

#include "firmware/decision/params.hpp"

namespace hlad::decision {

struct VehicleObs {
  bool valid;
  Meters x, y;
  MetersPerSecond v_x;
  Radians yaw;
  Q16 kappa;  // estimated aggressiveness, [0, 1]
  Meters length, width;
  uint8_t track_id;
  // Lateral speed in the road frame (+Y left; 0: keeps its Y): where its footprint is going
  // (docs/model.md, "Lateral speed of the tracks").
  MetersPerSecond v_y;
};

// The footprint of o; a size not reported (<= 0) is the parameter file's vehicle size.
inline Meters length_of(const Params& p, const VehicleObs& o) {
  return o.length > Meters::zero() ? o.length : p.default_length;
}
inline Meters width_of(const Params& p, const VehicleObs& o) {
  return o.width > Meters::zero() ? o.width : p.default_width;
}

// The object list's entry `index`, or an invalid one when the index names none (-1 or beyond).
inline VehicleObs pick(const VehicleObs (&objects)[kMaxObjects], int index) {
  if (index < 0 || index >= kMaxObjects) {
    VehicleObs none{};
    none.valid = false;
    return none;
  }
  return objects[index];
}

// The overlap windows of two vehicles' rectangles: the half sums of their sizes plus the margins.
inline Meters window_x(const Params& p, const VehicleObs& a, const VehicleObs& b) {
  return (length_of(p, a) + length_of(p, b)).div_int(2) + p.overlap_margin_x;
}
inline Meters window_y(const Params& p, const VehicleObs& a, const VehicleObs& b) {
  return (width_of(p, a) + width_of(p, b)).div_int(2) + p.overlap_margin_y;
}

}  // namespace hlad::decision
