// The artificial potential field of a neighbour (Eq. 23-24) and its event trigger (Eq. 25)
// (docs/model.md, "Collision risk and trigger").
#pragma once

#include <cstdint>

#include "firmware/decision/gap_math.hpp"
#include "firmware/decision/params.hpp"
#include "firmware/decision/vehicle_obs.hpp"
#include "firmware/fixed/wide.hpp"

namespace hlad::decision {

// The field's shape for one neighbour (per solve: depends on the NV's kappa and size).
struct ApfShape {
  uint32_t inv_2sx2_q30;  // 1/(2 sigma_x^2), 1/m^2 (sigma >= 0.5 m)
  uint32_t inv_2sy2_q30;  // 1/(2 sigma_y^2), 1/m^2
  Q16 lam_num;            // lambda0 * e^kappa, s^2
  Q16 kappa;
};
// Once per solve (GameSolver::start): built for size.
[[gnu::cold]] ApfShape apf_shape(const Params& p, const VehicleObs& nv);
// TTC: longitudinal centre gap / closing speed when closing, else capped at ttc_max.
Seconds apf_ttc(const Params& p, Meters x_host, MetersPerSecond v_host, Meters x_nv, MetersPerSecond v_nv);
// The field of the NV at the host's position (Eq. 23), Q16.
Q16 apf_field(const Params& p, const ApfShape& s, Meters dx, Meters dy, Seconds ttc);
// Eq. 25: field > Y_sf, with the TTC from the longitudinal gap and the closing speed computed
// only where the answer depends on it. Same arithmetic as apf_field where it is not certain.
bool apf_fires(const Params& p, const ApfShape& s, Meters dx, Meters dy, Meters gap, MetersPerSecond closing);
// Convenience: field of nv at the host (both states).
Q16 apf_risk(const Params& p, const VehicleObs& host, const VehicleObs& nv);

// ---- the kernels of Eq. 23 and 25, shared with the game's pair loop ----
inline constexpr Q16 kApfQMax = Q16::from_double(16.0);  // q beyond: exp(-q^a) is 0 in Q30
// ln(field / Y_sf) = ln(lambda0/Y_sf) + kappa - 2 ln(TTC + eps) - q^a is certain outside the
// band [apf_log_sure + kappa, apf_log_cut + kappa) of q^a; this margin keeps the fast paths exact.
inline constexpr Q16 kApfLogMargin = Q16::from_raw(256);  // 0.004

// q^a for 0 <= q <= kApfQMax (Q16) and a in 1..4: half-up rounding; the power is kept in int32
// (clamped below 2^31), so each product is one SMULL (<= 2^31 * 2^20).
inline Q16 apf_power(Q16 q, int a) {
  int32_t r = q.raw();
  for (int i = 1; i < a && i < 4; ++i) {  // bounded: a <= 4
    const int64_t p = (static_cast<int64_t>(r) * q.raw() + (int64_t{1} << 15)) >> 16;
    r = p > 0x7FFFFFFF ? 0x7FFFFFFF : static_cast<int32_t>(p);
  }
  return Q16::from_raw(r);
}

// q of Eq. 23 from the Q8 squares of the offsets.
inline Q16 apf_q_sq(const ApfShape& s, uint32_t dx2_q8, uint32_t dy2_q8) {
  const uint64_t q =
      static_cast<uint64_t>(dx2_q8) * s.inv_2sx2_q30 + static_cast<uint64_t>(dy2_q8) * s.inv_2sy2_q30;  // Q38
  const uint64_t q16 = (q + (uint64_t{1} << 21)) >> 22;
  return q16 >= static_cast<uint64_t>(kApfQMax.raw()) ? kApfQMax : Q16::from_raw(static_cast<int32_t>(q16));
}

// Eq. 25 for a given q^a without a division (the M4 has no 64-bit divide): with TTC = gap/closing,
// lambda0 e^kappa e^-q^a / (TTC + eps)^2 > Y_sf  <=>  L c^2 > Y_sf (gap + eps c)^2, L = lambda0 e^kappa
// e^-q^a.
bool apf_fires_band(const Params& p, const ApfShape& s, Q16 qa, Meters gap, MetersPerSecond closing);

}  // namespace hlad::decision
