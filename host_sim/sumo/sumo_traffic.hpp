// One episode's SUMO side (docs/traffic.md, "Episode"): load the simulation, warm it up, insert
// the host among the traffic, then one SUMO step at a time either place hlad's host where the
// plant has it (SUMO's lane-change and speed control switched off for it) or let SUMO's own
// driver drive it; after each step read every vehicle around the host, give each a track id
// and record the step for the metrics (host_sim/sumo/traffic_trace.hpp).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "host_sim/loop/road.hpp"
#include "host_sim/sumo/road.hpp"
#include "host_sim/sumo/sumo_api.hpp"
#include "host_sim/sumo/traffic_trace.hpp"

namespace hlad::sim {

struct TrafficSetup {
  std::vector<std::string> sumo_args;  // SUMO's options: net, demand, seed, step length, models
  double step_s = 0.1;                 // s, the SUMO step (--step-length in sumo_args)
  double warmup_s = 60.0;              // s of SUMO time before the host enters
  bool hlad_drives = true;             // false: SUMO's own driver drives the host
  double insert_timeout_s = 60.0;      // s: the host not on the road by then is an error
  const road::TrafficRoad* road = &road::default_road();  // the net's road (host_sim/sumo/road.hpp)
};

// Another vehicle after the last SUMO step with what its motion between steps needs, in the road
// frame (host_sim/loop/world.hpp; on a straight road the ground frame).
struct TrackedVehicle {
  TrafficVehicle v;
  uint8_t track_id = 0;
  double vx = 0.0,
         vy = 0.0;  // m/s, velocity over the last step along and across the road (the heading's on entry)
  double yaw_rate = 0.0;  // rad/s, the heading change over the last step (0 on entry)
};

class SumoTraffic {
 public:
  explicit SumoTraffic(SumoApi& api) : api_(api) {}
  // Loads, checks the road, warms up and inserts the host; false with *err (SUMO's message).
  bool start(const TrafficSetup& setup, std::string* err);
  // One SUMO step. hlad's host: `host` is its plant state at the end of the step (centre, road frame).
  // False when SUMO failed (error()).
  bool step(const VehicleState* host);

  double t() const { return t_; }  // s since the host entered, at the last step
  double step_s() const { return setup_.step_s; }
  const road::TrafficRoad& road() const { return *setup_.road; }
  const TrafficVehicle& host() const { return host_; }
  const std::vector<TrackedVehicle>& others() const { return others_; }  // sorted by id
  const TrafficTrace& trace() const { return trace_; }
  TrafficTrace& trace() { return trace_; }
  std::string error() const;

 private:
  bool check_road(std::string* err);
  bool insert_host(std::string* err);
  void read_step();
  uint8_t track_id_for(const std::string& id);
  TrafficVehicle from_sumo(const SumoVehicle& s);
  bool check_shape(int lane, const std::vector<double>& xy, std::string* why) const;
  // SUMO's ground frame to the road frame and back (the identity on a straight road).
  VehicleState to_road(const VehicleState& ground) const;
  VehicleState to_ground(const VehicleState& on_road) const;

  SumoApi& api_;
  TrafficSetup setup_;
  Road frame_;  // the road's reference line (host_sim/sumo/road.hpp, spec), checked against the net
  double t0_ = 0.0, t_ = 0.0;
  TrafficVehicle host_;
  std::vector<TrackedVehicle> others_;
  std::map<std::string, TrafficVehicle> dims_;  // length, width per vehicle id (fixed)
  std::map<std::string, uint8_t> track_ids_;
  uint8_t next_track_ = 1;
  TrafficTrace trace_;
  std::string fail_;
};

// The ECU frame from SUMO's and back: SUMO reports the front bumper and a compass heading.
VehicleState centre_of(double front_x, double front_y, double angle_deg, double speed, double length);
void front_of(const VehicleState& centre, double length, double* x, double* y, double* angle_deg);

}  // namespace hlad::sim
