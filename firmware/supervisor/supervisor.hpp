// The supervisor: what the ECU trusts and what it is allowed to command.
//  1. RxMonitor: one check row per received message (kChecks, opendbc-safety style): length, E2E
//     checksum, counter, plausibility range per signal, timeout. A rejected frame is counted; a
//     message late beyond its timeout, or with max_rejections rejections in a row, is invalid until
//     recovery_frames consecutive accepted frames arrive again.
//  2. ModeManager: init -> active -> degraded / fault and back (rules at the class).
//  3. arbitrate(): what each mode commands (degraded: the controllers' requests, the controlled
//     stop at -2 m/s^2 when due; fault: the controllers' steering on the best estimate, <= -3).
//  4. OutputLimiter, applied last: |delta_f|, steering rate, the speed-dependent angle bound that
//     keeps the steady-state lateral acceleration <= a_lat_max, the a_x range and the jerk.
// Pure computation: the cycle decodes frames (the codec) and hands the facts in. No I/O, no clock.
#pragma once

#include <cstdint>

#include "firmware/fixed/compile_time.hpp"
#include "firmware/fixed/fixmath.hpp"
#include "firmware/fixed/units.hpp"
#include "firmware/road/lanes.hpp"
#include "hlad/can_codec.hpp"
#include "hlad/params.hpp"

