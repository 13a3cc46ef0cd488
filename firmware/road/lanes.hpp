// The lanes of the straight road, computed once from [road] of the parameter file and used by the
// decision and the cycle (docs/model.md, "Frame, units and road"): lane k's centre is at
// right_lane_centre + k * lane_width, lane 0 the rightmost, Y growing to the left.
#pragma once

#include "firmware/fixed/units.hpp"
#include "hlad/params.hpp"

namespace hlad::road {

inline constexpr int kMaxLanes = 8;

struct Lanes {
  Meters right_lane_centre;  // centre of lane 0
  Meters lane_width;
  Meters right_edge;  // the road's edges: a prediction beyond them leaves the road
  Meters left_edge;
  int count;  // whole lanes between the edges, at most kMaxLanes
};

// Lanes that fit between the edges (a micrometre of slack for the decimal parameter values).
constexpr int lanes_between(const params::Road& r) {
  int lanes = 0;
  for (int k = 1; k <= kMaxLanes; ++k) {  // bounded
    if (r.right_road_edge + k * r.lane_width <= r.left_road_edge + 1e-6) {
      lanes = k;
    }
  }
  return lanes;
}

constexpr Lanes make_lanes(const params::Road& r) {
  return Lanes{Meters::from_double(r.right_lane_centre), Meters::from_double(r.lane_width),
               Meters::from_double(r.right_road_edge), Meters::from_double(r.left_road_edge),
               lanes_between(r)};
}
inline constexpr Lanes kLanes = make_lanes(params::kRoad);
static_assert(kLanes.count >= 1, "the road must hold at least one lane between its edges");

// The configured lanes with the lane camera's count (1..kMaxLanes, else unchanged): lane 0 and the
// right edge stay, the left edge is half a lane beyond the leftmost centre (docs/model.md, "Road
// geometry").
constexpr Lanes with_count(const Lanes& l, int count) {
  if (count < 1 || count > kMaxLanes) {
    return l;
  }
  return Lanes{l.right_lane_centre, l.lane_width, l.right_edge, l.right_edge + l.lane_width.mul_int(count),
               count};
}

// The lane widths the lane camera may report: the narrowest and widest public-road lanes.
inline constexpr double kLaneWidthMin = 2.5;  // m
inline constexpr double kLaneWidthMax = 5.0;  // m

// The configured lanes with the lane camera's count and width (count 1..kMaxLanes, else the
// configured lanes; a width outside [kLaneWidthMin, kLaneWidthMax], the configured width): lane 0's
// centre stays (the road frame's anchor), the edges are half a lane beyond the outer centres
// (docs/model.md, "Road geometry").
constexpr Lanes from_camera(const Lanes& l, int count, Meters width) {
  if (count < 1 || count > kMaxLanes) {
    return l;
  }
  const bool width_ok =
      width >= Meters::from_double(kLaneWidthMin) && width <= Meters::from_double(kLaneWidthMax);
  const Meters w = width_ok ? width : l.lane_width;
  const Meters right_edge = l.right_lane_centre - w.div_int(2);
  return Lanes{l.right_lane_centre, w, right_edge, right_edge + w.mul_int(count), count};
}

// The same lanes (count, width and lane 0's centre; the edges follow from them).
constexpr bool same_lanes(const Lanes& a, const Lanes& b) {
  return a.count == b.count && a.lane_width == b.lane_width && a.right_lane_centre == b.right_lane_centre;
}

inline Meters lane_centre(const Lanes& l, int lane) {
  return l.right_lane_centre + l.lane_width.mul_int(lane);
}

// Lane index of a lateral position (the lane whose half-width band holds y, a boundary belongs to
// the lane on its left), -1 outside the lanes.
int lane_of(const Lanes& l, Meters y);

// Centre of the lane nearest to y, clamped to the road's lanes (a tie goes to the right lane).
Meters nearest_lane_centre(const Lanes& l, Meters y);

}  // namespace hlad::road
