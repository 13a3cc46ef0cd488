// Minimal-risk manoeuvres (docs/model.md, "Minimal-risk manoeuvres"): what the ECU keeps driving
// on when part of its inputs is lost.
//  1. EgoEstimate: the host's state from what is left. Each part (speed and yaw from ego motion,
//     position from ego pose) is the measurement while its message is valid, otherwise the last
//     estimate carried one cycle further by the kinematic model (Eq. 1-4) under the measured wheel
//     angle and a_x (the commanded ones when the actuator status is lost too).
//  2. TrackCoast: an object whose messages are lost is predicted at its last speed along its lane
//     for track_coast, then counts as unknown.
//  3. MrmTimer: the time since the ECU left active; after degraded_stop_after a controlled stop.
// Pure computation, no I/O, no clock (one call per 10 ms cycle).
#pragma once

#include <cstdint>

#include "firmware/fixed/units.hpp"
#include "firmware/supervisor/supervisor.hpp"
#include "firmware/vehicle/vehicle_model.hpp"

namespace hlad::supervisor {

// ---- the host's best estimate ---------------------------------------------------------------

struct EgoMeasurement {
  bool motion_valid;        // VEH_EgoMotion valid: v_x and yaw measured
  bool pose_valid;          // VEH_EgoPose valid: x and y measured
  bool steer_valid;         // VEH_SteerStatus valid: the wheel angle measured
  bool powertrain_valid;    // VEH_PowertrainStatus valid: a_x measured
  vehicle::State measured;  // the held measurements (the valid parts are used)
  Radians delta_meas;
  MetersPerSecond2 a_meas;
  Radians delta_cmd;  // the last command sent (used when the wheel angle is not measured)
  MetersPerSecond2 a_cmd;
};

class EgoEstimate {
 public:
  void configure(const vehicle::Params& p, Period dt) {
    model_.configure(p);
    dt_ = dt;
  }
  void reset();
  // One cycle: predict the last estimate, then take every valid measured part.
  const vehicle::State& step(const EgoMeasurement& m);
  const vehicle::State& state() const { return est_; }
  // Both ego messages have been valid at least once: there is an estimate to carry on.
  bool seeded() const { return seeded_; }

 private:
  vehicle::Model model_{};
  Period dt_ = Period::zero();
  vehicle::State est_{};
  bool have_motion_ = false;
  bool have_pose_ = false;
  bool seeded_ = false;
};

// ---- lost tracks ----------------------------------------------------------------------------

struct CoastedTrack {
  bool valid = false;         // a track to use this cycle (live, or coasting inside track_coast)
  bool live = false;          // measured this cycle
  Meters x = Meters::zero();  // ground frame
  Meters y = Meters::zero();
  MetersPerSecond v_x = MetersPerSecond::zero();
  Meters length = Meters::zero();
  Meters width = Meters::zero();
  Q16 kappa = Q16::zero();
  uint8_t track_id = 0;
  MetersPerSecond v_y = MetersPerSecond::zero();  // lateral speed (road frame) while live
  uint16_t age = 0;                               // cycles since the last measurement
};

class TrackCoast {
 public:
  void configure(uint16_t coast_cycles, Period dt) {
    coast_cycles_ = coast_cycles;
    dt_ = dt;
  }
  void reset();
  // Slot k measured this cycle (its messages valid and consistent).
  void live(int k, const CoastedTrack& measured);
  // Slot k's messages are lost: predict it one cycle at its last speed; unknown after track_coast.
  void lost(int k);
  // Slot k is empty by sound messages (the object left the sensor's view): nothing to coast.
  void clear(int k);
  const CoastedTrack& track(int k) const { return slot_[k]; }

 private:
  CoastedTrack slot_[kObjectSlots] = {};
  uint16_t coast_cycles_ = 0;
  Period dt_ = Period::zero();
};

// ---- time outside active --------------------------------------------------------------------

class MrmTimer {
 public:
  void configure(uint16_t stop_cycles) { stop_cycles_ = stop_cycles; }
  void reset() { cycles_ = 0; }
  // One cycle in `mode`; true when the controlled stop is due (degraded for degraded_stop_after
  // since the ECU left active, counting the time in fault).
  bool step(Mode mode);
  uint16_t cycles() const { return cycles_; }

 private:
  uint16_t stop_cycles_ = 0;
  uint16_t cycles_ = 0;
};

}  // namespace hlad::supervisor