namespace hlad::supervisor {

// ---------------------------------------------------------------------------------------------
// Parameters ([supervisor] of hlad.params, converted at compile time)
// ---------------------------------------------------------------------------------------------
struct Params {
  Radians delta_max;              // |delta_f| bound
  Radians delta_step_max;         // steering rate bound per cycle (delta_rate_max * dt)
  MetersPerSecond2 a_lat_max;     // steady-state lateral acceleration bound
  Meters wheelbase;               // L = b_f + b_r (kinematic model, Eq. 1-4)
  UnitInterval rear_ratio;        // b_r / L (slip angle of the kinematic model, Eq. 3)
  MetersPerSecond2 a_x_min;       // a_x range, lower end (also holds the fault deceleration)
  MetersPerSecond2 a_x_max;       // a_x range, upper end
  MetersPerSecond2 a_step_max;    // jerk bound per cycle in active and degraded (jerk_max * dt)
  MetersPerSecond2 a_step_fault;  // jerk bound per cycle in fault (jerk_fault * dt)
  MetersPerSecond2 a_degraded;    // degraded-mode deceleration request
  MetersPerSecond2 a_fault;       // fault-mode braking request
  uint8_t max_rejections;         // rejections in a row that invalidate a message
  uint8_t max_counter_jump;       // largest accepted COUNTER advance (mod 16)
  uint8_t recovery_frames;        // consecutive accepted frames to re-validate a lost message
  uint16_t recover_hold_cycles;   // cycles of all-valid inputs before degraded -> active
  uint16_t track_coast_cycles;    // cycles a lost track is predicted before it counts as unknown
  uint16_t degraded_stop_cycles;  // cycles outside active before the controlled stop in degraded
  Period cycle_time;              // the control cycle (the estimates' step)
};

constexpr Params make_params(const params::Supervisor& s, const params::Vehicle& v,
                             const params::Control& c) {
  return Params{
      Radians::from_double(s.delta_max),
      Radians::from_double(s.delta_rate_max * c.cycle_time),
      MetersPerSecond2::from_double(s.a_lat_max),
      Meters::from_double(v.b_f + v.b_r),
      UnitInterval::from_double(v.b_r / (v.b_f + v.b_r)),
      MetersPerSecond2::from_double(s.a_x_min),
      MetersPerSecond2::from_double(s.a_x_max),
      MetersPerSecond2::from_double(s.jerk_max * c.cycle_time),
      MetersPerSecond2::from_double(s.jerk_fault * c.cycle_time),
      MetersPerSecond2::from_double(s.a_degraded),
      MetersPerSecond2::from_double(s.a_fault),
      static_cast<uint8_t>(s.max_rejections),
      static_cast<uint8_t>(s.max_counter_jump),
      static_cast<uint8_t>(s.recovery_frames),
      static_cast<uint16_t>(ct::round_nonneg(s.recover_hold / c.cycle_time)),
      static_cast<uint16_t>(ct::round_nonneg(s.track_coast / c.cycle_time)),
      static_cast<uint16_t>(ct::round_nonneg(s.degraded_stop_after / c.cycle_time)),
      Period::from_double(c.cycle_time),
  };
}
inline constexpr Params kDefaultParams = make_params(params::kSupervisor, params::kVehicle, params::kControl);

static_assert(params::kSupervisor.max_rejections >= 1 && params::kSupervisor.max_rejections <= 255,
              "max_rejections must fit the per-message counter");
static_assert(params::kSupervisor.max_counter_jump >= 1 && params::kSupervisor.max_counter_jump < 8,
              "a COUNTER advance of 8 or more is ambiguous modulo 16");
static_assert(params::kSupervisor.recovery_frames >= 1 && params::kSupervisor.recovery_frames <= 255,
              "recovery_frames must fit the per-message counter");
static_assert(params::kSupervisor.a_fault >= params::kSupervisor.a_x_min &&
                  params::kSupervisor.a_degraded >= params::kSupervisor.a_x_min,
              "the fail-safe decelerations must lie inside the a_x range (no wider emergency range)");
static_assert(params::kSupervisor.track_coast >= 0.0 &&
                  params::kSupervisor.track_coast / params::kControl.cycle_time < 65535.0 &&
                  params::kSupervisor.degraded_stop_after / params::kControl.cycle_time < 65535.0,
              "the minimal-risk times must fit their cycle counters");
static_assert(params::kSupervisor.degraded_stop_after > params::kSupervisor.track_coast,
              "the controlled stop comes after a lost track has counted as unknown");

// ---------------------------------------------------------------------------------------------
// Receive checks
// ---------------------------------------------------------------------------------------------
// Supervised messages: the index of the check row and the bit in ECU_Status.FAULT_BITS.
enum Msg : uint8_t {
  kEgoMotion = 0,
  kEgoPose,
  kLaneInfo,
  kSteerStatus,
  kPowertrainStatus,
  kObjMotion0,
  kObjMotion1,
  kObjMotion2,
  kObjMotion3,
  kObjInfo0,
  kObjInfo1,
  kObjInfo2,
  kObjInfo3,
  kLaneModel,
  kMsgCount
};
inline constexpr int kObjectSlots = 4;

// FAULT_BITS: bit m = message m invalid, the lane model sharing the lane info's bit (both are the
// lane camera's); then conditions.
inline constexpr uint16_t kFaultActuator = 1U << 13;   // steering or powertrain not available/faulted
inline constexpr uint16_t kFaultCanBus = 1U << 14;     // bus-off, or a command frame not sent
inline constexpr uint16_t kFaultRxBacklog = 1U << 15;  // more frames pending than one cycle reads
constexpr int fault_bit(int m) {
  return m == kLaneModel ? kLaneInfo : m;
}
static_assert(kLaneModel == 13 && kMsgCount == 14, "message bits must not collide with the condition bits");

// Which mode the loss of a message leads to.
enum class Loss : uint8_t { kDegraded, kFault };

inline constexpr int kMaxSignals = 5;
struct SignalRange {
  Q16 lo;  // physical units of the signal (m, m/s, rad, ...), inclusive
  Q16 hi;
};

struct MessageCheck {
  uint32_t id;           // 11-bit identifier
  uint8_t length;        // expected DLC: anything else is a different or corrupt frame
  uint16_t period_ms;    // nominal send period (documentation; timeout is a multiple of it)
  uint16_t timeout_ms;   // later than this after the last accepted frame: data invalid
  bool e2e;              // COUNTER and CHECKSUM present and checked
  Loss loss;             // where the mode machine goes when this message is invalid
  bool gated;            // ranges apply only to occupied slots (object VALID / TRACK_ID != 0)
  uint8_t signal_count;  // how many ranges follow, in the order FrameFacts::signal is filled
  SignalRange range[kMaxSignals];
};

namespace detail {
constexpr SignalRange r(double lo, double hi) {
  return SignalRange{Q16::from_double(lo), Q16::from_double(hi)};
}
constexpr SignalRange kUnused = r(0.0, 0.0);
// The row of message M: identifier, length, period, timeout and E2E from the generated codec (the
// DBC), the reaction to its loss and its plausibility ranges from here.
template <typename M>
constexpr MessageCheck row(Loss loss, bool gated, uint8_t signal_count, SignalRange r0,
                           SignalRange r1 = kUnused, SignalRange r2 = kUnused, SignalRange r3 = kUnused,
                           SignalRange r4 = kUnused) {
  static_assert(M::kTimeoutMs > 0, "a supervised message has a timeout in the DBC");
  return MessageCheck{M::kId,
                      M::kLength,
                      static_cast<uint16_t>(M::kPeriodMs),
                      static_cast<uint16_t>(M::kTimeoutMs),
                      M::kHasE2E,
                      loss,
                      gated,
                      signal_count,
                      {r0, r1, r2, r3, r4}};
}
template <typename M>
constexpr MessageCheck obj_motion() {
  return row<M>(Loss::kDegraded,      // a lost neighbour list stops new lane changes, not the car
                true,                 // slots with VALID = 0 carry no object: nothing to range-check
                3, r(-200.0, 200.0),  // DX: the object sensor's useful range, 200 m
                r(-40.0, 40.0),       // DY: the DBC's eight lanes, seven of the widest either side
                r(0.0, 40.0));        // VX: no reversing traffic; v_phys_max
}
template <typename M>
constexpr MessageCheck obj_info() {
  return row<M>(Loss::kDegraded,  // the neighbour's kappa and footprint are decision inputs only
                true,             // TRACK_ID = 0: empty slot
                3, r(-1.6, 1.6),  // YAW_RATE: v*r <= 8 m/s^2 (0.8 g) at 5 m/s
                r(2.0, 12.0),     // LENGTH: motorcycle .. rigid truck
                r(0.5, 2.6));     // WIDTH: bicycle .. EU maximum vehicle width 2.55 m
}
}  // namespace detail

// The check table, in Msg order.
inline constexpr MessageCheck kChecks[kMsgCount] = {
    // VEH_EgoMotion: the state every module integrates from; without it nothing is known.
    detail::row<can::VehEgoMotion>(
        Loss::kFault, false, 3, detail::r(0.0, params::kVehicle.v_phys_max),  // VX: the model's speed bound
        detail::r(-1.6, 1.6),                                                 // YAW_RATE: 0.8 g at 5 m/s
        detail::r(-3.1416, 3.1416)),                                          // YAW: wrapped to +-pi
    // VEH_EgoPose: the lateral position the steering closes its loop on.
    detail::row<can::VehEgoPose>(
        Loss::kFault, false, 2, detail::r(-8000.0, 8000.0),  // POS_X: the map's extent (DBC range 8388 m)
        // POS_Y: two lanes beyond the road's edges, the left one of the DBC's eight lanes (LANE_COUNT)
        detail::r(params::kRoad.right_road_edge - 2.0 * params::kRoad.lane_width,
                  params::kRoad.right_road_edge + (8.0 + 2.0) * params::kRoad.lane_width)),
    // VEH_LaneInfo: the lane the ego is in; the degraded mode keeps its last valid centre. Beyond
    // the rows: LANE_INDEX < LANE_COUNT, and an index that changes only across a lane line
    // (kLaneJumpBand) by one lane (FrameFacts::consistent, docs/model.md "Road geometry").
    detail::row<can::VehLaneInfo>(
        Loss::kDegraded, false, 5,
        detail::r(-5.0 * 8, 5.0 * 8),  // LANE_CENTRE_Y: eight of the widest lanes either side
        detail::r(road::kLaneWidthMin, road::kLaneWidthMax),  // LANE_WIDTH: the decision's range
        detail::r(0.0, 7.0),                                  // LANE_INDEX: up to eight lanes
        detail::r(1.0, 8.0),    // LANE_COUNT: no lane, no lane change function; the DBC's eight
        detail::r(2.0, 40.0)),  // SPEED_LIMIT: 7 km/h .. v_phys_max (144 km/h)
    // VEH_SteerStatus: the measured wheel angle (bumpless engagement) and availability.
    detail::row<can::VehSteerStatus>(
        Loss::kDegraded, false, 1,
        detail::r(-0.6, 0.6)),  // STEER_ANGLE: the 0.5 rad command bound plus overshoot
    // VEH_PowertrainStatus: the measured a_x (bumpless engagement) and availability.
    detail::row<can::VehPowertrainStatus>(Loss::kDegraded, false, 1,
                                          detail::r(-10.0, 10.0)),  // AX_MEAS: 1 g either way
    detail::obj_motion<can::VehObjMotion0>(), detail::obj_motion<can::VehObjMotion1>(),
    detail::obj_motion<can::VehObjMotion2>(), detail::obj_motion<can::VehObjMotion3>(),
    detail::obj_info<can::VehObjInfo0>(), detail::obj_info<can::VehObjInfo1>(),
    detail::obj_info<can::VehObjInfo2>(), detail::obj_info<can::VehObjInfo3>(),
    // VEH_LaneModel: the lane's clothoid at the ego (c0..c3); its loss degrades like the lane info.
    detail::row<can::VehLaneModel>(
        Loss::kDegraded, false, 4,
        detail::r(-2.6, 2.6),         // LANE_OFFSET: half the widest lane, the CG is inside it
        detail::r(-0.4, 0.4),         // LANE_HEADING: 23 deg; a change back at 5 m/s reaches 0.2 rad
        detail::r(-10.0, 10.0),       // LANE_CURVATURE (1/km): radius >= 100 m, a_lat 2.8 m/s^2 at 16.67 m/s
        detail::r(-1000.0, 1000.0)),  // LANE_CURV_RATE (1/km^2): clothoid A >= 32 m (the DBC's range)
};

// The lane index may change between two lane-info frames only by one lane and only with the CG
// this close to the line between the two lanes (100 ms at 1.5 m/s lateral is 0.15 m; a camera's
// lane assignment flips at the line).
inline constexpr double kLaneJumpBand = 0.5;  // m

// What the cycle learnt from decoding one frame of message m.
struct FrameFacts {
  uint8_t dlc = 0;
  bool checksum_ok = false;      // the codec's E2E verdict (ignored when the row has no E2E)
  bool authentic = true;         // the SecOC verdict (firmware/secoc): false only for a secured message
  bool codec_in_range = true;    // false when the codec reported a raw value outside the DBC range
  uint8_t counter = 0;           // COUNTER, 0..15
  bool occupied = true;          // object slots: VALID (motion) / TRACK_ID != 0 (info)
  bool consistent = true;        // the signals agree with each other and with what came before
  Q16 signal[kMaxSignals] = {};  // physical values in the row's range order
};

enum class Verdict : uint8_t {
  kAccepted = 0,
  kBadLength,
  kBadChecksum,
  kNotAuthentic,   // a secured message whose MAC or freshness failed (firmware/secoc)
  kFrozenCounter,  // COUNTER did not advance
  kCounterJump,    // COUNTER advanced by more than max_counter_jump
  kOutOfRange,     // a signal outside its plausibility range (or the DBC's)
};

struct MessageStats {
  uint32_t accepted = 0;
  uint32_t bad_length = 0;
  uint32_t bad_checksum = 0;
  uint32_t not_authentic = 0;
  uint32_t frozen_counter = 0;
  uint32_t counter_jump = 0;
  uint32_t out_of_range = 0;
  uint32_t timeouts = 0;        // valid -> invalid by timeout
  uint32_t rejection_runs = 0;  // valid -> invalid by max_rejections in a row
};

struct MessageState {
  bool valid = false;
  bool lost_once = false;    // invalidated at least once since reset: recovery_frames apply
  bool has_counter = false;  // last_counter is a reference for the next frame
  uint8_t last_counter = 0;
  uint8_t rejects_in_row = 0;
  uint8_t good_in_row = 0;
  uint64_t last_accept_us = 0;
  MessageStats stats;
};

// Validity rule: at start-up one accepted frame validates a message (its counter cannot be
// checked yet; length, E2E and ranges are); after a loss (timeout or max_rejections rejections in
// a row) it takes recovery_frames consecutive accepted frames, and any rejection restarts the count.
inline constexpr uint8_t kStartupFrames = 1;

class RxMonitor {
 public:
  void configure(const Params& p) { params_ = p; }
  void reset();
  // Checks one frame of message m received at now_us: length, checksum, authenticity, counter,
  // ranges, in that order (the first failure is the verdict). Updates the counters and the
  // validity; a rejected frame never becomes the counter's reference.
  Verdict on_frame(Msg m, const FrameFacts& f, uint64_t now_us);
  // Applies the timeouts at now_us; call once per cycle after the frames.
  void update(uint64_t now_us);
  bool valid(Msg m) const { return state_[m].valid; }
  const MessageState& state(Msg m) const { return state_[m]; }
  // One bit per invalid message (bit m).
  uint16_t invalid_bits() const;
  // True when no message whose loss class is `loss` is invalid.
  bool class_ok(Loss loss) const;

