#include "firmware/steering/steering.hpp"

#include "firmware/fixed/fixmath.hpp"
#include "firmware/fixed/wide.hpp"

namespace hlad::steering {
namespace {

constexpr Q16 kKappaMaxPerKm = Q16::from_double(16.384);     // 1/km, the DBC's LANE_CURVATURE range
constexpr Meters kInnerEdgeMax = Meters::from_double(10.0);  // m, two of the widest lanes
constexpr int16_t kKappaRateMax = 1024;                      // 1/km^2, the DBC's LANE_CURV_RATE range

// The preview's angles: atan2 of two raws of one 32-bit format, by the octant-reduced polynomial
// (|error| <= 4e-8 rad with the Q24 rounding, fixmath.hpp).
Radians atan2_of(int32_t y, int32_t x) {
  return Radians::from_raw(fx::kernel::atan2_oct_q24(y, x));
}

// atan(len kappa) for a length (Q16 m, <= 46 m) and a curvature (Q16 1/km, <= 16.4): |.| <= 0.76.
Radians atan_len_kappa(Meters len, Q16 kappa_per_km) {
  if (kappa_per_km == Q16::zero()) {
    return Radians::zero();  // atan(0), exactly what the division and atan below give
  }
  const int64_t lk_q32 = int64_t{len.raw()} * kappa_per_km.raw();                 // Q32 m/km
  return atan2_of(static_cast<int32_t>((lk_q32 / 1000) >> 8), int32_t{1} << 24);  // Q24 / 1
}

// The curvature that places the centre line's point len ahead on the lane's clothoid, kappa + c3 len
// / 3 (1/km, Q16), within the DBC's curvature range: that point lies kappa len^2 / 2 + c3 len^3 / 6
// off the lane's tangent, so it is seen at atan((kappa + c3 len / 3) len / 2) from it.
Q16 clothoid_kappa(Q16 kappa_per_km, int16_t rate_per_km2, Meters len) {
  int64_t k = kappa_per_km.raw();
  if (rate_per_km2 != 0) {  // c3 len in Q16 1/km, a third of it; a circle or a straight skips the divisions
    k += (int64_t{rate_per_km2} * len.raw()) / 1000 / 3;
  }
  return Q16::from_raw(
      static_cast<int32_t>(wide::clamp(k, -int64_t{kKappaMaxPerKm.raw()}, int64_t{kKappaMaxPerKm.raw()})));
}

// The tangent point on the inner edge, seen from a CG at distance edge inside it on a curve of
// radius R = 1 / |kappa| (Eq. 15): theta = arccos((R - edge) / R) = atan2(sqrt(e (2 - e)), 1 - e)
// with e = edge |kappa|, towards the inside of the curve. kappa = 0 or edge <= 0: 0.
Radians tangent_angle(Q16 kappa_per_km, Meters edge) {
  if (kappa_per_km == Q16::zero() || edge <= Meters::zero()) {
    return Radians::zero();
  }
  const int64_t k = kappa_per_km.raw() < 0 ? -int64_t{kappa_per_km.raw()} : int64_t{kappa_per_km.raw()};
  const int64_t e_q30 = ((int64_t{edge.raw()} * k) >> 2) / 1000;  // Q16 x Q16 = Q32, 1/km -> 1/m
  const int64_t one = int64_t{1} << 30;
  if (e_q30 >= one) {
    return kappa_per_km > Q16::zero() ? fx::kHalfPi : -fx::kHalfPi;  // beyond the centre: abeam
  }
  const uint32_t sin_q30 = fx::kernel::isqrt64(static_cast<uint64_t>(e_q30 * (2 * one - e_q30)));
  // Both operands in (0, 2^30]: the 32-bit atan2.
  const Radians t = atan2_of(static_cast<int32_t>(sin_q30), static_cast<int32_t>(one - e_q30));
  return kappa_per_km > Q16::zero() ? t : -t;
}

using wide::mul_shift;
// The filters' products and W_Ath A_th: every one is below 2^62 in W48 (the file comment's bounds:
// states within their clamps times gains <= 1, W_Ath A_th below 2^14 rad), so the 32 x 32 -> 64
// form gives mul_shift's result. Each shift here is a constant:
// one copy per shift with mul_shift_le32 inlined (flatten), whose shifts and masks then fold,
// instead of one out-of-line copy shifting by a register.
template <int S>
[[gnu::flatten]] int64_t mul_shift_le32(int64_t a, int32_t b) {
  return wide::mul_shift_le32(a, b, S);
}
// shift_right_round by a constant, the same way.
template <int S>
[[gnu::flatten]] int64_t shift_round(int64_t v) {
  return fixed_detail::shift_right_round(v, S);
}

constexpr int64_t kQ24ToW48 = int64_t{1}
                              << (kW48Frac - 24);  // exact widening (multiply: no shift of negatives)
// Fraction bits of the stimuli s = [e_N, theta_N, dtheta_F] (Eq. 16).
constexpr int kFrac[kChannels] = {Meters::kFracBits, Radians::kFracBits, RadiansPerSecond::kFracBits};
// The products take every stimulus in Q24: e_N (Q16, |.| <= e_n_max <= 32 m, params_in_range)
// times 2^8 is exact and below 2^29, and g s / 2^16 = g (2^8 s) / 2^24 is the same rational.
constexpr int kStimFrac = 24;
static_assert(kFrac[0] + 8 == kStimFrac && kFrac[1] == kStimFrac && kFrac[2] == kStimFrac,
              "stimuli in Q24: e_N widened by 2^8, the angles as they are");
int32_t stim24(int32_t s, int i) {
  return i == 0 ? s * 256 : s;
}

// The brain's sums of W48 gains times Q24 stimuli (|g| < 2^62 in W48, |s| < 2^30, at most four
// terms, every sum below 2^62: the file comment's bounds), each rounded once.
using Dot24 = wide::Dot<24>;
// sum_i w_i s_i over the three channels plus w3 s3 (0 x 0 where there is none), one exact Dot24
// rounded once: one copy, its products inline (the five sums of a step call it).
[[gnu::flatten, gnu::noinline]] int64_t dot24(const int64_t (&w)[kChannels], const int32_t (&s)[kChannels],
                                              int64_t w3 = 0, int32_t s3 = 0) {
  Dot24 d;
  d.add(w3, s3);
  for (int i = 0; i < kChannels; ++i) {
    d.add(w[i], s[i]);
  }
  return d.result();
}

constexpr int64_t kSiNormMax = int64_t{8} << 24;  // |SI| in the normaliser, Q24 (file comment)
constexpr Radians kThetaNMax =
    Radians::from_raw(static_cast<int32_t>(int64_t{472} * (int64_t{1} << 24) / 100));  // 3pi/2 < 4.72

// x * mantissa / 2^shift for a 32-bit raw x, into W48 (product < 2^60.3; a negative shift, at
// least -8, multiplies: the result is |SI| <= 512 in W48, see params_in_range). Rounded by the add
// and shift (shift <= 62: v + 2^(shift-1) fits).
int64_t scale32(int32_t x, const Scaled& c, int shift) {
  const int64_t v = static_cast<int64_t>(x) * c.mantissa;
  if (shift <= 0) {
    return v * (int64_t{1} << -shift);
  }
  return fixed_detail::add_shift_round(v, shift);
}

// W48 -> Q16 / Q24 / Q28, rounded (ties away, by the add and shift: v + 2^31 fits, every value
// passed is below 2^62, the file comment's bounds: ES, the trim, the lag, the filters, SI, A_th)
// and saturated.
Q16 w48_to_q16(int64_t v) {
  return Q16::from_wide_raw(fixed_detail::add_shift_round(v, kW48Frac - 16));
}
Q24 w48_to_q24(int64_t v) {
  return Q24::from_wide_raw(fixed_detail::add_shift_round(v, kW48Frac - 24));
}
int64_t w48_to_q24_wide(int64_t v) {  // unsaturated: the slip's state (<= 1000 m/s, 2^58)
  return fixed_detail::add_shift_round(v, kW48Frac - 24);
}
int32_t w48_to_q28(int64_t v) {
  return fixed_detail::saturate<int32_t>(fixed_detail::add_shift_round(v, kW48Frac - 28));
}

// The crab slip / v_x in Q24 (slip Q24 m/s, |slip| <= crab_max v_x <= v_x / 2): num <= den, so one
// 32-bit long division (div_unit_q30) for v_x below 256 m/s (den = v 2^8 fits a word), then to Q24
// by an add and shift (|error| <= 0.51 LSB); beyond, the 64-bit division.
Radians crab_angle(int64_t slip24, MetersPerSecond v) {
  const uint64_t mag = static_cast<uint64_t>(slip24 < 0 ? -slip24 : slip24);
  const uint32_t v_raw = static_cast<uint32_t>(v.raw());  // > 0: v >= v_min
  if (v_raw >= (1U << 24) || mag > (uint64_t{v_raw} << 8)) {
    return Radians::from_wide_raw(fixed_detail::divide_round(slip24 * 65536, v.raw()));
  }
  const uint32_t t30 = fx::kernel::div_unit_q30(static_cast<uint32_t>(mag), v_raw << 8);  // <= 2^30
  const int32_t c = static_cast<int32_t>((t30 + 32U) >> 6);
  return Radians::from_raw(slip24 < 0 ? -c : c);
}

// v projected onto [lo, hi]; *moved is set when that changed it.
int64_t project(int64_t v, int64_t lo, int64_t hi, bool* moved) {
  const int64_t r = wide::clamp(v, lo, hi);
  *moved = *moved || r != v;
  return r;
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
  lag24_ = Radians::zero();
  dtheta_ = 0;
  slip_ = 0;
  out_ = Radians::zero();
  have_prev_ = false;
  y_prev_ = Meters::zero();
  phi_prev_ = Radians::zero();
  far_len_prev_ = Meters::zero();
  tangent_prev_ = Radians::zero();
  far_now_prev_ = Radians::zero();
  target_prev_ = Meters::zero();
  edge_prev_ = Meters::zero();
  kappa_prev_ = Q16::zero();
  kappa_rate_prev_ = 0;
  still_ = 0;
}

Outputs LateralController::step(const Inputs& raw_in) {
  // The curve inputs inside the ranges the fixed-point terms are proved for (the DBC's curvature,
  // a CG at most a wide lane from the inner edge): out-of-range values act as the bound.
  Inputs in = raw_in;
  in.kappa_per_km = clamp(in.kappa_per_km, -kKappaMaxPerKm, kKappaMaxPerKm);
  in.inner_edge = clamp(in.inner_edge, Meters::zero(), kInnerEdgeMax);
  in.kappa_rate_per_km2 = in.kappa_rate_per_km2 < -kKappaRateMax  ? static_cast<int16_t>(-kKappaRateMax)
                          : in.kappa_rate_per_km2 > kKappaRateMax ? kKappaRateMax
                                                                  : in.kappa_rate_per_km2;
  Outputs o{};
  preview(in, &o);
  o.delta_f_star = brain(&o);

  // Neuromuscular lag (Eq. 22), exact for the held input.
  const int64_t star48 = static_cast<int64_t>(o.delta_f_star.raw()) * kQ24ToW48;
  lag_ += mul_shift_le32<30>(star48 - lag_, p_.lag_gain.raw());
  o.delta_lag = w48_to_q24(lag_);
  lag24_ = o.delta_lag;  // ES's lag term at the next step
  // The curve's own steering, outside the brain: the kinematic angle of the lane's curvature,
  // tan delta = L kappa (docs/model.md, "Road geometry"); zero on a straight road.
  o.delta_curve = atan_len_kappa(p_.wheelbase, in.kappa_per_km);

  // Output limits: magnitude, then rate; the lag state is not touched (no wind-up).
  const Radians magnitude_limited = clamp(o.delta_lag + o.delta_curve, -p_.delta_f_max, p_.delta_f_max);
  const Radians out = clamp(magnitude_limited, out_ - p_.delta_step_max, out_ + p_.delta_step_max);
  o.limited = out != o.delta_lag + o.delta_curve;
  out_ = out;
  o.delta_f = out;
  return o;
}

// The two-point preview: e_N (Eq. 13), theta_N (Eq. 14), theta_F and its filtered derivative;
// and how long Y_N has been still (the learning gate).
void LateralController::preview(const Inputs& in, Outputs* o) {
  // In the road frame (y, phi relative to the lane, Y_N on the lane's centre line): on a curve phi
  // is the velocity's heading, the body's plus the slip the curve needs (tan beta = b_r kappa);
  // the far point is the tangent point (Eq. 15). On a straight road both terms are zero.
  const Radians phi = fx::wrap_pi(in.yaw) + atan_len_kappa(p_.b_r, in.kappa_per_km);
  const MetersPerSecond v = max(in.v_x, p_.v_min);
  const Meters dy = in.y_target - in.y;
  const Meters near_len = mul<Meters>(p_.tau_N, v);  // tau_N v_x
  const Meters far_len = mul<Meters>(p_.tau_F, v);   // tau_F v_x
  const Radians tangent = far_curve(in, in.inner_edge, far_len);
  o->e_n = clamp(dy - mul<Meters>(near_len, phi), -p_.e_n_max, p_.e_n_max);  // Eq. 13
  o->theta_n = atan2_of(dy.raw(), near_len.raw()) - phi;                     // Eq. 14
  const Radians far_now = atan2_of(dy.raw(), far_len.raw()) + tangent;
  o->theta_f = far_now - phi;  // the far point: on the centre line ahead, or the tangent point
  if (have_prev_) {
    // On measurement: the previous far angle with today's Y_N and today's lane curve, so neither a
    // Y_N switch nor the lane's own bending (which the curve's feed-forward steers) is seen as a
    // motion of the far point; with both unchanged that is the previous step's far angle itself.
    // The previous CG against today's inner edge (which moves with Y_N in a change, as Y_N does):
    // the edge distance less the CG's lateral move towards it.
    const bool same_curve = in.kappa_per_km == kappa_prev_ && in.kappa_rate_per_km2 == kappa_rate_prev_;
    const bool same_target = in.y_target == target_prev_;
    const Meters moved = in.kappa_per_km > Q16::zero() ? in.y - y_prev_ : y_prev_ - in.y;
    const Meters edge_then =
        same_target ? edge_prev_ : clamp(in.inner_edge + moved, Meters::zero(), kInnerEdgeMax);
    const Radians tangent_prev =
        same_curve && same_target ? tangent_prev_ : far_curve(in, edge_then, far_len_prev_);
    const Radians far_prev =
        same_target && same_curve
            ? far_now_prev_
            : atan2_of((in.y_target - y_prev_).raw(), far_len_prev_.raw()) + tangent_prev;
    const Radians turn = fx::wrap_pi(phi - phi_prev_);  // the heading's change over the step
    const Radians change = (far_now - far_prev) - turn;
    const RadiansPerSecond raw =
        clamp(mul<RadiansPerSecond>(change, p_.inv_dt), -p_.dtheta_f_max, p_.dtheta_f_max);
    const int64_t raw48 = static_cast<int64_t>(raw.raw()) * kQ24ToW48;
    dtheta_ += mul_shift_le32<30>(raw48 - dtheta_, p_.filter_gain.raw());  // ZOH low-pass
    if (p_.course) {
      // The lateral speed beside the yaw's: dY/dt - v_x phi at the step's middle (Eq. 13's form),
      // in Q41 (v_x times twice the middle yaw, Q16 * Q24 / 2): no per-step rounding to filter.
      const int64_t twice_mid = int64_t{2} * phi_prev_.raw() + turn.raw();
      const int64_t rate41 =
          int64_t{mul<MetersPerSecond>(in.y - y_prev_, p_.inv_dt).raw()} * (int64_t{1} << 25);
      const int64_t lim41 = int64_t{p_.crab_speed_max.raw()} * (int64_t{1} << 25);
      const int64_t slip41 = wide::clamp(rate41 - int64_t{v.raw()} * twice_mid, -lim41, lim41);
      slip_ += mul_shift_le32<30>(slip41 * (int64_t{1} << (kW48Frac - 41)) - slip_, p_.crab_gain.raw());
    }
  }
  // The near point along the direction of travel: Y_N - Y - tau_N (v_x phi + slip), the slip
  // bounded to +-learn_crab_max v_x, in Q40 and rounded once (as e_N); the crab slip / v_x (small
  // angles, as Eq. 13's v_x phi).
  const int64_t slip_lim24 = int64_t{mul<MetersPerSecond>(v, p_.crab_max).raw()} * 256;  // Q24
  const int64_t slip24 = p_.course ? wide::clamp(w48_to_q24_wide(slip_), -slip_lim24, slip_lim24) : 0;
  const int64_t ahead40 =
      int64_t{near_len.raw()} * phi.raw() + shift_round<8>(int64_t{p_.tau_N.raw()} * slip24);
  o->crab = crab_angle(slip24, v);
  o->e_n_course = clamp(dy - Meters::from_wide_raw(shift_round<24>(ahead40)), -p_.e_n_max, p_.e_n_max);
  o->theta_n_course = clamp(o->theta_n - o->crab, -kThetaNMax, kThetaNMax);
  // The gate counts the steps since Y_N last moved (a lane change, an abort, the first step).
  const bool moved = !have_prev_ || in.y_target != target_prev_;
  still_ = moved ? 0U : (still_ < p_.hold_cycles ? still_ + 1U : still_);
  have_prev_ = true;
  y_prev_ = in.y;
  phi_prev_ = phi;
  far_len_prev_ = far_len;
  tangent_prev_ = tangent;
  far_now_prev_ = far_now;
  target_prev_ = in.y_target;
  edge_prev_ = in.inner_edge;
  kappa_prev_ = in.kappa_per_km;
  kappa_rate_prev_ = in.kappa_rate_per_km2;
  o->dtheta_f = w48_to_q24(dtheta_);
}

// The far point's angle to the lane's tangent on the lane's curve of `in`, seen from a CG `edge`
// inside the inner edge with the far preview distance far_len: the tangent point (Eq. 15) when it
// lies within far_len, else the centre line's point at far_len on the lane's clothoid (seen at
// (kappa + c3 L_F / 3) L_F / 2 from the lane's tangent). Zero on a straight road.
Radians LateralController::far_curve(const Inputs& in, Meters edge, Meters far_len) const {
  const Radians tangent_pt = tangent_angle(in.kappa_per_km, edge);
  const Q16 far_kappa = clothoid_kappa(in.kappa_per_km, in.kappa_rate_per_km2, far_len);
  const Radians centre_pt = far_kappa == Q16::zero() ? Radians::zero()  // atan(0), without L_F / 2
                                                     : atan_len_kappa(far_len.div_int(2), far_kappa);
  if (in.kappa_per_km == Q16::zero()) {
    return centre_pt;  // a straight lane at the car has no tangent point (a clothoid may start here)
  }
  return abs(tangent_pt) < abs(centre_pt) ? tangent_pt : centre_pt;
}

// The BELCM (Algorithm 1): ES (Eq. 17) against the old weights' amygdala and prefrontal outputs,
// the learning step, then delta_f* = A - P with the new weights (Eq. 18), trimmed, range-guarded.
Radians LateralController::brain(Outputs* o) {
  // The preview s (Eq. 13-15) of the initial law; the learned part's stimuli sl (the same, or
  // along the direction of travel) and SI = eta sl in W48 (Eq. 16).
  const int32_t s[kChannels] = {o->e_n.raw(), o->theta_n.raw(), o->dtheta_f.raw()};
  const int32_t sl[kChannels] = {p_.course ? o->e_n_course.raw() : s[0],
                                 p_.course ? o->theta_n_course.raw() : s[1], s[2]};
  // SI and A_th (Eq. 5, 16) feed W_Ath A_th and the learning (the normaliser, W_Ath's rate): with
  // W_Ath's bounds [0, 0] (the normalised rule) W_Ath stays 0, so only a step that learns needs them.
  o->learning = still_ >= p_.hold_cycles;
  const bool thalamus = p_.w_th_min != 0 || p_.w_th_max != 0;
  const bool need_si = thalamus || o->learning;
  int64_t si[kChannels] = {0, 0, 0};
  int32_t s24[kChannels];
  int32_t sl24[kChannels];
  for (int i = 0; i < kChannels; ++i) {
    if (need_si) {
      si[i] = scale32(sl[i], p_.eta[i], p_.eta_shift[i]);
    }
    s24[i] = stim24(s[i], i);
    sl24[i] = stim24(sl[i], i);
  }
  const int64_t a_th =
      si[0] > si[1] ? (si[0] > si[2] ? si[0] : si[2]) : (si[1] > si[2] ? si[1] : si[2]);  // Eq. 5
  const int32_t a_th28 = need_si ? w48_to_q28(a_th) : 0;
  const int64_t w_th_a_th = thalamus ? mul_shift_le32<28>(w_.w_th, a_th28) : 0;  // W_Ath A_th, old W_Ath

  // ES (Eq. 17) with the previous, unlimited lag output; while learning, the amygdala and
  // prefrontal outputs of the old weights (Eq. 7-8, 10-11): all in W48, each sum rounded once.
  const int64_t es = dot24(p_.es_w, sl24, p_.es_w_lag, lag24_.raw());
  o->es = w48_to_q16(es);
  if (o->learning) {
    const int64_t a_sum = dot24(w_.g_A, sl24);
    const int64_t pfc = dot24(w_.g_P, sl24);
    const int64_t amyg = a_sum + w_th_a_th;            // A with W_Ath
    const int64_t reward = es > amyg ? es - amyg : 0;  // Eq. 9
    o->projected = learn(sl, si, a_th28, reward, a_sum - pfc - es);
  }

  // delta_f* = the initial law on s plus the learned law on sl less the initial law on sl (Eq. 18,
  // with the new weights): base + W_Ath A_th + sum (g_A - g_P - g_base) sl. With the initial weights
  // of the normalised rule (g_A = g_base, g_P = 0, W_Ath = 0) the learned part is exactly 0.
  int64_t xi_learned[kChannels];
  for (int i = 0; i < kChannels; ++i) {
    xi_learned[i] = w_.g_A[i] - w_.g_P[i] - p_.g_base[i];
  }
  const int64_t base = dot24(p_.g_base, s24);
  const int64_t learned = (thalamus ? mul_shift_le32<28>(w_.w_th, a_th28) : 0) + dot24(xi_learned, sl24);
  // The learned part of delta_f* against the initial law, limited (docs/model.md, "Steering").
  const int64_t trim = wide::clamp(learned, -p_.trim_max, p_.trim_max);
  o->trim = w48_to_q24(trim);
  // |base + trim| < 2^15 rad may pass 2^62: clamped in W48 first to +-delta_star_max (exact in W48,
  // so the same as rounding first and clamping after), then rounded.
  const int64_t star_max48 = int64_t{p_.delta_star_max.raw()} * kQ24ToW48;
  return w48_to_q24(wide::clamp(base + trim, -star_max48, star_max48));
}

// 1 / (1 + |SI|^2) in Q30 for the normalised rule (|SI_i| clamped to 8; the file comment's
// formats), once per learning step for both errors.
int32_t LateralController::normaliser_q30(const int64_t (&si)[kChannels]) const {
  int64_t n2 = int64_t{1} << kW48Frac;  // 1 in Q24^2 = W48
  for (int i = 0; i < kChannels; ++i) {
    const int64_t q = wide::clamp(w48_to_q24(si[i]).raw(), -kSiNormMax, kSiNormMax);
    n2 += q * q;
  }
  // 2^60 / d with d = n2 / 2^18 in [2^30, 193 2^30): one 32-bit long division of 2^(30-k) by d / 2^k,
  // k the bits d has above a word (0 while |SI|^2 < 3: exactly divide_round's quotient).
  const uint64_t d = static_cast<uint64_t>(n2 >> 18);
  const int k = (d >> 32) == 0U ? 0 : 32 - __builtin_clz(static_cast<uint32_t>(d >> 32));  // <= 8
  return static_cast<int32_t>(fx::kernel::div_unit_q30(1U << (30 - k), static_cast<uint32_t>(d >> k)));
}

// Learning (Eq. 9 and 12) in gain form, then the bounds: reward = max(0, ES - A) drives the
// amygdala weights, correction = A - P - ES the prefrontal ones; the law xi = g_A - g_P is then
// projected onto [xi_min, xi_max] through g_P. Returns whether a bound changed a weight.
bool LateralController::learn(const int32_t (&s)[kChannels], const int64_t (&si)[kChannels], int32_t a_th28,
                              int64_t reward, int64_t correction) {
  const int shift = kW48Frac - p_.e_frac;
  // The errors divided by 1 + |SI|^2 (the normalised rule), then in e_frac bits: |.| < 2^31.
  const int32_t n = p_.normalised ? normaliser_q30(si) : 0;
  // |reward|, |correction| < 2^14 rad (params_in_range) and n <= 1: the products below 2^62 in W48.
  const int64_t r =
      fixed_detail::shift_right_round(p_.normalised ? mul_shift_le32<30>(reward, n) : reward, shift);
  const int64_t c =
      fixed_detail::shift_right_round(p_.normalised ? mul_shift_le32<30>(correction, n) : correction, shift);
  bool moved = false;
  for (int i = 0; i < kChannels; ++i) {
    const int64_t sr = static_cast<int64_t>(s[i]) * r;  // < 2^60.3, exact
    const int64_t sc = static_cast<int64_t>(s[i]) * c;
    const int64_t ga = wide::add_sat(w_.g_A[i], mul_shift(sr, p_.rate_A[i].mantissa, p_.rate_shift_A[i]));
    const int64_t gp = wide::add_sat(w_.g_P[i], mul_shift(sc, p_.rate_P[i].mantissa, p_.rate_shift_P[i]));
    w_.g_A[i] = project(ga, p_.g_A_min[i], p_.g_A_max[i], &moved);
    const int64_t gp_box = project(gp, p_.g_P_min[i], p_.g_P_max[i], &moved);
    w_.g_P[i] = project(gp_box, w_.g_A[i] - p_.xi_max[i], w_.g_A[i] - p_.xi_min[i], &moved);
  }
  const int64_t thr = static_cast<int64_t>(a_th28) * r;
  const int64_t th = wide::add_sat(w_.w_th, mul_shift(thr, p_.alpha_A.mantissa, p_.alpha_shift));
  w_.w_th = project(th, p_.w_th_min, p_.w_th_max, &moved);
  return moved;
}

}  // namespace hlad::steering
