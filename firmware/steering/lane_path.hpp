// The near point's path at a lane change (docs/model.md, "Lane-change path").
//
// Moving the near point to the target lane's centre in one step makes the preview law steer
// hardest at once: the car crosses the lane line early and creeps into the lane. Human lane
// changes are S-shaped, the lateral position following a minimum-jerk transition (Nelson 1983;
// Flash & Hogan 1985). So Y_N moves from where it is to the new goal along
//   Y_N(t) = from + (goal - from) * s(t / T),  s(u) = 10u^3 - 15u^4 + 6u^5,
// with T = lc_path_time * |goal - from| / lane_width (a half-way return takes half the time).
// lc_path_time = 0 is the step. Integer cycle counts and Q30 arithmetic: bounded, no float.
//
// A preview law steering on Y_N alone starts late: its low near-point gain and the neuromuscular
// lag make the car follow Y_N about 2 s behind. So the path also gives the steering the planned
// motion needs (the two-degree-of-freedom form of path tracking): the near point sees the path
// lc_path_lead ahead (where the path is when the car reaches its preview distance), and
//   delta_ff = lc_feedforward * (L y''(t) / v_x^2 + (g_3 / tau_F) y'(t) / v_x)
// at the car's own point of the path is added to the preview law's output. The first term is the
// kinematic single-track model's angle for the path's curvature y''/v_x^2 (Eq. 1-3); the second
// cancels, on the planned motion, the far point's damping: its rate is taken on measurement, so
// the law steers g_3 d(theta_F)/dt = -g_3 (y'/(tau_F v_x) + yaw rate) against every lateral
// motion, the planned one too (Eq. 15, 18). Both knobs 0: the preview law alone.
#pragma once

#include <cstdint>

#include "firmware/fixed/compile_time.hpp"
#include "firmware/fixed/units.hpp"
#include "hlad/params.hpp"

namespace hlad::steering {

struct LanePathParams {
  uint32_t full_cycles;              // lc_path_time / cycle_time: one lane width's transition, 0 = step
  Meters lane_width;                 // the distance full_cycles belongs to
  uint32_t lead_cycles = 0U;         // lc_path_lead / cycle_time: Y_N is the path this far ahead
  int64_t ff_gain = 0;               // lc_feedforward * L / cycle_time^2, Q16, 0 = none
  int64_t ff_damp = 0;               // lc_feedforward * g_3 / (tau_F cycle_time), Q16
  Radians ff_max = Radians::zero();  // |delta_ff| bound (the steering's delta_f_max)
  MetersPerSecond v_min = MetersPerSecond::one();  // lowest speed in y''/v_x^2 (v_x_min_preview)
};

// Bounds the scaling of feedforward() assumes (the ECU's configuration check, at compile time for
// the shipped models): the gain's product with y'' (Q40) stays below 2^63.
inline constexpr double kFeedforwardMax = 4.0;
inline constexpr double kPathLeadMax = 3.0;  // s

// Compile-time conversion of the model's lc_path_time, lc_path_lead (>= 0; nearest whole cycle)
// and lc_feedforward.
constexpr LanePathParams make_lane_path_params(const params::Model& m) {
  const double dt = params::kControl.cycle_time;
  const double wheelbase = params::kVehicle.b_f + params::kVehicle.b_r;
  return LanePathParams{
      static_cast<uint32_t>(ct::round_nonneg(m.lc_path_time / dt)),
      Meters::from_double(params::kRoad.lane_width),
      static_cast<uint32_t>(ct::round_nonneg(m.lc_path_lead / dt)),
      ct::round_nonneg_wide(m.lc_feedforward * wheelbase / (dt * dt) * 65536.0),
      ct::round_nonneg_wide(m.lc_feedforward * m.eta_3 * m.W_A3_0 / (m.tau_F * dt) * 65536.0),
      Radians::from_double(params::kSteering.delta_f_max),
      MetersPerSecond::from_double(params::kSteering.v_x_min_preview)};
}

class LanePath {
 public:
  void configure(const LanePathParams& p) {
    params_ = p;
    reset();
  }
  // Forget any transition: the next step() starts settled at its goal.
  void reset() { started_ = false; }
  // Settled where the car is (y): the next goal starts its transition from there, so a re-engaged
  // controller does not first pull the car to the lane centre it left (docs/model.md,
  // "Minimal-risk manoeuvres").
  void settle_at(Meters y) {
    started_ = true;
    from_ = y;
    goal_ = y;
    y_ = y;
    k_ = 0;
    n_ = 0;
  }
  // One control cycle: the near point's Y for the lane centre `goal` (a new goal starts a new
  // transition from the current Y_N). `immediate`: Y_N jumps to the goal. The ECU sets it for an
  // abort: the way back must be the fastest the preview law can steer, a slow path there lets the
  // car drift on into the neighbour's lane (constant-speed case 9, HLM-A).
  Meters step(Meters goal, bool immediate = false);
  Meters value() const { return y_; }
  // The path's steering at speed v_x for the cycle step() last gave, at the car's point of the path
  // (zero when settled, after a jump, or with lc_feedforward = 0).
  Radians feedforward(MetersPerSecond v_x) const;
  bool moving() const { return started_ && k_ < n_; }

 private:
  LanePathParams params_{0U, Meters::from_int(4)};
  bool started_ = false;
  Meters from_ = Meters::zero();
  Meters goal_ = Meters::zero();
  Meters y_ = Meters::zero();
  uint32_t k_ = 0;  // cycles into the transition
  uint32_t n_ = 0;  // cycles of the transition
};

// s(u) = 10u^3 - 15u^4 + 6u^5 on u in [0, 1] (Q30 in, Q30 out; clamped outside).
Q30 min_jerk(Q30 u);
// s'(u) = 30u^2 (1 - u)^2 and s''(u) = 60u (1 - u)(1 - 2u) on u in [0, 1], zero outside (Q30 in;
// Q30 out in int64: s' <= 1.875, |s''| <= 5.78).
int64_t min_jerk_rate(Q30 u);
int64_t min_jerk_acc(Q30 u);

}  // namespace hlad::steering
