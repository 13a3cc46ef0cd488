// Bench only (not firmware core, linked into the qemu image for `make bench-arm`): the three hot
// kernels written the way a user might pick instead of fixed point, in single-precision float on
// the M4F's FPU, with the same equations and the same choices as the fixed-point modules:
//   kappa_lookup  aggressiveness/aggressiveness.cpp (bilinear on the same Q14 table in flash)
//   Belcm::step   steering/steering.cpp (preview, SI/A/P, gain-form learning, lag, limits)
//   Game::solve   decision/game.cpp (NV and host predictions, costs, APF trigger, Nash search;
//                 the security-strategy fallback is left out: the bench situation has a Nash)
// No attempt is made here to make float numerically adequate (e.g. the BELCM's 1e-11 learning
// increments vanish against gains of 1e-3 in float); only the instruction counts are compared.
#pragma once

#include <cstdint>

#include "hlad/params.hpp"

namespace hlad::bench_float {

float kappa_lookup(float v, float r);

// BELCM parameters in float, folded at compile time (no double at run time, as in the product).
struct BelcmParams {
  float eta[3], rate_a[3], rate_p[3], alpha_a;
  float ga0[3], ga_lo[3], ga_hi[3], gp0[3], gp_lo[3], gp_hi[3];
  float wth0, wth_lo, wth_hi;
  float varpi[4], tau_n, tau_f, lag_gain, filter_gain;
};

constexpr BelcmParams make_belcm_params(const params::Model& m) {
  const double eta[3] = {m.eta_1, m.eta_2, m.eta_3};
  const double wa0[3] = {m.W_A1_0, m.W_A2_0, m.W_A3_0};
  const double wa_lo[3] = {m.W_A1_min, m.W_A2_min, m.W_A3_min};
  const double wa_hi[3] = {m.W_A1_max, m.W_A2_max, m.W_A3_max};
  const double wp0[3] = {m.W_P1_0, m.W_P2_0, m.W_P3_0};
  const double wp_lo[3] = {m.W_P1_min, m.W_P2_min, m.W_P3_min};
  const double wp_hi[3] = {m.W_P1_max, m.W_P2_max, m.W_P3_max};
  BelcmParams p{};
  for (int i = 0; i < 3; ++i) {
    p.eta[i] = static_cast<float>(eta[i]);
    p.rate_a[i] = static_cast<float>(m.alpha_A * eta[i] * eta[i]);
    p.rate_p[i] = static_cast<float>(m.alpha_P * eta[i] * eta[i]);
    p.ga0[i] = static_cast<float>(eta[i] * wa0[i]);
    p.ga_lo[i] = static_cast<float>(eta[i] * wa_lo[i]);
    p.ga_hi[i] = static_cast<float>(eta[i] * wa_hi[i]);
    p.gp0[i] = static_cast<float>(eta[i] * wp0[i]);
    p.gp_lo[i] = static_cast<float>(eta[i] * wp_lo[i]);
    p.gp_hi[i] = static_cast<float>(eta[i] * wp_hi[i]);
  }
  p.alpha_a = static_cast<float>(m.alpha_A);
  p.wth0 = static_cast<float>(m.W_Ath_0);
  p.wth_lo = static_cast<float>(m.W_Ath_min);
  p.wth_hi = static_cast<float>(m.W_Ath_max);
  p.varpi[0] = static_cast<float>(m.varpi_1);
  p.varpi[1] = static_cast<float>(m.varpi_2);
  p.varpi[2] = static_cast<float>(m.varpi_3);
  p.varpi[3] = static_cast<float>(m.varpi_4);
  p.tau_n = static_cast<float>(m.tau_N);
  p.tau_f = static_cast<float>(m.tau_F);
  // 1 - exp(-x), x = dt/tau small: the series to x^4 (relative error < 1e-7 for x <= 0.05).
  const double xl = params::kControl.cycle_time / m.tau_d;
  const double xf = params::kControl.cycle_time / params::kSteering.tau_dtheta_f;
  p.lag_gain = static_cast<float>(xl - xl * xl / 2.0 + xl * xl * xl / 6.0 - xl * xl * xl * xl / 24.0);
  p.filter_gain =
      static_cast<float>(xf - xf * xf / 2.0 + xf * xf * xf / 6.0 - xf * xf * xf * xf / 24.0);
  return p;
}

class Belcm {
 public:
  void configure(const BelcmParams& p) {
    p_ = p;
    reset();
  }
  void reset();
  float step(float y, float yaw, float v_x, float y_target);  // returns delta_f (limited)

 private:
  BelcmParams p_{};
  float ga_[3] = {}, gp_[3] = {}, wth_ = 0.0f;
  float lag_ = 0.0f, dtheta_ = 0.0f, out_ = 0.0f;
  bool have_prev_ = false;
  float y_prev_ = 0.0f, phi_prev_ = 0.0f, far_len_prev_ = 0.0f;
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
  static constexpr int kAx = 13;
  static constexpr int kRows = 2 * kAx;
  static constexpr int kSamples = 6;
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
