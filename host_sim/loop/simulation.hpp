// One closed-loop run: the plant (1 ms RK4), its sensors and actuator side on one side of a CAN
// bus, the ECU on the other (an EcuLink), lock-stepped per 10 ms cycle, in a World of other road
// users (the paper's scripted scenes unless the caller brings another).
#pragma once

#include <string>
#include <vector>

#include "host_sim/loop/driver.hpp"
#include "host_sim/loop/ecu_link.hpp"
#include "host_sim/loop/metrics.hpp"
#include "host_sim/loop/road.hpp"
#include "host_sim/loop/run_files.hpp"
#include "host_sim/loop/scenario.hpp"
#include "host_sim/loop/world.hpp"

namespace hlad::sim {

class FaultInjector;  // host_sim/loop/faults.hpp

struct RunOptions {
  ScenarioId id;
  double duration_s = kRunDuration;
  std::string out_dir;        // empty: write nothing
  bool write_can_log = true;  // DIR/can.log
  bool progress = false;      // a progress line on stderr
  // The other road users; nullptr: the scripted world of `id` (host_sim/loop/scripted_world.hpp).
  World* world = nullptr;
  // A driver steering V1 (driven = kDrivenHost: its commands replace the ECU's at the host's
  // actuators; the ECU keeps running) or V2 (kDrivenNeighbour: the world hands V2 over).
  Driver* driver = nullptr;
  int driven = kDrivenNeighbour;
  // The road (host_sim/loop/road.hpp); nullptr: the paper's straight two-lane road.
  const RoadSpec* road = nullptr;
  // Faults on the bus path (host_sim/loop/faults.hpp), or none.
  FaultInjector* faults = nullptr;
};

struct RunResult {
  std::vector<Sample> samples;  // 100 Hz, t = 0 .. duration
  Metrics metrics;
  RunFacts facts;
  std::string error;  // non-empty: the run failed
  // Beside samples (whose positions are in the road frame): the host's lane and its ground pose.
  std::vector<LaneView> lane;
  std::vector<VehicleState> ground;
};

RunResult run_scenario(const RunOptions& opt, EcuLink& link);

// Writes trajectory.csv and metrics.json (and can.log during the run) into opt.out_dir.
bool write_run_files(const RunOptions& opt, const RunResult& r, std::string* err);

}  // namespace hlad::sim
