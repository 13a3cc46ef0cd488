// The default study road in SUMO (docs/traffic.md, "The road"): the paper's road (docs/model.md,
// "Frame, units and road"), two lanes of 4 m, straight, the speed limit v_max, in SUMO's ground
// frame = the ECU's (no net offset), long enough for every episode the command accepts. Its
// sources are road/road.nod.xml and road/road.edg.xml; the build makes road.net.xml from them.
#pragma once

#include <algorithm>
#include <cmath>

#include "hlad/params.hpp"

namespace hlad::sim::road {

inline constexpr const char* kEdge = "road";   // the one edge (lanes road_0, road_1)
inline constexpr const char* kRoute = "road";  // the route over it (demand/host.add.xml)
inline constexpr const char* kHostId = "host";
inline constexpr const char* kHostType = "host";  // the host's vType (demand/host.add.xml)

inline constexpr double kStartX = -300.0;  // m, where the traffic enters (road.nod.xml)
inline constexpr double kEndX = 2700.0;    // m, where it leaves
// The host's front bumper at insertion: 300 m of road behind it for the traffic to settle.
inline constexpr double kHostInsertX = 0.0;
inline constexpr int kHostInsertLane = 0;  // the right lane, the paper's start lane

inline constexpr double kSensorRange = 150.0;  // m | choice: object slots within +-150 m (DBC DX +-200 m)
inline constexpr double kWatchRange = 200.0;   // m | choice: metrics see every vehicle within 200 m
// The slowest class of the default demand: trucks at speedFactor >= 0.6 (demand/traffic.add.xml).
inline constexpr double kSlowestSpeed = 0.6 * params::kRoad.v_max;  // m/s
inline constexpr double kMinWarmup = 60.0;  // s | choice: the first cars reach the host and settle

inline int lane_count() {
  return static_cast<int>(
      std::lround((params::kRoad.left_road_edge - params::kRoad.right_road_edge) / params::kRoad.lane_width));
}
// The lane a lateral position lies in (0 the rightmost), clamped to the road.
inline int lane_of(double y) {
  const int k = static_cast<int>(std::floor((y - params::kRoad.right_road_edge) / params::kRoad.lane_width));
  return std::clamp(k, 0, lane_count() - 1);
}
inline double lane_centre(int lane) {
  return params::kRoad.right_lane_centre + lane * params::kRoad.lane_width;
}

// The longest episode the road holds, in whole seconds: the host at v_max ends a watch range
// before the end.
inline double max_duration() {
  return std::floor((kEndX - kWatchRange - kHostInsertX) / params::kRoad.v_max);
}
// The warm-up before the host enters: the slowest class that entered at t = 0 has passed the
// host's last position plus the watch range by the end of the episode, so the traffic around
// the host is the stream's, never the empty road ahead of its first vehicles.
inline double warmup_for(double duration_s) {
  const double reach = kHostInsertX - kStartX + params::kRoad.v_max * duration_s + kWatchRange;
  return std::max(kMinWarmup, std::ceil(reach / kSlowestSpeed - duration_s));
}

}  // namespace hlad::sim::road
