// Fault injection on the simulator's CAN bus path (hlad-sim run --fault SPEC, repeatable).
//
// SPEC syntax:   KIND[:MSG]@START[+DURATION][,key=value]...
//   START, DURATION in seconds of simulated time (the fault is active in [START, START+DURATION));
//   MSG a DBC message name (VEH_EgoMotion) or its id (0x110).
//
//   drop:MSG@T+D              MSG is not sent.
//   corrupt:MSG@T+D[,share=S] the CHECKSUM of a share S (0..1, default 1) of MSG's frames is wrong.
//   freeze:MSG@T+D            MSG's COUNTER stays at its last value (sealed: valid CHECKSUM).
//   range:MSG@T+D[,signal=NAME][,value=V]
//                             a signal (default MSG's first physical signal) is sent at V
//                             (default: the DBC's raw maximum, outside every plausibility range),
//                             sealed with a valid CHECKSUM and COUNTER.
//   delay:MSG@T+D[,by=S]      MSG's frames arrive S seconds late (default 0.1 s, in order).
//   flood@T+D[,id=ID][,rate=R]
//                             a bus hog: R frames/s (default 4000, the 500 kbit/s bus's full rate)
//                             of identifier ID (default 0x000, the highest priority). Arbitration
//                             model: each 10 ms cycle carries 40 frames; the hog's frames win, the
//                             others go in identifier order in what is left, the rest are lost.
//   spoof:MSG@T+D[,value=V]   a second sender of ECU command MSG (ECU_SteeringCmd or ECU_AccelCmd)
//                             every cycle: valid CHECKSUM, its own COUNTER (+1 per frame, started
//                             5 ahead of the ECU's), request V (default 0.3 rad / +2 m/s^2),
//                             REQ_ACTIVE = 1.
//   forge:MSG@T+D[,value=V]   an attacker with the right COUNTER, CHECKSUM and freshness but no key:
//                             after each ECU frame of command MSG, a frame with the next COUNTER
//                             and freshness value, request V (defaults as spoof), a guessed MAC.
//   replay:MSG@T+D[,by=S]     each ECU frame of command MSG recorded S seconds earlier (default
//                             2.55 s = 255 frames, so that its COUNTER and truncated freshness are
//                             exactly the next ones) sent again after the ECU's frame.
//   silence+forge:MSG@T+D[,value=V]
//                             the ECU's frames of command MSG suppressed, the attacker's sent in
//                             their place (the ECU's COUNTER and freshness, request V, a guessed MAC).
//   reset@T                   the simulator asks the ECU to reset (SIM_Sync MODE_REQ = 1).
//   actuator@T+D              the actuator status is lost: VEH_SteerStatus and
//                             VEH_PowertrainStatus are not sent.
//
// Expected reactions (firmware/supervisor/supervisor.hpp): see expected_mode().
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hal/can.hpp"

