// The plant's CAN side: the sensors that publish the DBC's vehicle frames at their cycle times
// (with COUNTER and CHECKSUM, host_sim/loop/vehicle_frames.hpp), and the actuator side that takes
// the ECU's commands only after their E2E check (checksum, counter +1 mod 16, timeout) and their
// SecOC verification (firmware/secoc: MAC and freshness), and counts every violation.
#pragma once

#include <cstdint>
#include <vector>

#include "firmware/secoc/secoc.hpp"
#include "hal/can.hpp"
#include "hlad/params.hpp"
#include "host_sim/loop/plant.hpp"
#include "host_sim/loop/road.hpp"
#include "host_sim/loop/vehicle_frames.hpp"
#include "host_sim/loop/world.hpp"

namespace hlad::sim {

inline constexpr uint32_t kCycleUs = kVehicleCycleMs * 1000U;  // us, the 10 ms control cycle

// The object sensor's range along the road: farther objects are not reported (an empty slot), as
// the ECU's check row expects (DX +-200 m); a run longer than 15 s leaves V3 that far behind.
inline constexpr double kObjectSensorRange = 200.0;  // m

// Publishes the vehicle frames due in 10 ms cycle k from the host and the world's objects (the
// first kObjectSlots of them, within kObjectSensorRange; the other slots are sent empty).
class SensorPublisher {
 public:
  // The simulated actuators authenticate their status with this key (the simulator: the test key).
  void provision(const secoc::Key& key) { frames_.provision(key, 0U); }
  void reset() { frames_.reset(); }
  // The road the lane camera sees (nullptr: the paper's straight road from the parameters); with
  // a road the ego pose goes out in its frame (POS_X the distance along the reference line, POS_Y
  // the offset from it, YAW relative to it), as the world's objects are (host_sim/loop/world.hpp).
  void set_road(const Road* road) { road_ = road; }
  void publish(uint32_t cycle, const Vehicle& host, const std::vector<WorldObject>& objects,
               std::vector<hal::CanFrame>* out);
  static hal::CanFrame sync_frame(uint32_t cycle, uint8_t mode_req) {
    return VehicleFrameBuilder::sync_frame(cycle, mode_req);
  }
  // STEER_AVAILABLE / PT_AVAILABLE of the next status frames.
  void set_available(bool steer, bool powertrain) { frames_.set_available(steer, powertrain); }

 private:
  VehicleFrameBuilder frames_;
  const Road* road_ = nullptr;
};

// Actuator-side reception of ECU_SteeringCmd, ECU_AccelCmd and ECU_Status.
struct CommandState {
  double steer_req = 0.0;  // rad, last accepted request
  bool steer_active = false;
  double accel_req = 0.0;  // m/s^2
  bool accel_active = false;
  // ECU_Status as last received (checked like the commands).
  bool status_valid = false;
  int mode = 0, decision = 0, lc_state = 0;
  double kappa = 0.0, target_y = 0.0;
  uint16_t fault_bits = 0;
  bool hazard = false;  // HAZARD_REQ
};

struct E2ECounters {
  uint32_t checksum_errors = 0;  // CHECKSUM mismatch: frame rejected
  uint32_t counter_errors = 0;   // COUNTER not 1..4 past the last accepted (repeat, second sender): rejected
  uint32_t length_errors = 0;    // DLC != 8: rejected
  uint32_t timeouts = 0;         // a command not received within its timeout: request withdrawn
  uint32_t accepted = 0;
  uint32_t auth_failures = 0;   // a command that failed SecOC (MAC, freshness): rejected, never applied
  uint32_t stale = 0;           // of which: outside the freshness window (replayed or old)
  uint32_t auth_fallbacks = 0;  // actuator_fallback_failures in a row: request withdrawn
};

// The actuators fall back, as for a timeout, after this many unauthentic commands in a row.
inline constexpr int kAuthFailuresToFallback = static_cast<int>(params::kSecoc.actuator_fallback_failures);
// The largest COUNTER advance the actuators accept (AUTOSAR E2E's MaxDeltaCounter): up to three
// lost frames, as the ECU's own receive check ([supervisor] max_counter_jump = 4).
inline constexpr int kMaxCounterAdvance = 4;

class ActuatorGateway {
 public:
  // The key the commands are verified with (the simulator: the test key).
  void provision(const secoc::Key& key);
  // Back to start-up: unsynchronised, nothing held (the key stays).
  void reset();
  // One frame from the bus at time now_us; frames of other ids are ignored.
  void on_frame(const hal::CanFrame& f, uint64_t now_us);
  // Timeout supervision at now_us (call once per cycle after the frames).
  void supervise(uint64_t now_us);
  // What the actuators apply: the request while it is active and fresh; once it is withdrawn (by
  // the ECU, or lost: timeout, a stream it cannot trust) a ramp from the last applied value to the
  // safe value over kFallbackRampS, not a step: the wheel straight, and the brake system's own
  // fallback deceleration kFallbackDecel (a car without a driver must not coast on into what is
  // ahead). Updated by supervise().
  double steer_target() const { return out_[0]; }
  double accel_target() const { return out_[1]; }
  // The actuator applies the ECU's requests (its command stream is not lost: no timeout, no
  // fallback after unauthentic commands in a row): STEER_AVAILABLE / PT_AVAILABLE in its status,
  // so the ECU sees when its commands are not applied.
  bool steer_following() const { return following(0); }
  bool accel_following() const { return following(1); }
  const CommandState& commands() const { return cmd_; }
  const E2ECounters& e2e() const { return e2e_; }

 private:
  // Index 0 steering, 1 accel, 2 status.
  bool check(int slot, const hal::CanFrame& f, uint64_t now_us);
  bool authentic(int slot, const hal::CanFrame& f);
  bool following(int slot) const {
    return !timed_out_[slot] && auth_failures_in_row_[slot] < kAuthFailuresToFallback;
  }
  void withdraw(int slot);
  CommandState cmd_;
  E2ECounters e2e_;
  secoc::Cmac cmac_;
  secoc::Receiver secoc_;
  int auth_failures_in_row_[2] = {0, 0};
  int last_counter_[3] = {-1, -1, -1};
  uint64_t last_ok_us_[3] = {0, 0, 0};
  bool seen_[3] = {false, false, false};
  bool timed_out_[3] = {false, false, false};
  double out_[2] = {0.0, 0.0};        // applied targets (steering rad, a_x m/s^2)
  double ramp_from_[2] = {0.0, 0.0};  // the value when the request was withdrawn
  uint64_t ramp_start_us_[2] = {0, 0};
  bool was_active_[2] = {false, false};
  bool engaged_[2] = {false, false};  // the ECU has driven the car since reset()
};

// The fallback ramp's length: production EPS and brake controllers fade an ADAS request out over
// about a second when it ends or is lost (docs/model.md, "Minimal-risk manoeuvres").
inline constexpr double kFallbackRampS = 1.0;
// The brake system's fallback when the ECU's acceleration stream is lost or withdrawn after it has
// driven the car: a moderate deceleration to a standstill, the ECU's own fault reaction
// ([supervisor] a_fault): without the ECU nobody sees the traffic, and a car that coasts on runs
// into a slower leader (interaction case 3, HLM-A, a 5 s bus hog).
inline constexpr double kFallbackDecel = -3.0;

}  // namespace hlad::sim
