// Independent double-precision reference of the lane-change path and its steering feedforward
// (docs/model.md, "Lane-change path"), written from the equations, not from the fixed-point code:
// the car's point of the path at time t after the change starts is
//   p(t) = from + (goal - from) s(t / T),  s(u) = 10u^3 - 15u^4 + 6u^5,
// T = lc_path_time |goal - from| / lane_width; the near point sees p(t + lc_path_lead); and
//   delta_ff = lc_feedforward (L p''(t) / v^2 + (g_3 / tau_F) p'(t) / v),
// v at least v_x_min_preview, |delta_ff| <= delta_f_max, zero outside 0 < t < T. The documented
// choice it shares with the firmware: lc_path_time and lc_path_lead in whole control cycles.
#pragma once

#include <algorithm>
#include <cmath>

#include "hlad/params.hpp"

namespace hlad::reference {

struct LanePathRef {
  double from = 0.0, goal = 0.0;
  double path_time = 0.0;  // T of this transition, s
  double lead = 0.0;       // s
  double ff = 0.0;         // lc_feedforward
  double wheelbase = 0.0;  // m
  double far_damp = 0.0;   // g_3 / tau_F, s/s
  double v_min = 1.0, delta_max = 0.5;

  static LanePathRef of(const params::Model& m, double from, double goal) {
    LanePathRef r;
    r.from = from;
    r.goal = goal;
    const double dt = params::kControl.cycle_time;
    r.path_time =
        std::round(std::round(m.lc_path_time / dt) * std::fabs(goal - from) / params::kRoad.lane_width) * dt;
    r.lead = std::round(m.lc_path_lead / dt) * dt;
    r.ff = m.lc_feedforward;
    r.wheelbase = params::kVehicle.b_f + params::kVehicle.b_r;
    r.far_damp = m.eta_3 * m.W_A3_0 / m.tau_F;
    r.v_min = params::kSteering.v_x_min_preview;
    r.delta_max = params::kSteering.delta_f_max;
    return r;
  }
  double position(double t) const {  // p(t)
    if (path_time <= 0.0 || t >= path_time) return goal;
    const double u = std::max(t, 0.0) / path_time;
    return from + (goal - from) * u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
  }
  double near_point(double t) const { return position(t + lead); }
  double feedforward(double t, double v) const {
    if (path_time <= 0.0 || t <= 0.0 || t >= path_time) return 0.0;
    const double u = t / path_time;
    const double rate = (goal - from) * 30.0 * u * u * (1.0 - u) * (1.0 - u) / path_time;
    const double acc = (goal - from) * 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (path_time * path_time);
    const double vv = std::max(v, v_min);
    const double d = ff * (wheelbase * acc / (vv * vv) + far_damp * rate / vv);
    return std::clamp(d, -delta_max, delta_max);
  }
};

}  // namespace hlad::reference
