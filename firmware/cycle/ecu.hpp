// The ECU's 10 ms cycle: the only place where the modules meet the CAN bus.
//
//   receive (bounded) -> decode + E2E -> supervisor checks -> kappa (ego + every track)
//   -> decision (one slice per cycle) -> lateral control -> mode arbitration -> output limits
//   -> encode + E2E -> send ECU_SteeringCmd, ECU_AccelCmd, ECU_Status
//
// It knows the modules' public faces and the HAL interface (hal/can.hpp) only: no clock (now_us is
// given), no heap, every loop bounded, deterministic. One Ecu object is the whole ECU state.
//
// Mode behaviour (rules of the mode machine: firmware/supervisor/supervisor.hpp):
//  init      no request active (STEER/ACCEL_REQ_ACTIVE = 0); the limiter tracks the measured wheel
//            angle and a_x so that the engagement is bumpless; kappa is estimated already.
//  active    decision -> steering -> limits.
//  degraded  the decision runs with new lane changes inhibited (a change in progress completes, or
//            aborts when the safe-gap rule fails in the target lane), lost tracks coasted for
//            track_coast; the steering keeps the lane it gives; a_x the decision's (the known
//            traffic followed), the speed held; after degraded_stop_after a controlled stop at
//            a_degraded (-2 m/s^2) with the hazard request.
//  fault     the same chain on the best ego estimate left (the other ego message, the wheel angle,
//            the measured a_x), keeping the car straight in its lane; a_x <= a_fault (-3 m/s^2)
//            under the fault jerk bound; the hazard request.
// (docs/model.md, "Supervisor and modes", "Minimal-risk manoeuvres".)
#pragma once

#include <cstdint>

#include "firmware/aggressiveness/aggressiveness.hpp"
#include "firmware/cycle/lateral_speed.hpp"
#include "firmware/decision/decision.hpp"
#include "firmware/fixed/compile_time.hpp"
#include "firmware/fixed/units.hpp"
#include "firmware/road/lanes.hpp"
#include "firmware/secoc/key_slot.hpp"
#include "firmware/secoc/secoc.hpp"
#include "firmware/steering/lane_path.hpp"
#include "firmware/steering/steering.hpp"
#include "firmware/supervisor/minimal_risk.hpp"
#include "firmware/supervisor/supervisor.hpp"
#include "firmware/vehicle/vehicle_model.hpp"
#include "hal/can.hpp"
#include "hlad/params.hpp"

