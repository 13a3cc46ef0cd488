// Bench only (not firmware core, linked into the qemu image for `make bench-arm`): the three hot
// kernels written the way a user might pick instead of fixed point, in single-precision float on
// the M4F's FPU, with the same equations and the same choices as the fixed-point modules:
//   kappa_lookup  aggressiveness/aggressiveness.cpp (bilinear on the same Q14 table in flash)
//   Belcm::step   steering/steering.cpp: the same inputs (the lane's curvature, its rate and the inner
//                 edge included) and the same work: the preview with the curve's slip, the tangent
//                 point or the clothoid's far point and its rate on measurement, the crab filter and
//                 the course stimuli, SI/A/P/ES, the gain-form normalised learning, the projections,
//                 the trim, the lag, the curve's feed-forward and the limits
//                 (tests/steering/test_float_belcm.cpp checks it against the double reference)
//   Game::solve   decision/game.cpp (NV and host predictions, costs, APF trigger, Nash search;
//                 the security-strategy fallback is left out: the bench situation has a Nash)
// Float is not made numerically adequate everywhere: Table IV's 1e-11 learning increments vanish
// against gains of 1e-3 in float. The shipped normalised rule's do not: the BELCM twin's delta_f
// follows the double reference to 7e-8 rad (tests/steering/test_float_belcm.cpp, bound 1e-4).
#pragma once

#include <cstdint>

#include "firmware/decision/decision.hpp"
#include "firmware/steering/steering.hpp"
#include "hlad/params.hpp"

namespace hlad::bench_float {

float kappa_lookup(float v, float r);

// BELCM parameters in float, folded at compile time (no double at run time, as in the product).
struct BelcmParams {
  float eta[3], rate_a[3], rate_p[3], alpha_a;
  float ga0[3], ga_lo[3], ga_hi[3], gp0[3], gp_lo[3], gp_hi[3], xi_lo[3], xi_hi[3], g_base[3];
  float wth0, wth_lo, wth_hi, trim_max;
  float varpi[4], tau_n, tau_f, lag_gain, filter_gain, crab_gain, crab_speed_max, crab_max;
  float e_n_max, dtheta_f_max, delta_star_max, delta_f_max, delta_step_max, v_min, inv_dt;
  float wheelbase, b_r;
  bool normalised, course;
  uint32_t hold_cycles;
};

namespace detail {
constexpr float pow2f(int e) {
  float r = 1.0f;
  for (int i = 0; i < (e < 0 ? -e : e) && i < 200; ++i) {  // bounded
    r = e < 0 ? r * 0.5f : r * 2.0f;
  }
  return r;
}
constexpr float scaled(const steering::Scaled& c) {
  return static_cast<float>(c.mantissa) * pow2f(-c.shift);
}
constexpr float w48(int64_t v) {
  return static_cast<float>(v) * pow2f(-steering::kW48Frac);
}
}  // namespace detail

// From the fixed-point module's own parameters, so both builds run the same calibration.
constexpr BelcmParams make_belcm_params(const steering::Params& q) {
  BelcmParams p{};
  for (int i = 0; i < 3; ++i) {
    p.eta[i] = detail::scaled(q.eta[i]);
    p.rate_a[i] = detail::scaled(q.rate_A[i]);
    p.rate_p[i] = detail::scaled(q.rate_P[i]);
    p.ga0[i] = detail::w48(q.g_A0[i]);
    p.ga_lo[i] = detail::w48(q.g_A_min[i]);
    p.ga_hi[i] = detail::w48(q.g_A_max[i]);
    p.gp0[i] = detail::w48(q.g_P0[i]);
    p.gp_lo[i] = detail::w48(q.g_P_min[i]);
    p.gp_hi[i] = detail::w48(q.g_P_max[i]);
    p.xi_lo[i] = detail::w48(q.xi_min[i]);
    p.xi_hi[i] = detail::w48(q.xi_max[i]);
    p.g_base[i] = detail::w48(q.g_base[i]);
    p.varpi[i] = detail::w48(q.es_w[i]);
  }
  p.varpi[3] = detail::w48(q.es_w_lag);
  p.trim_max = detail::w48(q.trim_max);
  p.normalised = q.normalised;
  p.course = q.course;
  p.crab_gain = static_cast<float>(q.crab_gain.to_double());
  p.crab_speed_max = static_cast<float>(q.crab_speed_max.to_double());
  p.crab_max = static_cast<float>(q.crab_max.to_double());
  p.wheelbase = static_cast<float>(q.wheelbase.to_double());
  p.b_r = static_cast<float>(q.b_r.to_double());
  p.hold_cycles = q.hold_cycles;
  p.alpha_a = detail::scaled(q.alpha_A);
  p.wth0 = detail::w48(q.w_th0);
  p.wth_lo = detail::w48(q.w_th_min);
  p.wth_hi = detail::w48(q.w_th_max);
  p.tau_n = static_cast<float>(q.tau_N.to_double());
  p.tau_f = static_cast<float>(q.tau_F.to_double());
  p.lag_gain = static_cast<float>(q.lag_gain.to_double());
  p.filter_gain = static_cast<float>(q.filter_gain.to_double());
  p.e_n_max = static_cast<float>(q.e_n_max.to_double());
  p.dtheta_f_max = static_cast<float>(q.dtheta_f_max.to_double());
  p.delta_star_max = static_cast<float>(q.delta_star_max.to_double());
  p.delta_f_max = static_cast<float>(q.delta_f_max.to_double());
  p.delta_step_max = static_cast<float>(q.delta_step_max.to_double());
  p.v_min = static_cast<float>(q.v_min.to_double());
  p.inv_dt = static_cast<float>(q.inv_dt.to_double());
  return p;
}

// steering::Inputs in float: the road frame's Y, yaw, v_x, Y_N and the lane's curve at the car.
struct BelcmIn {
  float y, yaw, v_x, y_target;
  float kappa_per_km = 0.0f;        // 1/km, left +
  float inner_edge = 0.0f;          // m, CG to the inner lane edge
  float kappa_rate_per_km2 = 0.0f;  // 1/km^2, the clothoid's c3
};

class Belcm {
 public:
  void configure(const BelcmParams& p) {
    p_ = p;
    reset();
  }
  void reset();
  float step(const BelcmIn& in);  // returns delta_f (limited)

