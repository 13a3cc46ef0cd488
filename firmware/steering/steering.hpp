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
//   of the old weights, clamp every weight to its bounds, then delta_f* = A - P with the new ones.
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
//   wrapped to +-pi), dtheta_F (Q24 rad/s, clamped +-dtheta_f_max <= 16)].
// - The weights are stored as the gains they make: g_Ai = eta_i W_Ai, g_Pi = eta_i W_Pi (then
//   xi_i = g_Ai - g_Pi, Eq. 21); W_Ath as itself. With eta_1 = 2e-6 the paper's W_A1 is ~2000 while
//   g_A1 = 0.004 rad/m; every gain is O(1). Format: int64 with 48 fraction bits ("W48", range
//   +-32768, step 3.6e-15), bounds |g|, |W_Ath| <= kGainLimit = 16.
// - Learning in gain form: dg_Ai = eta_i dW_Ai = (alpha_A eta_i^2) s_i max(0, ES - A). The rate
//   alpha_A eta_1^2 = 8e-13 is kept as a 31-bit mantissa and a shift (Scaled), so the increment
//   (typically 1e-11 per step, 3e3 LSB of W48) is never rounded to zero: measured against the
//   double reference in the tests. Product chain: s_raw * E_raw (E in Q16, |E| < 2^14.5 from the
//   ES bound below) < 2^27.3 * 2^30 = 2^57.3 exact in int64, then times the mantissa (< 2^31)
//   in 96 bits (mul_shift) and rounded once to W48.
// - SI_i = eta_i s_i in W48 (|SI| <= eta_i |s_i|max <= 7.9, params_in_range); A_th = max SI_i,
//   reduced to Q28 (range +-8) for W_Ath * A_th.
// - A_i = g_i s_i in W48: |A|, |P| <= 16 * (32 + 4.8 + 16) + 16 * 8 < 1000, far inside +-32768.
// - ES in Q16: |ES| <= varpi_1 e_n_max + varpi_2 3pi/2 + varpi_3 dtheta_max + varpi_4 delta_star_max
//   <= 100*32 + 2*4.8 + 2*16 + 5000*1.5 < 10800 (params_in_range bounds varpi); E = ES - A and
//   D = A_sum - P - ES then stay below 11800 < 2^13.6: Q16 raw < 2^29.6.
// - dg <= c |s| |E| may exceed the W48 range for big rates: mul_shift saturates to +-2^63, and the
//   clamp to the bounds (|bound| <= 16) then gives exactly the clamped double result.
// - The lag and the dtheta_F filter keep their state in W48 too, so their rounding (3.6e-15 per
//   step) never accumulates to an output LSB.
#pragma once

#include <cstdint>

#include "firmware/fixed/compile_time.hpp"
#include "firmware/fixed/units.hpp"
#include "hlad/params.hpp"

namespace hlad::steering {

// int64 with 48 fraction bits: weights, gains, SI, A, P, lag and filter states.
inline constexpr int kW48Frac = 48;
inline constexpr double kGainLimit = 16.0;  // |g|, |W_Ath| bound, see the file comment
inline constexpr int kChannels = 3;         // e_N, theta_N, dtheta_F (Eq. 16)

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

}  // namespace detail

struct Params {
  // Eq. 16: SI_i = eta_i * s_i, s_i raw in its format (Q16, Q24, Q24).
  Scaled eta[kChannels];
  int eta_shift[kChannels];  // shift from s_raw * mantissa to W48
  // Learning rates in gain form: alpha_A eta_i^2, alpha_P eta_i^2 (see the file comment).
  Scaled rate_A[kChannels];
  Scaled rate_P[kChannels];
  int rate_shift_A[kChannels];  // from s_raw * E_raw (Fs + 16 bits) * mantissa to W48
  int rate_shift_P[kChannels];
  Scaled alpha_A;   // W_Ath's rate (Eq. 9 with A_th)
  int alpha_shift;  // from A_th(Q28) * E(Q16) * mantissa to W48
  // Initial weights and bounds, gains g = eta_i W in W48 (W_Ath as itself).
  int64_t g_A0[kChannels], g_A_min[kChannels], g_A_max[kChannels];
  int64_t g_P0[kChannels], g_P_min[kChannels], g_P_max[kChannels];
  int64_t w_th0, w_th_min, w_th_max;
  // Eq. 17 (formats from the magnitudes: 1500 needs Q16, 3e-3 needs Q30).
  Q16 varpi_1;      // rad/m
  Q30 varpi_2;      // -
  Q30 varpi_3;      // s
  Q16 varpi_4;      // -
  Q24 tau_N;        // s
  Q24 tau_F;        // s
  Q30 lag_gain;     // 1 - exp(-dt/tau_d), Eq. 22 exact for the 10 ms hold
  Q30 filter_gain;  // 1 - exp(-dt/tau_dtheta_f)
  Q16 inv_dt;       // 1/dt, 1/s
  // Range guards and output limits (firmware/params/hlad.params [steering]).
  Meters e_n_max;
  RadiansPerSecond dtheta_f_max;
  Radians delta_star_max;
  Radians delta_f_max;
  Radians delta_step_max;  // delta_f_rate_max * dt
  MetersPerSecond v_min;
};

