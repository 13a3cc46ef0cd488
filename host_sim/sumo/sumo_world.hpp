// SUMO's traffic behind the closed loop's World seam (host_sim/loop/world.hpp; docs/traffic.md,
// "Steps"): the plant integrates the host at 1 ms and the ECU runs every 10 ms as in every other
// run; every SUMO step (100 ms) the host's plant state is written into SUMO and SUMO moves its
// own vehicles; between SUMO steps the other vehicles move on their last step's ground velocity
// with their heading turning at the last step's rate. objects() lists the vehicles within the
// sensor range in slot order (host_sim/sumo/object_selection.hpp), so the vehicle bus fills the
// DBC's object slots from them exactly as from the scripted scenes.
#pragma once

#include <string>
#include <vector>

#include "host_sim/loop/vehicle_frames.hpp"
#include "host_sim/loop/world.hpp"
#include "host_sim/sumo/object_selection.hpp"
#include "host_sim/sumo/sumo_traffic.hpp"

namespace hlad::sim {

// The object slots at one 10 ms cycle, for trajectory.csv.
struct SlotSample {
  double t = 0.0;
  int count = 0;                 // occupied slots, the first `count` below
  std::string id[kObjectSlots];  // SUMO's vehicle ids
  WorldObject object[kObjectSlots];
};

class SumoWorld final : public World {
 public:
  // `traffic` has started (the host is on the road); its SUMO steps happen in advance().
  // expected_cycles: room for the slot record of the run.
  SumoWorld(SumoTraffic& traffic, size_t expected_cycles);
  VehicleState host_start() const override { return start_; }
  void advance(double t, double dt, const HostPose& host) override;
  // Placed on demand (the vehicle bus reads them once per 10 ms cycle, the plant steps at 1 ms).
  const std::vector<WorldObject>& objects() const override;
  bool take_over(uint8_t, const DriverCommand&) override { return false; }

  const std::vector<SlotSample>& slots() const { return slots_; }
  // Non-empty once SUMO failed; the loop runs on with the objects frozen.
  std::string error() const { return traffic_.error(); }

 private:
  void place() const;
  void record_slots(double t);

  SumoTraffic& traffic_;
  VehicleState start_;
  long steps_per_sumo_;  // plant steps per SUMO step
  // Where and when objects() places the vehicles: the host's pose at the start of the last plant
  // step, the time at its end.
  VehicleState host_;
  double host_lateral_speed_ = 0.0, t_ = 0.0;
  mutable bool placed_ = false;
  mutable std::vector<WorldObject> moved_, objects_;
  mutable std::vector<SlotCandidate> where_;
  mutable std::vector<int> order_;  // objects_[i] is traffic_.others()[order_[i]]
  std::vector<SlotSample> slots_;
  bool failed_ = false;
};

}  // namespace hlad::sim
