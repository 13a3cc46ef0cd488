// Single-track kinematic vehicle model (paper Eq. 1-4; docs/model.md, "Vehicle model") in fixed point.
// State x = [v_x, phi, X, Y], control u = [a_x, delta_f]; one Heun (trapezoidal RK2) step with the
// control held over the step, and a multi-step prediction for the decision's game.
#pragma once

#include "firmware/fixed/fixmath.hpp"
#include "firmware/fixed/units.hpp"
#include "hlad/params.hpp"

namespace hlad::vehicle {

struct Params {
  Meters b_f;               // CG to front axle
  Meters b_r;               // CG to rear axle
  MetersPerSecond v_x_max;  // clamp of the speed state (v_phys_max)
};

// Compile-time conversion of the parameter file's values (no floating point at run time).
constexpr Params make_params(const params::Vehicle& v) {
  return Params{Meters::from_double(v.b_f), Meters::from_double(v.b_r),
                MetersPerSecond::from_double(v.v_phys_max)};
}
inline constexpr Params kDefaultParams = make_params(params::kVehicle);

struct State {
  MetersPerSecond v_x;  // longitudinal speed, [0, v_x_max]
  Radians yaw;          // phi, counter-clockwise from X
  Meters x;             // CG position, ISO 8855 ground frame
  Meters y;
};

struct Control {
  MetersPerSecond2 a_x;  // longitudinal acceleration
  Radians delta_f;       // front wheel angle, |delta_f| < pi/2 (the supervisor limits it to 0.5)
};

// The rates of Eq. 2 that depend on the speed, the yaw and tan(beta) (d v_x / dt = a_x apart).
struct Rates {
  RadiansPerSecond dyaw;
  MetersPerSecond dx;
  MetersPerSecond dy;
};

// The part of a Heun step that does not depend on a_x (tan(beta), the first rates, the
// predictor's yaw and its sin/cos): steps from the same state with the same steer angle and
// different a_x (the game's rows at their first step) share it.
struct StepStart {
  Q24 tan_beta;
  Rates k1;
  Radians yaw_pred;
  fx::SinCos sc_pred;
};

// Upper bound of predict()'s horizon, in steps: storage is the caller's, sized by this.
inline constexpr int kMaxPredictionSteps = 64;

// b_r / (b_f + b_r), the rear share of the wheelbase in tan(beta) (Eq. 3); per configuration: built
// for size.
[[gnu::cold]] constexpr Q30 rear_share_of(const Params& p) {
  return div<Q30>(p.b_r, p.b_f + p.b_r);
}

class Model {
 public:
  constexpr Model() = default;
  explicit constexpr Model(const Params& p) : params_(p), rear_share_(rear_share_of(p)) {}
  void configure(const Params& p) {
    params_ = p;
    rear_share_ = rear_share_of(p);
  }
  const Params& params() const { return params_; }

  // One step of length dt with u held (Heun). The speed stays in [0, v_x_max].
  State step(const State& s, const Control& u, Period dt) const { return step(s, u, dt, fx::sincos(s.yaw)); }
  // The same step with sin and cos of s.yaw given: a caller whose yaw did not move over the previous
  // step (a straight run) evaluates them once.
  State step(const State& s, const Control& u, Period dt, const fx::SinCos& sc_yaw) const {
    return finish(s, start(s, u.delta_f, dt, sc_yaw), u.a_x, dt);
  }
  // The step in two parts: start() without a_x, finish() with it; step() is finish(start()).
  StepStart start(const State& s, Radians delta_f, Period dt, const fx::SinCos& sc_yaw) const;
  State finish(const State& s, const StepStart& st, MetersPerSecond2 a_x, Period dt) const;

  // Yaw rate r = v_x tan(beta) / b_r (Eq. 2) at state s under control u.
  RadiansPerSecond yaw_rate(const State& s, const Control& u) const;

  // steps (clamped to [0, kMaxPredictionSteps]) steps of dt from s with u held; writes the state
  // after each step into out[0..n-1] and returns n.
  int predict(const State& s, const Control& u, Period dt, int steps, State* out) const;
  // The same at delta_f = 0 and a_x held, sin and cos of s.yaw given: step() bit for bit, each
  // step's first rates being the previous step's second ones (a straight run keeps its yaw).
  int predict_straight(const State& s, MetersPerSecond2 a_x, Period dt, const fx::SinCos& sc_yaw, int steps,
                       State* out) const;

 private:
  Params params_ = kDefaultParams;
  Q30 rear_share_ = rear_share_of(kDefaultParams);  // per configuration, not per step
};

}  // namespace hlad::vehicle