constexpr Params make_params(const params::Model& m, const params::Steering& s = params::kSteering,
                             double dt = params::kControl.cycle_time) {
  Params p{};
  const double eta[kChannels] = {m.eta_1, m.eta_2, m.eta_3};
  const int frac[kChannels] = {Meters::kFracBits, Radians::kFracBits, RadiansPerSecond::kFracBits};
  const double wa0[kChannels] = {m.W_A1_0, m.W_A2_0, m.W_A3_0};
  const double wa_lo[kChannels] = {m.W_A1_min, m.W_A2_min, m.W_A3_min};
  const double wa_hi[kChannels] = {m.W_A1_max, m.W_A2_max, m.W_A3_max};
  const double wp0[kChannels] = {m.W_P1_0, m.W_P2_0, m.W_P3_0};
  const double wp_lo[kChannels] = {m.W_P1_min, m.W_P2_min, m.W_P3_min};
  const double wp_hi[kChannels] = {m.W_P1_max, m.W_P2_max, m.W_P3_max};
  for (int i = 0; i < kChannels; ++i) {
    p.eta[i] = detail::make_scaled(eta[i]);
    p.eta_shift[i] = frac[i] + p.eta[i].shift - kW48Frac;
    p.rate_A[i] = detail::make_scaled(m.alpha_A * eta[i] * eta[i]);
    p.rate_P[i] = detail::make_scaled(m.alpha_P * eta[i] * eta[i]);
    p.rate_shift_A[i] = frac[i] + Q16::kFracBits + p.rate_A[i].shift - kW48Frac;
    p.rate_shift_P[i] = frac[i] + Q16::kFracBits + p.rate_P[i].shift - kW48Frac;
    if (p.rate_A[i].mantissa == 0) p.rate_shift_A[i] = 0;
    if (p.rate_P[i].mantissa == 0) p.rate_shift_P[i] = 0;
    p.g_A0[i] = detail::to_w48(eta[i] * wa0[i]);
    p.g_A_min[i] = detail::to_w48(eta[i] * wa_lo[i]);
    p.g_A_max[i] = detail::to_w48(eta[i] * wa_hi[i]);
    p.g_P0[i] = detail::to_w48(eta[i] * wp0[i]);
    p.g_P_min[i] = detail::to_w48(eta[i] * wp_lo[i]);
    p.g_P_max[i] = detail::to_w48(eta[i] * wp_hi[i]);
  }
  p.alpha_A = detail::make_scaled(m.alpha_A);
  p.alpha_shift = p.alpha_A.mantissa == 0 ? 0 : 28 + Q16::kFracBits + p.alpha_A.shift - kW48Frac;
  p.w_th0 = detail::to_w48(m.W_Ath_0);
  p.w_th_min = detail::to_w48(m.W_Ath_min);
  p.w_th_max = detail::to_w48(m.W_Ath_max);
  p.varpi_1 = Q16::from_double(m.varpi_1);
  p.varpi_2 = Q30::from_double(m.varpi_2);
  p.varpi_3 = Q30::from_double(m.varpi_3);
  p.varpi_4 = Q16::from_double(m.varpi_4);
  p.tau_N = Q24::from_double(m.tau_N);
  p.tau_F = Q24::from_double(m.tau_F);
  p.lag_gain = Q30::from_double(1.0 - ct::exp(-dt / m.tau_d));
  p.filter_gain = Q30::from_double(1.0 - ct::exp(-dt / s.tau_dtheta_f));
  p.inv_dt = Q16::from_double(1.0 / dt);
  p.e_n_max = Meters::from_double(s.e_n_max);
  p.dtheta_f_max = RadiansPerSecond::from_double(s.dtheta_f_max);
  p.delta_star_max = Radians::from_double(s.delta_star_max);
  p.delta_f_max = Radians::from_double(s.delta_f_max);
  p.delta_step_max = Radians::from_double(s.delta_f_rate_max * dt);
  p.v_min = MetersPerSecond::from_double(s.v_x_min_preview);
  return p;
}

