// Human-like lateral control (paper Sec. III-C/D, Eq. 5-22, Algorithm 1): two-point preview on a
// straight road, the BELCM learner, the neuromuscular lag and the output limits, at the fixed 10 ms
// step (params::kControl.cycle_time). docs/model.md, "Steering: two-point preview and BELCM".
//
// Choices (the paper leaves them open; the double reference tests/reference/belcm_reference.hpp
// implements the same ones):
// - dtheta_F is the finite difference of theta_F "on measurement": the previous far-point angle is
//   re-evaluated with the current Y_N, so a Y_N switch gives no derivative kick (a step of the
//   reference is not a motion of the far point); the yaw difference is wrapped. The raw difference
//   is clamped to +-dtheta_f_max and low-pass filtered, first order with tau_dtheta_f, discretised
//   exactly (zero-order hold): d_k = d_{k-1} + (1 - b)(raw_k - d_{k-1}), b = exp(-dt/tau).
// - Algorithm 1 order: SI and ES (ES with the previous lag output), Eq. 9 and 12 with the A and P
//   of the old weights, project every weight onto its bounds, then delta_f* = A - P with the new
//   ones.
// - Two learning rules share that engine ([steering] learn_design, docs/model.md):
//   1 (shipped) normalised stimuli SI_i = s_i / si_ref_i, ES = learn_target x the initial
//     near-point law + the initial far-point law (varpi_4 = 0), the errors of Eq. 9 and 12 divided
//     by 1 + |SI|^2 (normalised LMS), alpha = dt / learn_tau, learning only while Y_N has been still
//     for learn_hold, the far point and W_Ath frozen, the law xi_i = g_Ai - g_Pi projected onto
//     [1, learn_box] x its initial value, and the learned part of delta_f* (against the initial
//     law) limited to +-learn_trim_max; the learned part (and so SI, ES and Eq. 9, 12) sees the
//     near point along the direction of travel: e_N' = Y_N - Y - tau_N (v_x phi + slip) and
//     theta_N' = theta_N - slip / v_x, slip = dY/dt - v_x phi (the lateral speed beside the
//     yaw's) low-passed with learn_crab_tau and bounded to +-learn_crab_max v_x, so a crab under a
//     side force is a visible error; the initial law keeps the yaw (Eq. 13-14), so learning off is
//     that law exactly: delta_f* = sum g0_i s_i + sum (xi_i - g0_i) s'_i. The low-pass is linear
//     on the raw difference (its range guard, learn_crab_speed_max, is far beyond sensor noise),
//     so position noise is averaged, not clipped into a bias;
//   0 Table IV as written: eta, varpi and alpha of the model, the W_* box of the parameter file.
// - The lag 1/(1 + tau_d s) (Eq. 22) for a held input: y_k = y_{k-1} + (1 - a)(u_k - y_{k-1}),
//   a = exp(-dt/tau_d) folded at compile time.
// - No wind-up: the limits (|delta_f| <= delta_f_max, then the rate limit) act on the output only.
//   The lag state and ES keep the unlimited lag output (the driver's own muscle output; feeding the
//   limiter back would make the learner chase the actuator), the weights are clamped to their
//   bounds (the only integrators), and delta_f* is range-guarded to +-delta_star_max, so after a
//   saturation the output rejoins the lag at once.
//
// Fixed-point scaling (ranges proved here, checked by params_in_range() and static_asserts, tested
// at the range ends in tests/steering/test_steering.cpp):
// - signals s = [e_N (Q16 m, clamped +-e_n_max <= 32), theta_N (Q24 rad, |.| < 3pi/2 since phi is
//   wrapped to +-pi), dtheta_F (Q24 rad/s, clamped +-dtheta_f_max <= 16)]. The preview's angles
//   (theta_N, theta_F, the tangent point, atan(L kappa)) come from fx::kernel::atan2_oct_q24 of two
//   32-bit raws: one 32-bit long division, a degree-9 polynomial in SMULLs, |error| <= 4e-8 rad.
// - The weights are stored as the gains they make: g_Ai = eta_i W_Ai, g_Pi = eta_i W_Pi (then
//   xi_i = g_Ai - g_Pi, Eq. 21); W_Ath as itself. With Table IV's eta_1 = 2e-6 the paper's W_A1 is
//   ~2000 while g_A1 = 0.004 rad/m; every gain is O(1). Format: int64 with 48 fraction bits
//   ("W48", range +-32768, step 3.6e-15), bounds |g|, |W_Ath| <= kGainLimit = 16.
// - SI_i = eta_i s_i in W48: x * mantissa < 2^29.3 * 2^31, shifted by eta_shift >= -8 (a left
//   shift multiplies). |SI_i| <= eta_i |s_i|max <= 512
//   (params_in_range). A_th = max SI_i is reduced to Q28 (saturating at +-8) for W_Ath * A_th; a
//   set whose |SI| can pass 7.9 must have W_Ath and its rate at 0 (its thalamus path is off).
// - A, P, the initial law and ES in W48: |A| + |P| + |base| < 2^14, |ES| < 2^14 and
//   |ES| + |A| + |P| < 2^14 from sum |g_i| |s_i|max (|varpi_i| |s_i|max, varpi_4 delta_star_max),
//   params_in_range's upper bounds in Q32 integers: every W48 value of the step but base + trim is
//   below 2^62, so its roundings to Q16/Q24/Q28 are an add and a shift (v + 2^31 fits), and base +
//   trim (< 2^15) is clamped to +-delta_star_max in W48 before its rounding (exact there). Each of A, P, ES,
//   the initial law and the learned part sum_i (g_Ai - g_Pi - g_base,i) s'_i is one exact sum of W48 x Q24
//   products (wide::Dot<24>: every weight below 2^62, |g_A - g_P - g_base| <= 48, every stimulus below 2^30
//   in Q24, e_N widened by 2^8), rounded once to W48: two SMLALs a product, no 96-bit product in the step.
// - Learning in gain form: dg_Ai = eta_i dW_Ai = (alpha_A eta_i^2) s_i max(0, ES - A) n with
//   n = 1/(1 + |SI|^2) (rule 1; 1 for rule 0). n: |SI_i| clamped to 8 and squared in Q24^2 = W48
//   (sum < 3 * 2^54), d = 1 + sum >> 18 in Q30 (in [2^30, 193 2^30)), n = 2^60 / d in Q30 (<= 2^30)
//   as one 32-bit long division (div_unit_q30) of 2^(30-k) by d >> k, k <= 6 the bits d has above
//   a word (d's truncation: relative 2^-32; k = 0, exact, while |SI|^2 < 3). The error E (reward
//   or correction, W48, |E| <= |ES| + |A| + |P| < 2^14, below 2^62) times n <= 1 is one
//   mul_shift_le32 (two 32 x 32 -> 64 products), then reduced to e_frac
//   fraction bits, chosen by make_params so that |E| 2^e_frac < 2^31 (params_in_range checks the
//   bound). s_raw * E_raw < 2^29.3 * 2^31 is exact in int64, then times the rate's 31-bit mantissa
//   in 96 bits (mul_shift) and rounded once to W48: Table IV's rates in gain form (alpha eta_1^2 =
//   8e-13) keep their 1e-11 increments (3e3 LSB).
// - dg <= c |s| |E| may exceed the W48 range for big rates: mul_shift saturates to +-2^63, and the
//   clamp to the bounds (|bound| <= 16) then gives exactly the clamped double result.
// - The trim: base = sum g_base,i s_i (the initial law) in W48, delta_f* = base + clamp(A - P -
//   base, +-trim_max): |A| + |P| + |base| < 2^14 (params_in_range) keeps A - P - base inside it;
//   trim_max <= 2^14 rad, and rule 0 sets 2^14: no limit.
// - The course stimuli s': e_N' clamped to +-e_n_max, theta_N' to +-4.72 rad: the same ranges as
//   e_N and theta_N, so every bound above holds for them; delta_f* = base(s) + A(s') - P(s') -
//   base(s') stays below |A| + |P| + 2 |base| < 2^15 (W48's range). The raw slip is formed in Q41
//   (Q16 dY/dt, v_x times twice the step's middle yaw, Q16 * Q24), clamped to
//   +-learn_crab_speed_max <= 1000 m/s (2^51 in Q41), then widened to W48; e_N' is formed in Q40
//   and rounded once, as e_N; the crab slip / v_x (|.| <= crab_max <= 1/2, so num <= den) is one
//   32-bit long division (div_unit_q30, den = v_x 2^8 fits a word below 256 m/s) rounded from Q30
//   to Q24 (|error| <= 0.51 LSB), the 64-bit division only beyond 256 m/s.
// - The lag, the slip and the dtheta_F filters keep their state in W48 too, so their rounding
//   (3.6e-15 per step) never accumulates to an output LSB.
// - Why the gains and states are not 32-bit words: Table IV's slow channels learn by 1e-11 rad/m a
//   step (alpha eta_1^2 = 8e-13) and the fixed learner follows the double one to 1e-11 rad/m in
//   xi_1 (test_steering; the normalised rule to 1e-6 of the box: HLM-B 1.25e-8 rad/m measured
//   against 2.8e-8): a weight needs about 45 significant bits (0.004 rad/m to 1e-13), which no Q
//   format of 32 bits holds over the box. The products take the stimuli as 32-bit words and the
//   weight as two words (Dot<24>: two SMLALs a term), rounded once.
#pragma once