namespace hlad::ecu {

// Frames read per cycle at most: the ECU receives 16 frames in the worst 10 ms cycle (5 at 10 ms
// with SIM_Sync, 8 object frames and the lane model at 20 ms, lane info and the actuators'
// freshness sync at 100 ms); 4x margin.
inline constexpr int kMaxRxPerCycle = 64;
// The control cycle, [control] cycle_time (10 ms: 100 Hz).
inline constexpr uint64_t kCycleUs =
    static_cast<uint64_t>(ct::round_nonneg(params::kControl.cycle_time * 1e6));
// Secured frames (the actuator status) held per cycle for one batched verification: the two of a
// cycle and room for as many again (forged or replayed ones beside them); more are rejected.
inline constexpr int kMaxSecuredRxPerCycle = 8;
// AES calls per cycle for verifying them (two frames each): the cycle budget's share for the
// receive side (firmware/secoc/README.md, "Cost"); frames beyond it are rejected unverified.
inline constexpr int kRxMacCallsPerCycle = 2;

struct Road {
  road::Lanes lanes;
  MetersPerSecond v_max;  // speed limit
  Q16 governor_gain;      // 1 / speed_governor_tau: a_x <= (v_max - v_x) * gain
};

// Every module's fixed-point parameter set.
struct Config {
  supervisor::Params supervisor;
  aggressiveness::Params aggressiveness;
  decision::Params decision;
  steering::Params steering;
  steering::LanePathParams lane_path;
  Road road;
  const char* model_name;
};

// Why a [model] parameter set cannot configure the ECU (kOk: it can).
enum class ConfigCheck : uint8_t {
  kOk = 0,
  kDecision,        // decision::check_params refuses it (the reason is its ParamsCheck)
  kSteering,        // tau_N, tau_F or tau_d not positive, or outside steering::params_in_range
  kAggressiveness,  // tau_kappa not positive
  kLanePath,        // lc_path_time negative, lc_path_lead or lc_feedforward outside their ranges
};

// The shipped sets are checked at compile time (below); a set built at run time on the host (the
// simulator's calibration) is checked with this before make_config.
constexpr ConfigCheck check_config(const params::Model& m) {
  if (decision::check_params(m) != decision::ParamsCheck::kOk) {
    return ConfigCheck::kDecision;
  }
  if (!(m.tau_kappa > 0.0)) {
    return ConfigCheck::kAggressiveness;
  }
  if (!(m.lc_path_time >= 0.0 && m.lc_path_lead >= 0.0 && m.lc_path_lead <= steering::kPathLeadMax &&
        m.lc_feedforward >= 0.0 && m.lc_feedforward <= steering::kFeedforwardMax)) {
    return ConfigCheck::kLanePath;
  }
  if (!(m.tau_N > 0.0 && m.tau_F > 0.0 && m.tau_d > 0.0) ||
      !steering::params_in_range(steering::make_params(m))) {
    return ConfigCheck::kSteering;
  }
  return ConfigCheck::kOk;
}

// Folds a parameter set (one that passes check_config): at compile time for the shipped models
// (kConfigs), at run time on the host for the calibration's sets.
constexpr Config make_config(const params::Model& m) {
  Config c{};
  c.supervisor = supervisor::make_params(params::kSupervisor, params::kVehicle, params::kControl);
  c.aggressiveness = aggressiveness::make_params(m, params::kControl);
  c.decision = decision::make_params(m);
  c.steering = steering::make_params(m);
  c.lane_path = steering::make_lane_path_params(m);
  c.road.lanes = road::make_lanes(params::kRoad);
  c.road.v_max = MetersPerSecond::from_double(params::kRoad.v_max);
  c.road.governor_gain = Q16::from_double(1.0 / params::kControl.speed_governor_tau);
  c.model_name = m.name;
  return c;
}

constexpr bool every_model_configures() {
  for (int i = 0; i < params::kModelCount; ++i) {
    if (check_config(*params::kModels[i]) != ConfigCheck::kOk) return false;
  }
  return true;
}
static_assert(every_model_configures(), "a [model] section cannot configure the ECU");

// The shipped models, folded at compile time: kConfigs[i] belongs to params::kModels[i].
inline constexpr Config kConfigHlmA = make_config(params::kHlmA);
inline constexpr Config kConfigHlmB = make_config(params::kHlmB);
inline constexpr const Config* kConfigs[] = {&kConfigHlmA, &kConfigHlmB};
static_assert(sizeof(kConfigs) / sizeof(kConfigs[0]) == params::kModelCount,
              "one Config per [model] section");

// What one cycle did, for the status frame and the simulator's logs.
struct Status {
  uint32_t cycle = 0;   // cycles run since reset()
  uint64_t now_us = 0;  // the time of the last step
  supervisor::Mode mode = supervisor::Mode::kInit;
  supervisor::Mode previous_mode = supervisor::Mode::kInit;
  uint32_t mode_transitions = 0;
  bool mode_changed = false;  // this cycle made a transition
  int8_t decision = 0;        // alpha of the lane change in progress: -1 left, 0 keep, +1 right
  uint8_t lc_state = 0;       // 0 keep, 1 changing, 2 aborting
  uint16_t fault_bits = 0;    // as sent in ECU_Status
  Q16 kappa_ego = Q16::zero();
  uint8_t track_id[supervisor::kObjectSlots] = {};  // per object slot, 0 = none
  Q16 kappa_track[supervisor::kObjectSlots] = {};
  Q16 apf_risk = Q16::zero();
  bool trigger = false;  // APF event trigger (Eq. 25) fires
  Meters y_target = Meters::zero();
  Radians delta_req = Radians::zero();  // before arbitration and limits
  MetersPerSecond2 a_req = MetersPerSecond2::zero();
  Radians delta_cmd = Radians::zero();  // as sent
  MetersPerSecond2 a_cmd = MetersPerSecond2::zero();
  bool cmd_active = false;
  Radians delta_bound = Radians::zero();  // this cycle's speed-dependent angle bound
  bool delta_limited = false;             // the angle bound or the rate limit cut the request this cycle
  bool a_limited = false;                 // the a_x range or the jerk bound cut the request this cycle
  uint32_t delta_limited_cycles = 0;      // active cycles with delta_limited, since reset
  uint32_t a_limited_cycles = 0;          // active cycles with a_limited, since reset
  uint16_t rx_frames = 0;                 // frames read this cycle
  uint32_t rx_rejected = 0;               // supervised frames rejected since reset
  uint32_t rx_unknown = 0;                // frames with an id the ECU does not consume, since reset
  uint32_t tx_failed = 0;                 // command/status frames the port refused, since reset
  uint32_t rx_not_authentic = 0;          // secured frames that failed verification, since provision()
  uint8_t cycle_load = 0;                 // as sent (set by the host loop, set_cycle_load)
  bool reset_requested = false;           // a SIM_Sync with MODE_REQ = 1 reset the ECU this cycle
  bool config_valid = true;               // false: a module refused its parameters, the ECU stays in init
  bool key_valid = false;                 // false: no valid key slot, the ECU stays in init
  bool hazard_req = false;                // ECU_Status HAZARD_REQ: a minimal-risk manoeuvre is running
  bool controlled_stop = false;           // degraded for degraded_stop_after: stopping
  bool ego_estimated = false;             // part of the ego state is predicted this cycle
  uint8_t coasting = 0;                   // object slots predicted from a lost track this cycle
  bool abort_requested = false;           // outside active: the safe-gap rule sends the change back
};

class Ecu {
 public:
  void configure(const Config& c);
  // The key slot read at start (firmware/secoc/key_slot.hpp): the SecOC key and the freshness
  // epoch. Without a valid slot the ECU stays in init (status().key_valid false). The freshness
  // state survives reset(): the frame streams go on.
  secoc::SlotCheck provision(const secoc::KeySlot& slot);
  void reset();
  // One 10 ms cycle at time now_us (monotonic microseconds: the frame timeouts are measured on it).
  void step(hal::CanPort& port, uint64_t now_us);
  const Status& status() const { return status_; }
  const supervisor::RxMonitor& monitor() const { return monitor_; }
  const secoc::Receiver& secoc_receiver() const { return secoc_rx_; }
  // The acceptance filters for the frames the ECU consumes (call once after opening the port).
  static hal::CanStatus install_filters(hal::CanPort& port);
  // Cycle load (% of the 10 ms budget) measured by the host loop, reported in the next ECU_Status.
  void set_cycle_load(uint8_t percent) { cycle_load_ = percent; }

