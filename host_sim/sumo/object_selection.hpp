// Which vehicles fill the DBC's four object slots, and in which order (docs/traffic.md, "Object
// slots"): the origin-lane leader, then per target lane (left first) its leader and its
// follower, then the origin-lane leader's own leader, then the nearest others. The origin lane is the lane of
// the host's centre; the target lane is the adjacent lane the host moves towards (lateral speed above
// kLateralMotion; once its centre is past the line, moving towards the centre of its lane, the
// change's lanes: the lane it comes from is the origin, its own the target), else every adjacent
// lane: with two of them (a middle lane) their leaders and
// followers by distance, so that the three slots after the origin's leader hold the nearest
// neighbours on both sides. Only vehicles within the sensor range count; positions in the road
// frame.
#pragma once

#include <vector>

namespace hlad::sim {

inline constexpr double kLateralMotion =
    0.2;  // m/s | choice: above lane-keeping, below a lane change's ~1 m/s

struct SlotCandidate {
  double x = 0.0, y = 0.0;  // m, centre
};

// Indices into `others` of every vehicle within `range` (|dx|) of the host, in slot order: the
// roles first (each vehicle once), then the rest by distance (ties by index). Deterministic.
// lanes: the road's lane count.
std::vector<int> order_objects(double host_x, double host_y, double host_lateral_speed,
                               const std::vector<SlotCandidate>& others, double range, int lanes);

}  // namespace hlad::sim