 private:
  void reject(MessageState& s);
  Params params_ = kDefaultParams;
  MessageState state_[kMsgCount] = {};
};

// ---------------------------------------------------------------------------------------------
// Modes
// ---------------------------------------------------------------------------------------------
enum class Mode : uint8_t { kInit = 0, kActive = 1, kDegraded = 2, kFault = 3 };

struct ModeInputs {
  bool fault_class_ok;     // ego motion and ego pose valid
  bool degraded_class_ok;  // lane info, actuator status, every object slot valid; actuators available
};

// Transitions (checked in this order each cycle):
//   init     -> active    all inputs valid (both classes ok)
//   active   -> fault     a fault-class input invalid
//   active   -> degraded  a degraded-class input invalid (or an actuator unavailable)
//   degraded -> fault     a fault-class input invalid
//   degraded -> active    both classes ok for recover_hold_cycles consecutive cycles
//   fault    -> degraded  the fault-class inputs valid again (recovered, see RxMonitor): the car
//                         first decelerates gently and keeps its lane, then the hold rule applies
//   any      -> init      only by reset() (SIM_Sync MODE_REQ = 1, or power-up)
class ModeManager {
 public:
  void configure(const Params& p) { params_ = p; }
  void reset();
  Mode step(const ModeInputs& in);
  Mode mode() const { return mode_; }
  Mode previous() const { return previous_; }  // the mode before the last transition
  uint32_t transitions() const { return transitions_; }
  bool changed() const { return changed_; }  // the last step made a transition