  // Latest accepted data of each supervised message (physical units, held when invalid).
  struct ObjectSlot {
    Meters dx = Meters::zero();
    Meters dy = Meters::zero();
    MetersPerSecond v_x = MetersPerSecond::zero();
    uint8_t motion_track = 0;
    bool valid = false;  // the motion frame's VALID bit
    RadiansPerSecond yaw_rate = RadiansPerSecond::zero();
    Meters length = Meters::zero();
    Meters width = Meters::zero();
    uint8_t info_track = 0;
    uint8_t motion_seq = 0;  // counts the accepted motion frames (a new DY for the lateral speed)
  };
  struct Latest {
    MetersPerSecond v_x = MetersPerSecond::zero();
    RadiansPerSecond yaw_rate = RadiansPerSecond::zero();
    Radians yaw = Radians::zero();
    Meters x = Meters::zero();
    Meters y = Meters::zero();
    Meters lane_centre_y = Meters::zero();
    Meters lane_width = Meters::zero();
    uint8_t lane_index = 0;  // 0 = rightmost
    road::Lanes lanes{};     // the configured lanes, with the lane camera's count once it has come
    MetersPerSecond speed_limit = MetersPerSecond::zero();
    bool lane_seen = false;
    // The lane camera's clothoid at the ego (VEH_LaneModel): c0 m, c1 rad, c2 1/km, c3 1/km^2.
    Meters lane_offset = Meters::zero();
    Radians lane_heading = Radians::zero();
    Q16 lane_curvature_per_km = Q16::zero();
    int16_t lane_curv_rate_per_km2 = 0;
    bool lane_model_seen = false;
    Radians steer_angle = Radians::zero();
    bool steer_available = false;
    bool steer_fault = false;
    MetersPerSecond2 a_meas = MetersPerSecond2::zero();
    bool pt_available = false;
    bool pt_fault = false;
    ObjectSlot obj[supervisor::kObjectSlots];
  };
  const Latest& latest() const { return in_; }

