// Which vehicles fill the DBC's four object slots, and in which order (docs/traffic.md, "Object
// slots"): the origin-lane leader, then per target lane (left first) its leader and its
// follower, then the nearest others. The origin lane is the lane of the host's centre; the
// target lane is the adjacent lane the host moves towards (lateral speed above
// kLateralMotion), else every adjacent lane. Only vehicles within the sensor range count.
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
std::vector<int> order_objects(double host_x, double host_y, double host_lateral_speed,
                               const std::vector<SlotCandidate>& others, double range);

}  // namespace hlad::sim