// The ranges the file comment's proof assumes (integer-only: configure() runs it on the ECU).
constexpr bool params_in_range(const Params& p) {
  constexpr int64_t kLim = int64_t{16} << kW48Frac;                        // kGainLimit
  constexpr int64_t kSiMax = int64_t{79} * (int64_t{1} << kW48Frac) / 10;  // 7.9: Q28 holds A_th
  constexpr int64_t kThetaNMax = int64_t{472} * (int64_t{1} << 24) / 100;  // 3pi/2 < 4.72 rad
  const int64_t s_max[kChannels] = {p.e_n_max.raw(), kThetaNMax, p.dtheta_f_max.raw()};
  bool ok = p.e_n_max.raw() > 0 && p.e_n_max.raw() <= (int64_t{32} << 16) && p.dtheta_f_max.raw() > 0 &&
            p.dtheta_f_max.raw() <= (int64_t{16} << 24) && p.delta_star_max.raw() > 0 &&
            p.delta_star_max.raw() <= (int64_t{3} << 23) && p.delta_f_max.raw() > 0 &&
            p.delta_step_max.raw() > 0 && p.varpi_1.raw() >= 0 && p.varpi_1.raw() <= (int64_t{100} << 16) &&
            p.varpi_2.raw() >= 0 && p.varpi_3.raw() >= 0 && p.varpi_4.raw() >= 0 &&
            p.varpi_4.raw() <= (int64_t{5000} << 16) && p.tau_N.raw() > 0 && p.tau_F.raw() > 0 &&
            p.v_min.raw() > 0 && p.lag_gain.raw() > 0 && p.lag_gain.raw() <= (int64_t{1} << 30) &&
            p.filter_gain.raw() > 0 && p.filter_gain.raw() <= (int64_t{1} << 30) && p.alpha_shift >= 0 &&
            p.alpha_shift <= 95 && p.w_th_min <= p.w_th0 && p.w_th0 <= p.w_th_max && p.w_th_min >= -kLim &&
            p.w_th_max <= kLim;
  for (int i = 0; i < kChannels; ++i) {
    const bool shifts = p.eta_shift[i] >= 0 && p.eta_shift[i] <= 62 && p.rate_shift_A[i] >= 0 &&
                        p.rate_shift_A[i] <= 95 && p.rate_shift_P[i] >= 0 && p.rate_shift_P[i] <= 95;
    // |SI_i| max = mantissa * s_max / 2^eta_shift in W48 (product < 2^31 * 2^29 = 2^60).
    ok = ok && shifts && p.eta[i].mantissa >= 0 &&
         ((p.eta[i].mantissa * s_max[i]) >> (shifts ? p.eta_shift[i] : 0)) <= kSiMax &&
         p.g_A_min[i] <= p.g_A0[i] && p.g_A0[i] <= p.g_A_max[i] && p.g_P_min[i] <= p.g_P0[i] &&
         p.g_P0[i] <= p.g_P_max[i] && p.g_A_min[i] >= -kLim && p.g_A_max[i] <= kLim &&
         p.g_P_min[i] >= -kLim && p.g_P_max[i] <= kLim;
  }
  return ok;
}

inline constexpr Params kHlmA = make_params(params::kHlmA);
inline constexpr Params kHlmB = make_params(params::kHlmB);
static_assert(params_in_range(kHlmA), "HLM-A steering parameters outside the proved ranges");
static_assert(params_in_range(kHlmB), "HLM-B steering parameters outside the proved ranges");

struct Inputs {
  Meters y;             // vehicle lateral position Y (ISO 8855)
  Radians yaw;          // phi (any value; wrapped to +-pi inside)
  MetersPerSecond v_x;  // longitudinal speed
  Meters y_target;      // Y_N: centre of the lane being followed (switched at a lane change)
};

struct Outputs {
  Radians delta_f;            // front wheel angle to the vehicle, limited (|.| <= delta_f_max, rate)
  Radians delta_f_star;       // Eq. 18 (range-guarded), the brain's ideal angle
  Radians delta_lag;          // Eq. 22 before the limits
  Meters e_n;                 // Eq. 13
  Radians theta_n;            // Eq. 14
  Radians theta_f;            // far-point angle (the far point on the lane centre)
  RadiansPerSecond dtheta_f;  // filtered derivative of theta_F (on measurement)
  Q16 es;                     // Eq. 17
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
  Status configure(const Params& p);
  void reset();
  // One 10 ms step (the cycle_time the Params were made for).
  Outputs step(const Inputs& in);

  const Weights& weights() const { return w_; }
  const Params& params() const { return p_; }

 private:
  void preview(const Inputs& in, Outputs* o);
  Radians brain(Outputs* o);
  void learn(const int32_t (&s)[kChannels], int32_t a_th28, Q16 reward, Q16 correction);

  Params p_{};
  Weights w_{};
  int64_t lag_ = 0;     // W48 rad, unlimited lag output
  int64_t dtheta_ = 0;  // W48 rad/s, filter state
  Radians out_{};       // last limited output (rate limiter state)
  bool have_prev_ = false;
  Meters y_prev_{};
  Radians phi_prev_{};
  Meters far_len_prev_{};
};

}  // namespace hlad::steering