 private:
  // Receiving: every pending frame (bounded), each decoded and checked; the held data (in_)
  // changes only when the supervisor accepts a frame.
  void receive_all(hal::CanPort& port, uint64_t now_us);
  void on_frame(const hal::CanFrame& f, uint64_t now_us);
  void on_sync(const hal::CanFrame& f);
  bool on_vehicle_frame(const hal::CanFrame& f, uint64_t now_us);
  // LANE_INDEX against LANE_COUNT, the bus's lanes and the last accepted lane (docs/model.md, "Road
  // geometry").
  bool lane_info_consistent(const can::VehLaneInfo& d, const road::Lanes& lanes) const;
  // The speed limit the governor holds: the bus's once the lane info has come, else [road] v_max.
  // GCOVR_EXCL_BR_START: called only while driving, which needs the lane info valid (init -> active)
  MetersPerSecond speed_limit() const { return in_.lane_seen ? in_.speed_limit : config_.road.v_max; }
  // GCOVR_EXCL_BR_STOP
  // The actuator status frames (secured): held during receive, verified together afterwards.
  void stage_secured(const hal::CanFrame& f, uint64_t now_us);
  void verify_staged(uint64_t now_us);
  void on_secured_frame(const hal::CanFrame& f, bool authentic, uint64_t now_us);
  bool on_object_frame(const hal::CanFrame& f, uint64_t now_us);
  // The supervisor's verdict on one frame; true when it was accepted and decoded.
  bool accept(supervisor::Msg m, const supervisor::FrameFacts& facts, bool decoded, uint64_t now_us);
  // The cycle's phases after receiving, in order.
  supervisor::Mode update_mode();
  void estimate_ego();
  void estimate_kappa(uint64_t now_us);
  bool abort_by_gap_rule() const;
  void resume_manoeuvre(const vehicle::State& ego);
  supervisor::Requests drive(supervisor::Mode mode);
  const decision::Inputs& decision_inputs(supervisor::Mode mode);
  Radians steer(Meters y_target, bool stopping);
  void limit_outputs(supervisor::Mode mode, const supervisor::Requests& nominal);
  void report(const hal::CanPort& port, supervisor::Mode mode, uint64_t now_us);
  void send_all(hal::CanPort& port);
  bool send_freshness_sync(hal::CanPort& port);
  // The steering actuator applies the requests: available and without a fault.
  bool steering_applied() const { return in_.steer_available && !in_.steer_fault; }
  bool actuators_ok() const;

  Config config_ = kConfigHlmA;
  supervisor::RxMonitor monitor_;
  supervisor::ModeManager modes_;
  supervisor::OutputLimiter limiter_;
  aggressiveness::Estimator ego_kappa_;
  aggressiveness::TrackBank tracks_;
  LateralSpeedBank lateral_;  // the tracks' lateral speed from their DY history
  decision::Decider decider_;
  decision::Inputs decision_in_{};
  steering::LateralController steering_{config_.steering};  // config_ is initialised above
  steering::LanePath near_path_;                            // Y_N between lane centres at a lane change
  supervisor::EgoEstimate ego_est_;
  supervisor::TrackCoast coast_;
  supervisor::MrmTimer mrm_;
  MetersPerSecond v_hold_ = MetersPerSecond::zero();  // the speed when the ECU left active
  uint16_t engaged_cycles_ = 0;                       // driving cycles since the last engagement
  Latest in_;
  Status status_;
  uint8_t tx_counter_steer_ = 0;
  uint8_t tx_counter_accel_ = 0;
  uint8_t tx_counter_status_ = 0;
  uint8_t tx_counter_sync_ = 0;
  secoc::Cmac cmac_;  // the key: one schedule for sending and receiving
  secoc::Transmitter secoc_tx_;
  secoc::Receiver secoc_rx_;
  hal::CanFrame staged_[kMaxSecuredRxPerCycle];
  int staged_count_ = 0;
  bool key_valid_ = false;
  bool sync_pending_ = false;    // ECU_FreshnessSync due, waiting for a cycle with an unchanged status
  uint8_t last_status_[8] = {};  // ECU_Status as last sent, COUNTER 0
  bool status_sent_once_ = false;
  uint8_t cycle_load_ = 0;
  bool backlog_ = false;
  bool tx_failed_last_ = false;
  bool config_valid_ = true;
};

}  // namespace hlad::ecu