 private:
  float far_curve(float kappa_per_km, float rate_per_km2, float edge, float far_len) const;
  BelcmParams p_{};
  float ga_[3] = {}, gp_[3] = {}, wth_ = 0.0f;
  float lag_ = 0.0f, dtheta_ = 0.0f, slip_ = 0.0f, out_ = 0.0f;
  bool have_prev_ = false;
  float y_prev_ = 0.0f, phi_prev_ = 0.0f, far_len_prev_ = 0.0f, target_prev_ = 0.0f;
  float tangent_prev_ = 0.0f, far_now_prev_ = 0.0f, edge_prev_ = 0.0f, kappa_prev_ = 0.0f, rate_prev_ = 0.0f;
  uint32_t still_ = 0;
};

struct Car {
  bool valid;
  float x, y, v, yaw, kappa, length, width;
};
struct Situation {
  Car host, leader, neighbour, nv_leader;
  float y_lane;
  int8_t alpha_side;
};
struct Result {
  int8_t alpha;
  float hv_ax, nv_ax;
  int nash_count;
};

class Game {
 public:
  static constexpr int kAx = decision::kAxCount;
  static constexpr int kRows = 2 * kAx;
  static constexpr int kSamples = decision::kHorizonSamples;
  Result solve(const Situation& s);

 private:
  struct Track {
    float x[kSamples], y[kSamples], v[kSamples];
  };
  Track host_[kRows], nv_[kAx], leader_, nv_leader_;
  float nv_base_[kAx], nv_lead_[kAx], host_row_[kRows];
  bool row_ok_[kRows];
  bool feasible_[kRows][kAx];
  float hcost_[kRows][kAx], ncost_[kRows][kAx];
};

}  // namespace hlad::bench_float
