#include "firmware/steering/steering.hpp"

#include "firmware/fixed/fixmath.hpp"
#include "firmware/fixed/wide.hpp"

namespace hlad::steering {
namespace {

using wide::mul_shift;

constexpr int64_t kQ24ToW48 = int64_t{1}
                              << (kW48Frac - 24);  // exact widening (multiply: no shift of negatives)
// Fraction bits of the stimuli s = [e_N, theta_N, dtheta_F] (Eq. 16).
constexpr int kFrac[kChannels] = {Meters::kFracBits, Radians::kFracBits, RadiansPerSecond::kFracBits};

// x * mantissa / 2^shift for a 32-bit raw x, into W48 (product < 2^60, see params_in_range).
int64_t scale32(int32_t x, const Scaled& c, int shift) {
  return fixed_detail::shift_right_round(static_cast<int64_t>(x) * c.mantissa, shift);
}

// W48 -> Q16 / Q24 / Q28, rounded and saturated.
Q16 w48_to_q16(int64_t v) {
  return Q16::from_wide_raw(fixed_detail::shift_right_round(v, kW48Frac - 16));
}
Q24 w48_to_q24(int64_t v) {
  return Q24::from_wide_raw(fixed_detail::shift_right_round(v, kW48Frac - 24));
}
int32_t w48_to_q28(int64_t v) {
  return fixed_detail::saturate<int32_t>(fixed_detail::shift_right_round(v, kW48Frac - 28));
}

}  // namespace

Status LateralController::configure(const Params& p) {
  if (!params_in_range(p)) {
    return Status::kInvalidParams;
  }
  p_ = p;
  reset();
  return Status::kOk;
}

void LateralController::reset() {
  for (int i = 0; i < kChannels; ++i) {
    w_.g_A[i] = p_.g_A0[i];
    w_.g_P[i] = p_.g_P0[i];
  }
  w_.w_th = p_.w_th0;
  lag_ = 0;
  dtheta_ = 0;
  out_ = Radians::zero();
  have_prev_ = false;
  y_prev_ = Meters::zero();
  phi_prev_ = Radians::zero();
  far_len_prev_ = Meters::zero();
}

Outputs LateralController::step(const Inputs& in) {
  Outputs o{};
  preview(in, &o);
  o.delta_f_star = brain(&o);

  // Neuromuscular lag (Eq. 22), exact for the held input.
  const int64_t star48 = static_cast<int64_t>(o.delta_f_star.raw()) * kQ24ToW48;
  lag_ += mul_shift(star48 - lag_, p_.lag_gain.raw(), 30);
  o.delta_lag = w48_to_q24(lag_);

  // Output limits: magnitude, then rate; the lag state is not touched (no wind-up).
  const Radians magnitude_limited = clamp(o.delta_lag, -p_.delta_f_max, p_.delta_f_max);
  const Radians out = clamp(magnitude_limited, out_ - p_.delta_step_max, out_ + p_.delta_step_max);
  o.limited = out != o.delta_lag;
  out_ = out;
  o.delta_f = out;
  return o;
}

// The two-point preview: e_N (Eq. 13), theta_N (Eq. 14), theta_F and its filtered derivative.
void LateralController::preview(const Inputs& in, Outputs* o) {
  const Radians phi = fx::wrap_pi(in.yaw);
  const MetersPerSecond v = max(in.v_x, p_.v_min);
  const Meters dy = in.y_target - in.y;
  const Meters near_len = mul<Meters>(p_.tau_N, v);                          // tau_N v_x
  const Meters far_len = mul<Meters>(p_.tau_F, v);                           // tau_F v_x
  o->e_n = clamp(dy - mul<Meters>(near_len, phi), -p_.e_n_max, p_.e_n_max);  // Eq. 13
  o->theta_n = fx::atan2(dy, near_len) - phi;                                // Eq. 14
  const Radians far_now = fx::atan2(dy, far_len);
  o->theta_f = far_now - phi;  // the far point on the centre line
  if (have_prev_) {
    // On measurement: the previous far angle with today's Y_N (no kick at a Y_N switch).
    const Radians far_prev = fx::atan2(in.y_target - y_prev_, far_len_prev_);
    const Radians change = (far_now - far_prev) - fx::wrap_pi(phi - phi_prev_);
    const RadiansPerSecond raw =
        clamp(mul<RadiansPerSecond>(change, p_.inv_dt), -p_.dtheta_f_max, p_.dtheta_f_max);
    const int64_t raw48 = static_cast<int64_t>(raw.raw()) * kQ24ToW48;
    dtheta_ += mul_shift(raw48 - dtheta_, p_.filter_gain.raw(), 30);  // ZOH low-pass
  }
  have_prev_ = true;
  y_prev_ = in.y;
  phi_prev_ = phi;
  far_len_prev_ = far_len;
  o->dtheta_f = w48_to_q24(dtheta_);
}

// The BELCM (Algorithm 1): ES (Eq. 17) against the old weights' amygdala and prefrontal outputs,
// the learning step, then delta_f* = A - P with the new weights (Eq. 18), range-guarded.
Radians LateralController::brain(Outputs* o) {
  // Stimuli s (raw, with their fraction bits) and SI = eta s in W48 (Eq. 16).
  const int32_t s[kChannels] = {o->e_n.raw(), o->theta_n.raw(), o->dtheta_f.raw()};
  int64_t si[kChannels];
  for (int i = 0; i < kChannels; ++i) {
    si[i] = scale32(s[i], p_.eta[i], p_.eta_shift[i]);
  }
  const int64_t a_th =
      si[0] > si[1] ? (si[0] > si[2] ? si[0] : si[2]) : (si[1] > si[2] ? si[1] : si[2]);  // Eq. 5
  const int32_t a_th28 = w48_to_q28(a_th);

  // Amygdala and prefrontal outputs of the old weights (Eq. 7-8, 10-11).
  int64_t a_sum = 0;
  int64_t pfc = 0;
  for (int i = 0; i < kChannels; ++i) {
    a_sum += mul_shift(w_.g_A[i], s[i], kFrac[i]);
    pfc += mul_shift(w_.g_P[i], s[i], kFrac[i]);
  }
  const int64_t amyg = a_sum + mul_shift(w_.w_th, a_th28, 28);  // A with W_Ath

  // ES (Eq. 17) with the previous, unlimited lag output.
  o->es = mul<Q16>(p_.varpi_1, o->e_n) + mul<Q16>(p_.varpi_2, o->theta_n) +
          mul<Q16>(p_.varpi_3, o->dtheta_f) + mul<Q16>(p_.varpi_4, w48_to_q24(lag_));
  learn(s, a_th28, max(o->es - w48_to_q16(amyg), Q16::zero()), w48_to_q16(a_sum - pfc) - o->es);

  int64_t star = mul_shift(w_.w_th, a_th28, 28);
  for (int i = 0; i < kChannels; ++i) {
    star += mul_shift(w_.g_A[i] - w_.g_P[i], s[i], kFrac[i]);
  }
  return clamp(w48_to_q24(star), -p_.delta_star_max, p_.delta_star_max);
}

// Learning (Eq. 9 and 12) in gain form, then the bounds: reward = max(0, ES - A) drives the
// amygdala weights, correction = A - P - ES the prefrontal ones.
void LateralController::learn(const int32_t (&s)[kChannels], int32_t a_th28, Q16 reward, Q16 correction) {
  for (int i = 0; i < kChannels; ++i) {
    const int64_t sr = static_cast<int64_t>(s[i]) * reward.raw();  // < 2^58, exact
    const int64_t sc = static_cast<int64_t>(s[i]) * correction.raw();
    w_.g_A[i] =
        wide::clamp(wide::add_sat(w_.g_A[i], mul_shift(sr, p_.rate_A[i].mantissa, p_.rate_shift_A[i])),
                    p_.g_A_min[i], p_.g_A_max[i]);
    w_.g_P[i] =
        wide::clamp(wide::add_sat(w_.g_P[i], mul_shift(sc, p_.rate_P[i].mantissa, p_.rate_shift_P[i])),
                    p_.g_P_min[i], p_.g_P_max[i]);
  }
  const int64_t thr = static_cast<int64_t>(a_th28) * reward.raw();
  w_.w_th = wide::clamp(wide::add_sat(w_.w_th, mul_shift(thr, p_.alpha_A.mantissa, p_.alpha_shift)),
                        p_.w_th_min, p_.w_th_max);
}

}  // namespace hlad::steering
