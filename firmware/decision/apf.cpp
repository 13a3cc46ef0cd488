// The APF of a neighbour (Eq. 23-24) and the event trigger (Eq. 25).
#include "firmware/decision/apf.hpp"

#include "firmware/fixed/fixmath.hpp"
#include "firmware/fixed/wide.hpp"

namespace hlad::decision {
namespace {

Q16 clamp01(Q16 k) {
  return clamp(k, Q16::zero(), Q16::one());
}

Q16 shape_q(const ApfShape& s, Meters dx, Meters dy) {
  return apf_q_sq(s, sq_q8(abs_q8(dx)), sq_q8(abs_q8(dy)));
}

// 1 / (2 s^2) in Q30, clamped below 2^31 (s >= 0.5 m gives <= 2^31).
uint32_t inv_2s2_q30(Meters s) {
  const int64_t r = s.raw();
  const int64_t s2 = wide::mul_round_up(r, r, 16);  // Q16
  const int64_t den = 2 * (s2 > 0 ? s2 : 1);
  const int64_t v = ((int64_t{1} << 46) + den / 2) / den;  // once per solve
  return static_cast<uint32_t>(v > 0x7FFFFFFF ? 0x7FFFFFFF : v);
}

// TTC from the longitudinal gap and the closing speed, without a division when capped.
Seconds ttc_of(const Params& p, Meters gap, MetersPerSecond closing) {
  if (closing <= MetersPerSecond::zero() || gap >= p.ttc_max * closing) {
    return p.ttc_max;
  }
  return gap / closing;
}

// Eq. 25 with q^a from the Q8 squares; the field (and the TTC) only in the uncertain band.
bool fires_sq(const Params& p, const ApfShape& s, uint32_t dx2_q8, uint32_t dy2_q8, Meters gap,
              MetersPerSecond closing) {
  const Q16 qa = apf_power(apf_q_sq(s, dx2_q8, dy2_q8), p.apf_a);
  if (qa >= p.apf_log_cut + s.kappa + kApfLogMargin) {
    return false;
  }
  if (qa + kApfLogMargin < p.apf_log_sure + s.kappa) {
    return true;
  }
  return apf_fires_band(p, s, qa, gap, closing);  // Eq. 25
}

}  // namespace

ApfShape apf_shape(const Params& p, const VehicleObs& nv) {
  const Q16 kappa = clamp01(nv.kappa);
  const Q16 ek = fx::exp<Q16>(kappa);
  ApfShape s{};
  s.inv_2sx2_q30 = inv_2s2_q30(p.apf_b_x * ek * length_of(p, nv));  // sigma_x = b_x e^kappa L (Eq. 23)
  s.inv_2sy2_q30 = inv_2s2_q30(p.apf_b_y * width_of(p, nv));        // sigma_y = b_y W (Eq. 23)
  s.lam_num = p.apf_lambda0 * ek;                                   // lambda0 e^kappa (Eq. 24)
  s.kappa = kappa;
  return s;
}

Seconds apf_ttc(const Params& p, Meters x_host, MetersPerSecond v_host, Meters x_nv, MetersPerSecond v_nv) {
  const bool nv_behind = x_nv <= x_host;
  const MetersPerSecond closing = nv_behind ? v_nv - v_host : v_host - v_nv;
  return ttc_of(p, abs(x_nv - x_host), closing);
}

Q16 apf_field(const Params& p, const ApfShape& s, Meters dx, Meters dy, Seconds ttc) {
  const Q16 qa = apf_power(shape_q(s, dx, dy), p.apf_a);
  const UnitInterval e = fx::exp<UnitInterval>(-qa);
  const Seconds t = ttc + p.apf_eps;
  const Q16 lambda = s.lam_num / (t * t);  // Eq. 24
  return mul<Q16>(lambda, e);              // Eq. 23
}

bool apf_fires_band(const Params& p, const ApfShape& s, Q16 qa, Meters gap, MetersPerSecond closing) {
  const UnitInterval e = fx::exp<UnitInterval>(-qa);
  const int64_t le = wide::mul_round_up(s.lam_num.raw(), e.raw(), 30);  // Q16
  if (closing <= MetersPerSecond::zero() || gap >= p.ttc_max * closing) {
    return le > p.apf_cap_rhs.raw();  // TTC = TTC_max: Y_sf (TTC_max + eps)^2 precomputed
  }
  const int64_t c = closing.raw();
  const int64_t c2 = wide::mul_round_up(c, c, 16);  // Q16
  const int64_t g = gap.raw() + wide::mul_round_up(p.apf_eps.raw(), c, 16);
  const int64_t g2 = wide::mul_round_up(g, g, 16);  // Q16
  return wide::mul_round_up(le, c2, 16) > wide::mul_round_up(g2, p.apf_y_sf.raw(), 16);
}

bool apf_fires(const Params& p, const ApfShape& s, Meters dx, Meters dy, Meters gap,
               MetersPerSecond closing) {
  return fires_sq(p, s, sq_q8(abs_q8(dx)), sq_q8(abs_q8(dy)), gap, closing);
}

Q16 apf_risk(const Params& p, const VehicleObs& host, const VehicleObs& nv) {
  if (!nv.valid) {
    return Q16::zero();
  }
  const ApfShape s = apf_shape(p, nv);
  return apf_field(p, s, host.x - nv.x, host.y - nv.y, apf_ttc(p, host.x, host.v_x, nv.x, nv.v_x));
}

}  // namespace hlad::decision
