#include "firmware/vehicle/vehicle_model.hpp"

#include "firmware/fixed/div_words.hpp"
#include "firmware/fixed/fixmath.hpp"
#include "firmware/fixed/mul_smlal.hpp"

namespace hlad::vehicle {
namespace {

// tan(beta) = b_r / (b_f + b_r) * tan(delta_f)  (Eq. 3); beta itself is never needed because
// cos(phi + beta) / cos(beta) = cos(phi) - sin(phi) tan(beta) and
// sin(phi + beta) / cos(beta) = sin(phi) + cos(phi) tan(beta)  (Eq. 2 and 4, rewritten).
// Computed as share * sin / cos in Q30/Q24: fx::tan's Q16 result would cost 1e-4 relative.
// delta_f = 0 (the NV's and the leaders' straight runs) gives sin = 0 and so exactly 0.
Q24 tan_beta(Q30 rear_share, Radians delta_f) {
  if (delta_f == Radians::zero()) {
    return Q24::zero();
  }
  const fx::SinCos sc = fx::sincos(delta_f);
  const Q30 num = mul<Q30>(rear_share, sc.sin);
  const uint32_t num_mag =
      num.raw() < 0 ? 0U - static_cast<uint32_t>(num.raw()) : static_cast<uint32_t>(num.raw());
  if (sc.cos.raw() <= 0 || num_mag > static_cast<uint32_t>(sc.cos.raw())) {
    return div<Q24>(num, sc.cos);  // |tan(beta)| > 1: beyond every steer the supervisor lets through
  }
  // |num| <= cos: div<>'s quotient in 32-bit words (the same rounding, ties away from zero).
  const uint32_t q = fx::kernel::div_unit_words<24>(num_mag, static_cast<uint32_t>(sc.cos.raw()));
  return Q24::from_raw(num.raw() < 0 ? -static_cast<int32_t>(q) : static_cast<int32_t>(q));
}

// The rates at speed v_x and yaw sin/cos sc (Eq. 2; d v_x / dt = a_x) in the Fixed arithmetic:
// beyond the range of rates() below, built for size.
[[gnu::cold]] [[gnu::noinline]] Rates rates_wide(const Params& p, MetersPerSecond v_x, const fx::SinCos& sc,
                                                 Q24 tb) {
  if (tb == Q24::zero()) {
    return Rates{RadiansPerSecond::zero(), mul<MetersPerSecond>(v_x, fixed_cast<Q24>(sc.cos)),
                 mul<MetersPerSecond>(v_x, fixed_cast<Q24>(sc.sin))};
  }
  const Q24 along_x = fixed_cast<Q24>(sc.cos) - mul<Q24>(sc.sin, tb);
  const Q24 along_y = fixed_cast<Q24>(sc.sin) + mul<Q24>(sc.cos, tb);
  return Rates{div<RadiansPerSecond>(mul<Q24>(v_x, tb), p.b_r), mul<MetersPerSecond>(v_x, along_x),
               mul<MetersPerSecond>(v_x, along_y)};
}

// The rates at speed v_x and yaw sin/cos sc (Eq. 2; d v_x / dt = a_x). Not forced inline: twice
// inlined it saves 1.9k instructions per solve for 1.9 KB of flash.
// Within 0 <= v_x < 64 m/s and |tan(beta)| < 1 (every steer the supervisor lets through) each
// result below fits int32 (v tb < 2^30 in Q24; |cos -+ sin tb| < 2, and v times it < 2^23 in Q16),
// so the 32-bit products give rates_wide's results bit for bit; with 0.5 m <= b_r < 256 m the yaw
// rate's quotient (below 2^31) is div<>'s from 32-bit divisions.
inline Rates rates(const Params& p, MetersPerSecond v_x, const fx::SinCos& sc, Q24 tb) {
  const uint32_t tb_raw = static_cast<uint32_t>(tb.raw());
  const uint32_t b_r = static_cast<uint32_t>(p.b_r.raw());
  if (static_cast<uint32_t>(v_x.raw()) >= (1U << 22) || (tb.raw() < 0 ? 0U - tb_raw : tb_raw) >= (1U << 24) ||
      b_r - (1U << 15) >= (1U << 24) - (1U << 15)) {
    return rates_wide(p, v_x, sc, tb);
  }
  const int32_t v = v_x.raw();
  const int32_t c24 =
      (sc.cos.raw() + 32 - (sc.cos.raw() < 0 ? 1 : 0)) >> 6;  // fixed_cast<Q24>, |cos| <= 2^30
  const int32_t s24 = (sc.sin.raw() + 32 - (sc.sin.raw() < 0 ? 1 : 0)) >> 6;
  if (tb == Q24::zero()) {  // a straight run: the terms in tan(beta) are exactly 0
    return Rates{RadiansPerSecond::zero(), MetersPerSecond::from_raw(fx::mul_smlal<24>(v, c24)),
                 MetersPerSecond::from_raw(fx::mul_smlal<24>(v, s24))};
  }
  const int32_t along_x = c24 - fx::mul_smlal<30>(sc.sin.raw(), tb.raw());
  const int32_t along_y = s24 + fx::mul_smlal<30>(sc.cos.raw(), tb.raw());
  const int32_t vtb = fx::mul_smlal<16>(v, tb.raw());  // Q24, |v tb| < 2^30
  const uint32_t r_mag = fx::kernel::div_shift16_words(
      vtb < 0 ? 0U - static_cast<uint32_t>(vtb) : static_cast<uint32_t>(vtb), b_r);
  return Rates{RadiansPerSecond::from_raw(vtb < 0 ? -static_cast<int32_t>(r_mag)
                                                  : static_cast<int32_t>(r_mag)),  // Eq. 2, row 2
               MetersPerSecond::from_raw(fx::mul_smlal<24>(v, along_x)),           // Eq. 2, row 3
               MetersPerSecond::from_raw(fx::mul_smlal<24>(v, along_y))};          // Eq. 2, row 4
}

MetersPerSecond clamp_speed(const Params& p, MetersPerSecond v) {
  return clamp(v, MetersPerSecond::zero(), p.v_x_max);
}

}  // namespace

RadiansPerSecond Model::yaw_rate(const State& s, const Control& u) const {
  return div<RadiansPerSecond>(mul<Q24>(s.v_x, tan_beta(rear_share_, u.delta_f)), params_.b_r);
}

// Heun: the predictor's speed and yaw (its positions do not enter the second rates), then the
// trapezoid of the two rates.
StepStart Model::start(const State& s, Radians delta_f, Period dt, const fx::SinCos& sc1) const {
  const Q24 tb = tan_beta(rear_share_, delta_f);
  const Rates k1 = rates(params_, s.v_x, sc1, tb);
  if (tb == Q24::zero()) {  // a straight run: k1.dyaw = 0, the yaw and its sin and cos stay
    return StepStart{tb, k1, s.yaw, sc1};
  }
  const Radians yaw_pred = s.yaw + mul<Radians>(k1.dyaw, dt);
  // Straight runs (delta_f = 0: the NV, the leaders) keep the yaw, so its sin and cos too.
  return StepStart{tb, k1, yaw_pred, yaw_pred == s.yaw ? sc1 : fx::sincos(yaw_pred)};
}

State Model::finish(const State& s, const StepStart& st, MetersPerSecond2 a_x, Period dt) const {
  const MetersPerSecond v_pred = clamp_speed(params_, s.v_x + mul<MetersPerSecond>(a_x, dt));
  const Rates k2 = rates(params_, v_pred, st.sc_pred, st.tan_beta);
  const Period half_dt = dt.div_int(2);
  if (st.tan_beta == Q24::zero()) {  // a straight run: both yaw rates are 0
    return State{v_pred, s.yaw, s.x + mul<Meters>(st.k1.dx + k2.dx, half_dt),
                 s.y + mul<Meters>(st.k1.dy + k2.dy, half_dt)};
  }
  // The speed is integrated with the clamp, so the trapezoid of positions uses the clamped speeds.
  return State{v_pred, s.yaw + mul<Radians>(st.k1.dyaw + k2.dyaw, half_dt),
               s.x + mul<Meters>(st.k1.dx + k2.dx, half_dt), s.y + mul<Meters>(st.k1.dy + k2.dy, half_dt)};
}

int Model::predict(const State& s, const Control& u, Period dt, int steps, State* out) const {
  const int n = steps < 0 ? 0 : (steps > kMaxPredictionSteps ? kMaxPredictionSteps : steps);
  State current = s;
  for (int i = 0; i < n; ++i) {  // bounded by kMaxPredictionSteps
    current = step(current, u, dt);
    out[i] = current;
  }
  return n;
}

namespace {

// One axis of a straight run's Heun step: the second rate at the predictor's speed and the
// trapezoid (out of line: the run's two axes share the code).
[[gnu::noinline]] MetersPerSecond speed_along(MetersPerSecond v, Q24 direction) {
  return mul<MetersPerSecond>(v, direction);  // Eq. 2 at tan(beta) = 0
}

[[gnu::noinline]] Meters straight_axis(Meters p, MetersPerSecond* rate, MetersPerSecond v_pred, Q24 direction,
                                       Period half_dt) {
  const MetersPerSecond k2 = speed_along(v_pred, direction);
  const Meters next = p + mul<Meters>(*rate + k2, half_dt);
  *rate = k2;
  return next;
}

}  // namespace

int Model::predict_straight(const State& s, MetersPerSecond2 a_x, Period dt, const fx::SinCos& sc_yaw,
                            int steps, State* out) const {
  const int n = steps < 0 ? 0 : (steps > kMaxPredictionSteps ? kMaxPredictionSteps : steps);
  const Q24 cos_yaw = fixed_cast<Q24>(sc_yaw.cos);
  const Q24 sin_yaw = fixed_cast<Q24>(sc_yaw.sin);
  const MetersPerSecond dv = mul<MetersPerSecond>(a_x, dt);  // the predictor's speed change (Heun)
  const Period half_dt = dt.div_int(2);
  State current = s;
  MetersPerSecond dx = speed_along(current.v_x, cos_yaw);
  MetersPerSecond dy = speed_along(current.v_x, sin_yaw);
  for (int i = 0; i < n; ++i) {  // bounded by kMaxPredictionSteps
    const MetersPerSecond v_pred = clamp_speed(params_, current.v_x + dv);
    current = State{v_pred, current.yaw, straight_axis(current.x, &dx, v_pred, cos_yaw, half_dt),
                    straight_axis(current.y, &dy, v_pred, sin_yaw, half_dt)};
    out[i] = current;
  }
  return n;
}

}  // namespace hlad::vehicle