#include <cstdint>

#include "firmware/fixed/compile_time.hpp"
#include "firmware/fixed/units.hpp"
#include "hlad/params.hpp"

namespace hlad::steering {

// int64 with 48 fraction bits: weights, gains, SI, A, P, ES, lag and filter states.
inline constexpr int kW48Frac = 48;
inline constexpr double kGainLimit = 16.0;    // |g|, |W_Ath| bound, see the file comment
inline constexpr int kChannels = 3;           // e_N, theta_N, dtheta_F (Eq. 16)
inline constexpr int kNearChannels = 2;       // e_N, theta_N: the near point's channels
inline constexpr double kTrimNone = 16384.0;  // rad: the trim limit of a rule without one (2^14)

// A non-negative compile-time constant c = mantissa * 2^-shift, mantissa in [2^30, 2^31) (or 0).
struct Scaled {
  int32_t mantissa;
  int shift;
};

namespace detail {

constexpr Scaled make_scaled(double c) {
  if (!(c > 0.0)) {
    return Scaled{0, 0};
  }
  int k = 0;
  double m = c;
  for (int i = 0; i < 300 && m < 1073741824.0; ++i) {  // bring into [2^30, 2^31)
    m *= 2.0;
    ++k;
  }
  for (int i = 0; i < 300 && m >= 2147483648.0; ++i) {
    m *= 0.5;
    --k;
  }
  int64_t r = static_cast<int64_t>(m);  // truncation of a positive value, then round half up
  if (m - static_cast<double>(r) >= 0.5) {
    ++r;
  }
  if (r >= 2147483648LL) {
    r >>= 1;
    --k;
  }
  return Scaled{static_cast<int32_t>(r), k};
}

// Nearest W48 value (ties away from zero) of a compile-time constant.
constexpr int64_t to_w48(double v) {
  const double s = v * ct::pow2(kW48Frac);
  const double mag = s < 0.0 ? -s : s;
  int64_t r = static_cast<int64_t>(mag);
  if (mag - static_cast<double>(r) >= 0.5) {
    ++r;
  }
  return s < 0.0 ? -r : r;
}

constexpr double dabs(double v) {
  return v < 0.0 ? -v : v;
}
constexpr double dmax(double a, double b) {
  return a > b ? a : b;
}

// Fraction bits for the learning errors: the largest e <= 40 with bound * 2^e < 2^30.
constexpr int error_frac(double bound) {
  int e = 40;
  for (int i = 0; i < 64 && e > 0 && bound * ct::pow2(e) >= 1073741824.0; ++i) {
    --e;
  }
  return e;
}

}  // namespace detail

struct Params {
  // Eq. 16: SI_i = eta_i * s_i, s_i raw in its format (Q16, Q24, Q24).
  Scaled eta[kChannels];
  int eta_shift[kChannels];  // shift from s_raw * mantissa to W48
  // Learning rates in gain form: alpha_A eta_i^2, alpha_P eta_i^2 (see the file comment).
  Scaled rate_A[kChannels];
  Scaled rate_P[kChannels];
  int rate_shift_A[kChannels];  // from s_raw * E_raw (Fs + e_frac bits) * mantissa to W48
  int rate_shift_P[kChannels];
  Scaled alpha_A;        // W_Ath's rate (Eq. 9 with A_th)
  int alpha_shift;       // from A_th(Q28) * E(e_frac) * mantissa to W48
  int e_frac;            // fraction bits of the learning errors in the products
  bool normalised;       // the errors divided by 1 + |SI|^2 (normalised LMS)
  bool course;           // the learned part sees the near point along the direction of travel
  bool table_iv_ok;      // the model's varpi inside rule 0's proved ranges, whichever rule runs
  uint32_t hold_cycles;  // learn only when Y_N has not moved for this many steps
  // Initial weights and bounds, gains g = eta_i W in W48 (W_Ath as itself).
  int64_t g_A0[kChannels], g_A_min[kChannels], g_A_max[kChannels];
  int64_t g_P0[kChannels], g_P_min[kChannels], g_P_max[kChannels];
  int64_t w_th0, w_th_min, w_th_max;
  int64_t xi_min[kChannels], xi_max[kChannels];  // the law's projection, xi = g_A - g_P
  int64_t g_base[kChannels];                     // the initial law the trim is measured from
  int64_t trim_max;                              // |delta_f* - base law| bound, W48 rad
  // Eq. 17 weights in W48: ES = sum es_w_i s_i + es_w_lag delta_f.
  int64_t es_w[kChannels];
  int64_t es_w_lag;
  Q24 tau_N;        // s
  Q24 tau_F;        // s
  Q30 lag_gain;     // 1 - exp(-dt/tau_d), Eq. 22 exact for the 10 ms hold
  Q30 filter_gain;  // 1 - exp(-dt/tau_dtheta_f)
  Q30 crab_gain;    // 1 - exp(-dt/learn_crab_tau)
  MetersPerSecond crab_speed_max;
  Radians crab_max;
  Q16 inv_dt;  // 1/dt, 1/s
  // Range guards and output limits (firmware/params/hlad.params [steering]).
  Meters e_n_max;
  RadiansPerSecond dtheta_f_max;
  Radians delta_star_max;
  Radians delta_f_max;
  Radians delta_step_max;  // delta_f_rate_max * dt
  MetersPerSecond v_min;
  Meters wheelbase;  // m, b_f + b_r: the curve's kinematic steering angle
  Meters b_r;        // m, CG to rear axle: the body's slip on a curve
};

// The learning rule a set is made with ([steering] learn_design).
enum class Design : uint8_t { kTableIV = 0, kNormalised = 1 };
constexpr Design design_of(const params::Steering& s) {
  return s.learn_design >= 0.5 ? Design::kNormalised : Design::kTableIV;
}

// The preview times, the learning gate's hold and trim limit, the filters' gains and the limits.
constexpr void set_preview_and_limits(const params::Model& m, const params::Steering& s, double dt,
                                      Params* out) {
  Params& p = *out;
  const bool norm = design_of(s) == Design::kNormalised;
  p.hold_cycles =
      norm ? static_cast<uint32_t>(ct::round_nonneg(s.learn_hold > 0.0 ? s.learn_hold / dt : 0.0)) : 0U;
  p.trim_max = detail::to_w48(norm ? s.learn_trim_max : kTrimNone);
  p.tau_N = Q24::from_double(m.tau_N);
  p.tau_F = Q24::from_double(m.tau_F);
  p.lag_gain = Q30::from_double(1.0 - ct::exp(-dt / m.tau_d));
  p.filter_gain = Q30::from_double(1.0 - ct::exp(-dt / s.tau_dtheta_f));
  p.crab_gain = Q30::from_double(s.learn_crab_tau > 0.0 ? 1.0 - ct::exp(-dt / s.learn_crab_tau) : 1.0);
  p.crab_speed_max = MetersPerSecond::from_double(s.learn_crab_speed_max);
  p.crab_max = Radians::from_double(s.learn_crab_max);
  p.inv_dt = Q16::from_double(1.0 / dt);
  p.e_n_max = Meters::from_double(s.e_n_max);
  p.dtheta_f_max = RadiansPerSecond::from_double(s.dtheta_f_max);
  p.delta_star_max = Radians::from_double(s.delta_star_max);
  p.delta_f_max = Radians::from_double(s.delta_f_max);
  p.delta_step_max = Radians::from_double(s.delta_f_rate_max * dt);
  p.v_min = MetersPerSecond::from_double(s.v_x_min_preview);
  p.wheelbase = Meters::from_double(params::kVehicle.b_f + params::kVehicle.b_r);
  p.b_r = Meters::from_double(params::kVehicle.b_r);
}

constexpr Params make_params(const params::Model& m, const params::Steering& s = params::kSteering,
                             double dt = params::kControl.cycle_time) {
  Params p{};
  const bool norm = design_of(s) == Design::kNormalised;
  const double eta_iv[kChannels] = {m.eta_1, m.eta_2, m.eta_3};
  const double si_ref[kChannels] = {s.si_ref_1, s.si_ref_2, s.si_ref_3};
  const int frac[kChannels] = {Meters::kFracBits, Radians::kFracBits, RadiansPerSecond::kFracBits};
  const double wa0[kChannels] = {m.W_A1_0, m.W_A2_0, m.W_A3_0};
  const double wa_lo[kChannels] = {m.W_A1_min, m.W_A2_min, m.W_A3_min};
  const double wa_hi[kChannels] = {m.W_A1_max, m.W_A2_max, m.W_A3_max};
  const double wp0[kChannels] = {m.W_P1_0, m.W_P2_0, m.W_P3_0};
  const double wp_lo[kChannels] = {m.W_P1_min, m.W_P2_min, m.W_P3_min};
  const double wp_hi[kChannels] = {m.W_P1_max, m.W_P2_max, m.W_P3_max};
  const double varpi[kChannels] = {m.varpi_1, m.varpi_2, m.varpi_3};
  const double s_max[kChannels] = {s.e_n_max, 4.72, s.dtheta_f_max};
  const double alpha = norm ? (s.learn_tau > 0.0 ? dt / s.learn_tau : 0.0) : 0.0;
  double bound_es = 0.0, bound_a = 0.0, bound_p = 0.0;  // |ES|, |A|, |P| maxima (double, rad)
  for (int i = 0; i < kChannels; ++i) {
    const double g0 = eta_iv[i] * wa0[i];  // the calibrated initial gain
    const bool near = i < kNearChannels;
    const double eta = norm ? 1.0 / si_ref[i] : eta_iv[i];
    p.eta[i] = detail::make_scaled(eta);
    p.eta_shift[i] = frac[i] + p.eta[i].shift - kW48Frac;
    const double ra = norm ? (near ? alpha * eta * eta : 0.0) : m.alpha_A * eta * eta;
    const double rp = norm ? (near ? alpha * eta * eta : 0.0) : m.alpha_P * eta * eta;
    p.rate_A[i] = detail::make_scaled(ra);
    p.rate_P[i] = detail::make_scaled(rp);
    double ga_lo = eta_iv[i] * wa_lo[i], ga_hi = eta_iv[i] * wa_hi[i];
    double gp_lo = eta_iv[i] * wp_lo[i], gp_hi = eta_iv[i] * wp_hi[i];
    double gp0 = eta_iv[i] * wp0[i];
    double es = varpi[i];
    if (norm) {
      const double box = near ? s.learn_box : 1.0;
      ga_lo = g0;
      ga_hi = box * g0;
      gp_lo = (1.0 - box) * g0;
      gp_hi = (box - 1.0) * g0;
      gp0 = 0.0;
      es = (near ? s.learn_target : 1.0) * g0;  // ES: the stiffer near-point law, Eq. 17
    }
    p.g_A0[i] = detail::to_w48(g0);
    p.g_A_min[i] = detail::to_w48(ga_lo);
    p.g_A_max[i] = detail::to_w48(ga_hi);
    p.g_P0[i] = detail::to_w48(gp0);
    p.g_P_min[i] = detail::to_w48(gp_lo);
    p.g_P_max[i] = detail::to_w48(gp_hi);
    p.xi_min[i] = norm ? detail::to_w48(g0) : p.g_A_min[i] - p.g_P_max[i];
    p.xi_max[i] = norm ? detail::to_w48((near ? s.learn_box : 1.0) * g0) : p.g_A_max[i] - p.g_P_min[i];
    p.g_base[i] = detail::to_w48(g0);
    p.es_w[i] = detail::to_w48(es);
    bound_es += detail::dabs(es) * s_max[i];
    bound_a += detail::dmax(detail::dabs(ga_lo), detail::dabs(ga_hi)) * s_max[i];
    bound_p += detail::dmax(detail::dabs(gp_lo), detail::dabs(gp_hi)) * s_max[i];
  }
  const double es_lag = norm ? 0.0 : m.varpi_4;
  p.es_w_lag = detail::to_w48(es_lag);
  bound_es += detail::dabs(es_lag) * s.delta_star_max;
  const double th_lo = norm ? 0.0 : m.W_Ath_min, th_hi = norm ? 0.0 : m.W_Ath_max;
  bound_a += detail::dmax(detail::dabs(th_lo), detail::dabs(th_hi)) * 8.0;  // |A_th| <= 8 (Q28)
  p.e_frac = detail::error_frac(bound_es + bound_a + bound_p);
  p.normalised = norm;
  p.course = norm;
  // Rule 0 stays available, so its set is checked even when rule 1 runs (ES of rule 0 proved for
  // varpi_1 <= 100 rad/m, varpi_4 <= 5000).
  p.table_iv_ok = m.varpi_1 >= 0.0 && m.varpi_1 <= 100.0 && m.varpi_2 >= 0.0 && m.varpi_3 >= 0.0 &&
                  m.varpi_4 >= 0.0 && m.varpi_4 <= 5000.0;
  for (int i = 0; i < kChannels; ++i) {
    p.rate_shift_A[i] = p.rate_A[i].mantissa == 0 ? 0 : frac[i] + p.e_frac + p.rate_A[i].shift - kW48Frac;
    p.rate_shift_P[i] = p.rate_P[i].mantissa == 0 ? 0 : frac[i] + p.e_frac + p.rate_P[i].shift - kW48Frac;
  }
  p.alpha_A = detail::make_scaled(norm ? 0.0 : m.alpha_A);
  p.alpha_shift = p.alpha_A.mantissa == 0 ? 0 : 28 + p.e_frac + p.alpha_A.shift - kW48Frac;
  p.w_th0 = detail::to_w48(norm ? 0.0 : m.W_Ath_0);
  p.w_th_min = detail::to_w48(th_lo);
  p.w_th_max = detail::to_w48(th_hi);
  set_preview_and_limits(m, s, dt, &p);
  return p;
}

// The same set with every learning rate at zero: the weights stay at their initial values and
// delta_f* is the fixed-gain preview law of the initial weights (Eq. 18).
constexpr Params frozen(Params p) {
  for (int i = 0; i < kChannels; ++i) {
    p.rate_A[i] = Scaled{0, 0};
    p.rate_P[i] = Scaled{0, 0};
    p.rate_shift_A[i] = 0;
    p.rate_shift_P[i] = 0;
  }
  p.alpha_A = Scaled{0, 0};
  p.alpha_shift = 0;
  return p;
}

namespace detail {

// Upper bound in Q32 of |w| * s_max for w in W48 and s_max raw with `frac` fraction bits
// (|w| <= 2^63, s_max < 2^31): (|w| >> 32 + 1) * (s_max >> (frac - 16) + 1) in Q16 * Q16.
constexpr int64_t product_bound_q32(int64_t w, int64_t s_max_raw, int frac) {
  const int64_t wm = (w < 0 ? -w : w) >> 32;  // Q16, < 2^31
  const int64_t sm = (s_max_raw >> (frac - 16)) + 1;
  return (wm + 1) * sm;
}
constexpr int64_t abs_max(int64_t a, int64_t b) {
  const int64_t x = a < 0 ? -a : a, y = b < 0 ? -b : b;
  return x > y ? x : y;
}

}  // namespace detail

// The ranges the file comment's proof assumes (integer-only: configure() runs it on the ECU).
[[gnu::cold]] constexpr bool params_in_range(const Params& p) {
  constexpr int64_t kLim = int64_t{16} << kW48Frac;                        // kGainLimit
  constexpr int64_t kSiMax = int64_t{79} * (int64_t{1} << kW48Frac) / 10;  // 7.9: Q28 holds A_th
  constexpr int64_t kSiWide = int64_t{512} << kW48Frac;                    // SI in W48 and scale32
  constexpr int64_t kThetaNMax = int64_t{472} * (int64_t{1} << 24) / 100;  // 3pi/2 < 4.72 rad
  constexpr int64_t kSum = int64_t{1} << (14 + 32);                        // 2^14 in Q32
  const int64_t s_max[kChannels] = {p.e_n_max.raw(), kThetaNMax, p.dtheta_f_max.raw()};
  const int frac[kChannels] = {16, 24, 24};
  bool ok = p.e_n_max.raw() > 0 && p.e_n_max.raw() <= (int64_t{32} << 16) && p.dtheta_f_max.raw() > 0 &&
            p.dtheta_f_max.raw() <= (int64_t{16} << 24) && p.delta_star_max.raw() > 0 &&
            p.delta_star_max.raw() <= (int64_t{3} << 23) && p.delta_f_max.raw() > 0 &&
            p.delta_step_max.raw() > 0 && p.tau_N.raw() > 0 && p.tau_F.raw() > 0 && p.v_min.raw() > 0 &&
            p.lag_gain.raw() > 0 && p.lag_gain.raw() <= (int64_t{1} << 30) && p.filter_gain.raw() > 0 &&
            p.filter_gain.raw() <= (int64_t{1} << 30) && p.crab_gain.raw() > 0 &&
            p.crab_gain.raw() <= (int64_t{1} << 30) && p.crab_max.raw() >= 0 && p.crab_speed_max.raw() >= 0 &&
            p.crab_speed_max.raw() <= (int64_t{1000} << 16) && p.crab_max.raw() <= (int64_t{1} << 23) &&
            p.es_w_lag > -(int64_t{1} << 62) && p.es_w_lag < (int64_t{1} << 62) && p.alpha_shift >= 0 &&
            p.alpha_shift <= 95 && p.w_th_min <= p.w_th0 && p.w_th0 <= p.w_th_max && p.w_th_min >= -kLim &&
            p.w_th_max <= kLim && p.e_frac >= 0 && p.e_frac <= 40 && p.trim_max >= 0 &&
            p.trim_max <= (int64_t{1} << (14 + kW48Frac));
  const bool thalamus_off = p.w_th_min == 0 && p.w_th_max == 0 && p.alpha_A.mantissa == 0;
  int64_t es = detail::product_bound_q32(p.es_w_lag, p.delta_star_max.raw(), 24);
  int64_t a = detail::product_bound_q32(detail::abs_max(p.w_th_min, p.w_th_max), int64_t{8} << 24, 24);
  int64_t pf = 0, base = 0;
  for (int i = 0; i < kChannels && ok; ++i) {
    const bool shifts = p.eta_shift[i] >= -8 && p.eta_shift[i] <= 62 && p.rate_shift_A[i] >= 0 &&
                        p.rate_shift_A[i] <= 95 && p.rate_shift_P[i] >= 0 && p.rate_shift_P[i] <= 95;
    // |SI_i| max = mantissa * s_max / 2^eta_shift in W48 (product < 2^31 * 2^29.3; a negative
    // shift multiplies, checked against 512 before it could overflow).
    const int64_t prod = p.eta[i].mantissa >= 0 ? p.eta[i].mantissa * s_max[i] : 0;
    const int64_t si_max =
        !shifts               ? kSiWide + 1
        : p.eta_shift[i] >= 0 ? prod >> p.eta_shift[i]
                              : (prod > (kSiWide >> -p.eta_shift[i]) ? kSiWide + 1 : prod << -p.eta_shift[i]);
    ok = ok && shifts && p.eta[i].mantissa >= 0 && si_max <= kSiWide && (si_max <= kSiMax || thalamus_off) &&
         p.g_A_min[i] <= p.g_A0[i] && p.g_A0[i] <= p.g_A_max[i] && p.g_P_min[i] <= p.g_P0[i] &&
         p.g_P0[i] <= p.g_P_max[i] && p.g_A_min[i] >= -kLim && p.g_A_max[i] <= kLim &&
         p.g_P_min[i] >= -kLim && p.g_P_max[i] <= kLim && p.xi_min[i] <= p.g_A0[i] - p.g_P0[i] &&
         p.g_A0[i] - p.g_P0[i] <= p.xi_max[i] && p.xi_min[i] >= -2 * kLim && p.xi_max[i] <= 2 * kLim &&
         p.g_base[i] >= -kLim && p.g_base[i] <= kLim && p.es_w[i] > -(int64_t{1} << 62) &&
         p.es_w[i] < (int64_t{1} << 62);
    es += detail::product_bound_q32(p.es_w[i], s_max[i], frac[i]);
    a += detail::product_bound_q32(detail::abs_max(p.g_A_min[i], p.g_A_max[i]), s_max[i], frac[i]);
    pf += detail::product_bound_q32(detail::abs_max(p.g_P_min[i], p.g_P_max[i]), s_max[i], frac[i]);
    base += detail::product_bound_q32(p.g_base[i], s_max[i], frac[i]);
  }
  // |A| + |P| + |base| < 2^14, |ES| < 2^14; |E| <= |ES| + |A| + |P| < 2^14 with E 2^e_frac < 2^31.
  const int64_t e_bound = es + a + pf;  // Q32, < 3 * 2^46
  const bool e_fits = p.e_frac <= 32 ? e_bound < (int64_t{1} << (63 - p.e_frac))
                                     : (e_bound << (p.e_frac - 32)) < (int64_t{1} << 31);
  return ok && p.table_iv_ok && es < kSum && a + pf + base < kSum && e_bound < kSum && e_fits;
}

inline constexpr Params kHlmA = make_params(params::kHlmA);
inline constexpr Params kHlmB = make_params(params::kHlmB);
static_assert(params_in_range(kHlmA), "HLM-A steering parameters outside the proved ranges");
static_assert(params_in_range(kHlmB), "HLM-B steering parameters outside the proved ranges");

struct Inputs {
  Meters y;             // vehicle lateral position Y (ISO 8855)
  Radians yaw;          // phi (any value; wrapped to +-pi inside)
  MetersPerSecond v_x;  // longitudinal speed
  Meters y_target;      // Y_N: the near point on the centre of the lane being followed
  // The lane's curve (docs/model.md, "Road geometry"): y, yaw and Y_N are in the road frame; the
  // curvature of the lane at the car (1/km, left +, |.| <= 16) and the distance from the CG to the
  // lane's inner edge on that curve (the tangent point's edge); the curvature's rate along the
  // lane (1/km^2, the clothoid's c3, |.| <= 1024), which places the far point on the clothoid.
  // Zero: the straight road's law.
  Q16 kappa_per_km = Q16::zero();
  Meters inner_edge = Meters::zero();
  int16_t kappa_rate_per_km2 = 0;
};

struct Outputs {
  Radians delta_f;            // front wheel angle to the vehicle, limited (|.| <= delta_f_max, rate)
  Radians delta_f_star;       // Eq. 18 (trimmed, range-guarded), the brain's ideal angle
  Radians delta_lag;          // Eq. 22 before the limits
  Radians delta_curve;        // the lane curvature's kinematic angle, added after the lag
  Meters e_n;                 // Eq. 13
  Radians theta_n;            // Eq. 14
  Radians theta_f;            // far-point angle (the far point on the lane centre)
  RadiansPerSecond dtheta_f;  // filtered derivative of theta_F (on measurement)
  Q16 es;                     // Eq. 17 (rounded to Q16)
  Radians trim;               // delta_f* minus the initial law (after the trim limit)
  Radians crab;               // direction of travel minus yaw, filtered (0 unless the set uses it)
  Meters e_n_course;          // e_N along the direction of travel (the learned part's stimulus)
  Radians theta_n_course;     // theta_N along the direction of travel
  bool learning;              // Eq. 9 and 12 ran this step (Y_N still long enough)
  bool projected;             // a bound changed a weight this step
  bool limited;               // the magnitude or the rate limit acted this step
};

// The learner's state, gains in W48 (g = eta_i W; W_Ath as itself). For diagnostics and tests.
struct Weights {
  int64_t g_A[kChannels];
  int64_t g_P[kChannels];
  int64_t w_th;
};

enum class Status : uint8_t { kOk, kInvalidParams };

class LateralController {
 public:
  LateralController() { configure(kHlmA); }
  explicit LateralController(const Params& p) { configure(p); }

