// What one traffic episode records for its metrics (docs/traffic.md, "Metrics"): the host and
// every vehicle within the watch range at each SUMO step, in the ECU's road frame (centres,
// distance along and offset across the road, yaw counter-clockwise from the road's direction), whoever drives
// the host. The same record for hlad's host and for SUMO's own drivers, so that one metric code measures
// both.
#pragma once

#include <string>
#include <vector>

#include "hlad/params.hpp"
#include "host_sim/loop/plant.hpp"

namespace hlad::sim {

struct TrafficVehicle {
  std::string id;                    // SUMO's vehicle id
  VehicleState state;                // centre, yaw, speed along the heading
  double accel = 0.0;                // m/s^2 in the last SUMO step
  double length = 0.0, width = 0.0;  // m
  int lane = 0;                      // the lane its centre is in (host_sim/sumo/road.hpp)
};

struct TrafficStep {
  double t = 0.0;  // s since the host entered
  TrafficVehicle host;
  std::vector<TrafficVehicle> others;        // within the watch range, sorted by id
  std::vector<std::string> sumo_collisions;  // the host's partners in SUMO's collision check
  int traffic_collisions = 0;                // SUMO collisions between other vehicles in this step
  // The ECU's status at t (hlad's host; -1: no ECU, SUMO drives the host).
  int mode = -1, decision = 0, lc_state = -1;
};

struct TrafficTrace {
  double step_s = 0.1;                       // the SUMO step
  int lanes = 2;                             // the road's lane count (host_sim/sumo/road.hpp)
  double speed_limit = params::kRoad.v_max;  // m/s, the road's
  std::vector<TrafficStep> steps;
};

}  // namespace hlad::sim