 private:
  void go(Mode m);
  Params params_ = kDefaultParams;
  Mode mode_ = Mode::kInit;
  Mode previous_ = Mode::kInit;
  uint32_t transitions_ = 0;
  uint16_t hold_ = 0;
  bool changed_ = false;
};

// ---------------------------------------------------------------------------------------------
// Mode arbitration and output limits
// ---------------------------------------------------------------------------------------------
struct Requests {
  Radians delta_f;       // front wheel angle request
  MetersPerSecond2 a_x;  // longitudinal acceleration request
  bool active;           // *_REQ_ACTIVE: the vehicle follows the commands
  bool emergency;        // fault-mode jerk bound
};

// What mode `mode` commands, given the nominal requests of the controller chain (which in degraded
// and fault already steers to the held lane on the best estimate, docs/model.md, "Minimal-risk
// manoeuvres"). init: inactive; active: nominal; degraded: nominal (the known traffic followed,
// no stop without a reason ahead), and once `controlled_stop` is due at most a_degraded; fault:
// nominal steering, at most a_fault with the fault jerk bound.
Requests arbitrate(const Params& p, Mode mode, const Requests& nominal, bool controlled_stop);

struct LimiterInputs {
  Requests req;
  MetersPerSecond v_x;  // last valid ego speed (the bound for the speed-dependent angle limit)
};

struct LimiterOutputs {
  Radians delta_f;
  MetersPerSecond2 a_x;
  Radians delta_bound;  // min(delta_max, the speed-dependent bound) this cycle
  bool delta_limited;   // the angle or its rate was cut
  bool a_limited;       // the range or the jerk was cut
};

// Speed-dependent angle bound (docs/model.md, "Output limits"). Kinematic model (Eq. 1-4) in steady state
// (dbeta = 0): the CG moves on a circle at speed v_x/cos(beta) with yaw rate r = v_x tan(beta)/b_r = v_x
// tan(delta)/L, so
//   a_y = v_x^2 tan(delta) / (L cos(beta)) = (v_x^2/L) t sqrt(1 + k^2 t^2),
// with t = tan(delta), k = b_r/L (tan(beta) = k t). a_y <= a_max with g = a_max L / v_x^2 is
//   k^2 t^4 + t^2 - g^2 <= 0   <=>   t <= g sqrt(2 / (1 + sqrt(1 + 4 k^2 g^2)))
// (the root of the quadratic in t^2, written without cancellation). delta_max caps it; below
// about 3.8 m/s (g >= 1 gives t >= 0.89 > tan 0.5) delta_max is the binding bound.
Radians speed_angle_limit(const Params& p, MetersPerSecond v_x);

// Order: target = clamp(request, bounds); output = previous + clamp(target - previous, step);
// then the absolute angle bound once more (it wins over the rate limit when the speed rises).
class OutputLimiter {
 public:
  void configure(const Params& p) { params_ = p; }
  void reset();
  // Bumpless engagement: while inactive, start from the measured angle and acceleration.
  void track(Radians delta_meas, MetersPerSecond2 a_meas);
  LimiterOutputs step(const LimiterInputs& in);

 private:
  Params params_ = kDefaultParams;
  Radians delta_prev_ = Radians::zero();
  MetersPerSecond2 a_prev_ = MetersPerSecond2::zero();
};

}  // namespace hlad::supervisor