namespace hlad::sim {

class ActuatorGateway;  // host_sim/vehicle_bus.hpp

// What the actuator side held after each cycle (FaultInjector::observe).
struct ActuatorSample {
  double t = 0.0;
  bool steer_active = false, accel_active = false;                 // a fresh, E2E-checked request is applied
  double steer_target = 0.0, accel_target = 0.0;                   // what the actuators apply (rad, m/s^2)
  uint32_t counter_errors = 0, checksum_errors = 0, timeouts = 0;  // running E2E counts
  uint32_t auth_failures = 0, auth_fallbacks = 0;                  // running SecOC counts
  int mode = 0;                                                    // ECU_Status MODE as last received
  uint16_t fault_bits = 0;                                         // ECU_Status FAULT_BITS as last received
};

enum class FaultKind : uint8_t {
  kDrop,
  kCorrupt,
  kFreeze,
  kRange,
  kDelay,
  kFlood,
  kSpoof,
  kReset,
  kActuator,
  kForge,
  kReplay,
  kSilenceForge,
};
inline constexpr int kFaultKindCount = 12;
// The kinds an attacker on the bus causes against the commands (detected by SecOC at the actuators).
inline bool attack_kind(FaultKind k) {
  return k == FaultKind::kSpoof || k == FaultKind::kForge || k == FaultKind::kReplay ||
         k == FaultKind::kSilenceForge;
}
const char* fault_kind_name(FaultKind k);

struct FaultSpec {
  FaultKind kind = FaultKind::kDrop;
  uint32_t msg_id = 0;  // the message (kinds with MSG)
  double start_s = 0.0;
  double duration_s = 0.0;    // reset: 0
  double share = 1.0;         // corrupt
  double delay_s = 0.1;       // delay; replay: how long ago the replayed frames were recorded
  double rate = 4000.0;       // flood, frames/s
  uint32_t flood_id = 0x000;  // flood
  bool has_value = false;     // range, spoof
  double value = 0.0;
  int signal = -1;   // range: index into can::kSignals, -1 = the message's first physical one
  std::string text;  // the SPEC as given
  bool active(double t) const { return t >= start_s - 1e-9 && t < start_s + duration_s - 1e-9; }
};

// Parses one SPEC; false with a message naming what is wrong.
bool parse_fault_spec(const std::string& text, FaultSpec* out, std::string* err);

// The supervisor's mode the fault leads to (2 degraded, 3 fault, 0 init for a reset), from the
// check table's loss classes; -1 when no mode change is expected (a delay shorter than the
// message's timeout, a corrupt share too small for max_rejections in a row, spoofing, which the
// actuator side detects).
int expected_mode(const FaultSpec& f);
// The message's timeout in seconds (the longest of the affected messages), 0 when none applies.
double fault_timeout_s(const FaultSpec& f);

// Applies the faults to the simulator's bus path, frame by frame, cycle by cycle.
class FaultInjector {
 public:
  explicit FaultInjector(std::vector<FaultSpec> faults) : faults_(std::move(faults)) {}
  bool empty() const { return faults_.empty(); }
  const std::vector<FaultSpec>& faults() const { return faults_; }
  // The vehicle's frames of cycle k at time t (the SIM_Sync last): dropped, corrupted, frozen, set
  // out of range, delayed (released in a later cycle), a reset request on the sync frame; then the
  // bus-hog arbitration of this cycle.
  void to_ecu(double t, std::vector<hal::CanFrame>* frames);
  // The ECU's frames of the cycle: lost to a bus hog; a spoofer's frames added.
  void from_ecu(double t, std::vector<hal::CanFrame>* frames);
  // The actuator side after the cycle (its E2E verdicts, what it applies, the status it holds).
  void observe(double t, const ActuatorGateway& a);
  const std::vector<ActuatorSample>& trace() const { return trace_; }
  // Hog frames put on the bus this cycle (they reach the ECU's acceptance filters).
  int hog_frames_this_cycle() const { return hog_this_cycle_; }
  uint32_t frames_lost_to_hog() const { return lost_to_hog_; }
  uint32_t spoofed_frames() const { return spoofed_; }  // spoof, forge, replay, silence+forge

 private:
  struct Delayed {
    double release_s;
    hal::CanFrame f;
  };
  // The phases of to_ecu.
  void release_delayed(double t, std::vector<hal::CanFrame>* out);
  bool apply_frame_faults(double t, hal::CanFrame* f);  // false: the frame is not sent now
  void corrupt(const FaultSpec& spec, int message, hal::CanFrame* f);
  void freeze(int message, hal::CanFrame* f);
  std::vector<hal::CanFrame> arbitrate(double t, std::vector<hal::CanFrame>* out);
  void request_reset(double t, hal::CanFrame* sync) const;
  std::vector<FaultSpec> faults_;
  std::vector<Delayed> delayed_;
  // Per message (index into can::kMessages).
  uint8_t freeze_value_[32] = {};
  bool freeze_have_[32] = {};
  double corrupt_acc_[32] = {};
  uint8_t spoof_counter_[2] = {0, 0};
  bool spoof_seeded_[2] = {false, false};
  // The attacks on the commands (index 0 steering, 1 accel).
  void attack(const FaultSpec& spec, std::vector<hal::CanFrame>* frames);
  hal::CanFrame forged(const FaultSpec& spec, const hal::CanFrame& ecu, int ahead);
  std::vector<hal::CanFrame> recorded_[2];  // every ECU frame of each command, for replay
  uint32_t guess_ = 0x9E3779B9U;            // the forger's MAC guesses
  std::vector<ActuatorSample> trace_;
  double hog_acc_ = 0.0;
  int hog_this_cycle_ = 0;
  int ecu_high_slots_ = 0;  // capacity for 0x100/0x101 this cycle (they outrank the vehicle's)
  int ecu_low_slots_ = 0;   // capacity left for ECU_Status (0x300, below every vehicle frame)
  bool hog_on_ = false;
  uint32_t lost_to_hog_ = 0;
  uint32_t spoofed_ = 0;
};

}  // namespace hlad::sim
