// The study's roads in SUMO (docs/traffic.md, "The road" and "Roads"): the paper's road
// (docs/model.md, "Frame, units and road"; the default), a curved two-lane road and a three-lane
// motorway, each with lanes of [road]'s width whose centres lie where the ECU's lanes are
// (lane k at right_lane_centre + k lane_width in the road frame), in SUMO's ground frame without
// a net offset, long enough for every episode the command accepts. Their sources are
// road/<name>.nod.xml and road/<name>.edg.xml; the build makes <name>.net.xml from them.
#pragma once

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "hlad/params.hpp"
#include "host_sim/loop/road.hpp"

namespace hlad::sim::road {

inline constexpr const char* kEdge = "road";   // the first edge of every net (lanes road_0, road_1, ...)
inline constexpr const char* kRoute = "road";  // the route over it (demand/host.add.xml)
inline constexpr const char* kHostId = "host";
inline constexpr const char* kHostType = "host";  // the host's vType (demand/host.add.xml)

// The host's front bumper at insertion, in the road frame: 300 m of road behind it for the
// traffic to settle (every road starts 300 m before it).
inline constexpr double kHostInsertX = 0.0;
inline constexpr int kHostInsertLane = 0;  // the right lane, the paper's start lane

inline constexpr double kSensorRange = 150.0;  // m | choice: object slots within +-150 m (DBC DX +-200 m)
inline constexpr double kWatchRange = 200.0;   // m | choice: metrics see every vehicle within 200 m
// The slowest class of the default demand: trucks at speedFactor >= 0.6 of the limit
// (demand/traffic.add.xml).
inline constexpr double kSlowestShare = 0.6;
inline constexpr double kMinWarmup = 60.0;  // s | choice: the first cars reach the host and settle

// The curve's arcs: the reference line's radius (lane 0's centre at 253 m, lane 1's at 249 m on
// the left arc), entered and left over clothoids as a road is built.
inline constexpr double kCurveRadius = 250.0;   // m | the curve scene's radius (host_sim/loop/scenario.hpp)
inline constexpr double kCurveClothoid = 60.0;  // m | choice: as the curve scene (host_sim/loop/scenario.hpp)
inline constexpr double kCurveArc = 400.0;      // m | choice: 1.6 rad, 24 s at 16.67 m/s
inline constexpr double kMotorwaySpeed =
    33.0;  // m/s | choice: 119 km/h, a motorway below the 36 m/s the ECU takes

struct TrafficRoad {
  const char* name;      // --road NAME
  const char* net;       // the build's net (HLAD_TRAFFIC_DATA)
  const char* edges;     // its edges in driving order, space-separated (the route "road")
  const char* host_add;  // the route "road" over them and the host's vType (demand/)
  const char* demand;    // the densities' route files: demand/<demand><density>.rou.xml
  int lanes;
  double speed_limit;  // m/s, the net's and the lane camera's
  double start_x;      // m, where the traffic enters (road frame: distance along the road)
  double end_x;        // m, where it leaves
  bool curved;         // the road frame is not the ground frame: positions are projected on the road
  bool keep_right;     // the host's ECU drives [decision] keep_right = 1 (more than two lanes)
};

inline constexpr TrafficRoad kRoads[] = {
    {"straight", "road.net.xml", "road", "host.add.xml", "", 2, params::kRoad.v_max, -300.0, 2700.0, false,
     false},
    // One edge per segment (tools/sumo_curve_shape.py says why).
    {"curve", "curve.net.xml", "road c1 a1 c2 s2 c3 a2 c4 s3", "curve_host.add.xml", "", 2,
     params::kRoad.v_max, -300.0, 2700.0, true, false},
    {"motorway3", "motorway3.net.xml", "road", "host.add.xml", "motorway3_", 3, kMotorwaySpeed, -300.0,
     4700.0, false, true},
};
inline const TrafficRoad& default_road() {
  return kRoads[0];
}
// nullptr for a name that is not one of kRoads.
inline const TrafficRoad* find_road(const std::string& name) {
  for (const TrafficRoad& r : kRoads) {
    if (name == r.name) return &r;
  }
  return nullptr;
}

// The road as the closed loop's sensors see it (host_sim/loop/road.hpp): the paper's road with
// the lane count and limit; the curve's reference line from X = 0 on the X axis (straight before
// it): 100 m straight, a left arc and a right arc, each between two clothoids, 200 m straight
// between them, straight to the end. road/curve.edg.xml is this line's left road edge.
inline RoadSpec spec(const TrafficRoad& r) {
  RoadSpec s = paper_road();
  s.lane_count = r.lanes;
  s.speed_limit = r.speed_limit;
  if (r.curved) {
    const double k = 1.0 / kCurveRadius, c = kCurveClothoid, a = kCurveArc;
    s.segments = {
        {100.0, 0.0, 0.0}, {c, 0.0, k},       {a, k, k},
        {c, k, 0.0},       {200.0, 0.0, 0.0}, {c, 0.0, -k},
        {a, -k, -k},       {c, -k, 0.0},      {r.end_x - 100.0 - 4.0 * c - 2.0 * a - 200.0, 0.0, 0.0}};
  }
  return s;
}

inline std::vector<std::string> edges_of(const TrafficRoad& r) {
  std::vector<std::string> out;
  std::istringstream in(r.edges);
  for (std::string e; in >> e;) out.push_back(e);
  return out;
}

inline double lane_centre(int lane) {
  return params::kRoad.right_lane_centre + lane * params::kRoad.lane_width;
}
// The lane a lateral position lies in (0 the rightmost), clamped to the road's `lanes`.
inline int lane_of(double y, int lanes) {
  const int k = static_cast<int>(std::floor((y - params::kRoad.right_road_edge) / params::kRoad.lane_width));
  return std::clamp(k, 0, lanes - 1);
}

// The longest episode the road holds, in whole seconds: the host at the limit ends a watch range
// before the end.
inline double max_duration(const TrafficRoad& r) {
  return std::floor((r.end_x - kWatchRange - kHostInsertX) / r.speed_limit);
}
// The warm-up before the host enters: the slowest class that entered at t = 0 has passed the
// host's last position plus the watch range by the end of the episode, so the traffic around
// the host is the stream's, never the empty road ahead of its first vehicles.
inline double warmup_for(const TrafficRoad& r, double duration_s) {
  const double reach = kHostInsertX - r.start_x + r.speed_limit * duration_s + kWatchRange;
  return std::max(kMinWarmup, std::ceil(reach / (kSlowestShare * r.speed_limit) - duration_s));
}

}  // namespace hlad::sim::road