  // Takes p and resets; a Params outside params_in_range() is refused (the old one stays).
  [[gnu::cold]] Status configure(const Params& p);
  [[gnu::cold]] void reset();
  // One 10 ms step (the cycle_time the Params were made for).
  Outputs step(const Inputs& in);

  const Weights& weights() const { return w_; }
  const Params& params() const { return p_; }

 private:
  void preview(const Inputs& in, Outputs* o);
  Radians far_curve(const Inputs& in, Meters edge, Meters far_len) const;
  Radians brain(Outputs* o);
  bool learn(const int32_t (&s)[kChannels], const int64_t (&si)[kChannels], int32_t a_th28, int64_t reward,
             int64_t correction);
  int32_t normaliser_q30(const int64_t (&si)[kChannels]) const;

  Params p_{};
  Weights w_{};
  int64_t lag_ = 0;     // W48 rad, unlimited lag output
  Radians lag24_{};     // lag_ rounded to Q24 (the previous step's delta_lag)
  int64_t dtheta_ = 0;  // W48 rad/s, filter state
  int64_t slip_ = 0;    // W48 m/s, filter state of dY/dt - v_x phi
  Radians out_{};       // last limited output (rate limiter state)
  bool have_prev_ = false;
  Meters y_prev_{};
  Radians phi_prev_{};
  Meters far_len_prev_{};
  Radians tangent_prev_{};  // the tangent point's angle to the lane at the previous step
  Radians far_now_prev_{};  // the far angle of the previous step (with its Y_N)
  Meters target_prev_{};
  Meters edge_prev_{};  // the previous step's inner edge
  Q16 kappa_prev_{};    // the lane's curve the previous step's far angle was taken on
  int16_t kappa_rate_prev_ = 0;
  uint32_t still_ = 0;  // steps Y_N has not moved (saturates at hold_cycles)
};

}  // namespace hlad::steering
