// APF risk (Eq. 22-25), cost (Eq. 26-36) and the sliced bimatrix game (Eq. 37-39, SPEC 5).
//
// Host prediction under alpha (our choice, mirrored by tests/reference/decision_reference.hpp):
// the fixed-point vehicle model (Heun), one 0.5 s step per sample (kHostSubsteps), a_x held, steered
// towards the lane centre of its alpha (alpha = 0: the reference lane's centre) by a cascade:
//   yaw demand  psi_d = clamp(e_y / (v' * pred_t_lat), +-pred_yaw_max),  e_y = Y_target - Y
//   steer       delta = clamp(L * (psi_d - psi) / (v' * pred_t_yaw), +-kDeltaMax)
// with v' = max(v_x, pred_v_min) and L = b_f + b_r, so that d psi/dt ~ (psi_d - psi)/pred_t_yaw and
// dY/dt ~ e_y / pred_t_lat: a 4 m change in about 4 s. The NV, the leader and the NV's leader keep
// their lanes: the NV through the model with delta = 0 and its a_x, the other two at constant
// speed along X (they are not players).
//
// Exclusions (SPEC 5, extended [choice]): a strategy is out of the set if its prediction leaves the
// road, fires the trigger (free-choice change rows only, see job_row), or puts the host's rectangle
// over another vehicle's: the NV's (per cell), the origin-lane leader's (every row) and, for
// alpha != 0, the target-lane leader's (the NV's leader; with no NV, the nearest target-lane
// vehicle entirely ahead of the host, which interpret_scene puts in the same slot), each
// enlarged by overlap_margin_x/_y (yaw neglected; the margin covers it). The leaders are predicted
// at constant speed, as in the cost. The 0.5 s samples cannot step over a leader: the overlap
// window along X is L_h/2 + L_l/2 + 2 m_x = 13 m wide, a v_max closing covers 8.3 m per sample.
// The braking option [choice]: a lane-change row is also excluded if, at a sample where its
// predicted centre has not yet crossed the lane line, the host could no longer stop behind the
// origin-lane leader (stop_check on the predicted states, as the abort rule of decision.cpp), so
// that an abort stays possible until the line. Applied only when the host can stop now (else the
// change is committed, or a start is an evasive one, and the rule would exclude every row). If
// every cell is excluded, the result is the strongest braking in the current lane (alpha 0,
// a_x = -4, SolutionKind::kNone).
#include "firmware/decision/decision.hpp"

#include "firmware/fixed/fixmath.hpp"

namespace hlad::decision {
namespace {


constexpr Radians kDeltaMax = Radians::from_double(params::kSupervisor.delta_max);  // the ECU's absolute bound
constexpr Q16 kQMax = Q16::from_double(16.0);              // q beyond: exp(-q^a) is 0 in Q30
constexpr Q16 kLogMargin = Q16::from_raw(256);             // 0.004: fast trigger paths stay exact
constexpr Meters kRelXMax = Meters::from_double(8192.0);   // host-relative X range of the game

// The pair kernels are sized for the Cortex-M4: 32x32->64 multiplies (SMULL/UMULL) and one 32-bit
// UDIV, no 64-bit division (a __udivmoddi4 call costs ~100 instructions there).

// a^2 in Q16 for |a| <= 181 m/s (speed differences of clamped speeds, accelerations).
int32_t sq_q16(Q16 a) {
  const int64_t r = a.raw();
  return static_cast<int32_t>((r * r + (int64_t{1} << 15)) >> 16);
}

// |a| in Q8, clamped to 255 m: beyond it the gap term is < 1.6e-5 * omega_s and the APF exponent
// is far past its cut, so the clamp changes no decision; Q8 squares then fit 32 bits.
constexpr uint32_t kDistClampQ8 = 255U << 8;
uint32_t q8_of(uint32_t magnitude_q16) {
  const uint32_t m = (magnitude_q16 >> 8) + ((magnitude_q16 >> 7) & 1U);  // rounded, no overflow
  return m > kDistClampQ8 ? kDistClampQ8 : m;
}
uint32_t abs_q8(Meters a) { return q8_of(static_cast<uint32_t>(fixed_detail::magnitude(a.raw()))); }
uint32_t sq_q8(uint32_t m_q8) { return (m_q8 * m_q8 + 128U) >> 8; }  // <= 2^32 - 2^25

// 1 / (dx^2 + dy^2 + eps) in Q24 (Eq. 28/31 with Eq. 30/33); eps >= 1 m^2 keeps it <= 2^24.
uint32_t inv_gap_q24(Meters dx, Meters dy, uint32_t eps_q8) {
  const uint32_t s2 = sq_q8(abs_q8(dx)) + sq_q8(abs_q8(dy)) + eps_q8;  // Q8, <= 3.4e7
  return 0xFFFFFFFFU / s2;
}

// w * x for w, x >= 0 (weights and squares): Q16 * Q16 -> Q10 and Q16 * Q24 -> Q10, half up.
int64_t w_q16(Q16 w, int32_t x_q16) {
  return (static_cast<int64_t>(w.raw()) * x_q16 + (int64_t{1} << 21)) >> 22;
}
int64_t w_q24(Q16 w, uint32_t x_q24) {
  return (static_cast<int64_t>(w.raw()) * static_cast<int64_t>(x_q24) + (int64_t{1} << 29)) >> 30;
}

Q16 clamp01(Q16 k) { return clamp(k, Q16::zero(), Q16::one()); }

// q^a for 0 <= q <= kQMax (Q16) and a in 1..4: 32x32->64 products, half-up rounding.
Q16 power(Q16 q, int a) {
  int64_t r = q.raw();
  for (int i = 1; i < a && i < 4; ++i) {  // bounded: a <= 4
    r = (r * q.raw() + (int64_t{1} << 15)) >> 16;
    if (r > 0x7FFFFFFF) {
      r = 0x7FFFFFFF;
    }
  }
  return Q16::from_raw(static_cast<int32_t>(r));
}

// q of Eq. 22 from the Q8 squares of the offsets.
Q16 shape_q_sq(const ApfShape& s, uint32_t dx2_q8, uint32_t dy2_q8) {
  const uint64_t q = static_cast<uint64_t>(dx2_q8) * s.inv_2sx2_q30 +
                     static_cast<uint64_t>(dy2_q8) * s.inv_2sy2_q30;  // Q38
  const uint64_t q16 = (q + (uint64_t{1} << 21)) >> 22;
  return q16 >= static_cast<uint64_t>(kQMax.raw()) ? kQMax : Q16::from_raw(static_cast<int32_t>(q16));
}
Q16 shape_q(const ApfShape& s, Meters dx, Meters dy) {
  return shape_q_sq(s, sq_q8(abs_q8(dx)), sq_q8(abs_q8(dy)));
}

Meters sx_of(const Params& p, Q16 e_kappa, Meters length) {
  return p.apf_b_x * e_kappa * length;  // sigma_x = b_x e^kappa L (Eq. 22)
}

// 1 / (2 s^2) in Q30, clamped below 2^31 (s >= 0.5 m gives <= 2^31).
uint32_t inv_2s2_q30(Meters s) {
  const int64_t r = s.raw();
  const int64_t s2 = (r * r + (int64_t{1} << 15)) >> 16;  // Q16
  const int64_t den = 2 * (s2 > 0 ? s2 : 1);
  const int64_t v = ((int64_t{1} << 46) + den / 2) / den;  // once per solve
  return static_cast<uint32_t>(v > 0x7FFFFFFF ? 0x7FFFFFFF : v);
}

// TTC (SPEC 4) from the longitudinal gap and the closing speed, without a division when capped.
Seconds ttc_of(const Params& p, Meters gap, MetersPerSecond closing) {
  if (closing <= MetersPerSecond::zero() || gap >= p.ttc_max * closing) {
    return p.ttc_max;
  }
  return gap / closing;
}

}  // namespace

// ---------------------------------------------------------------- APF (Eq. 22-25)

ApfShape apf_shape(const Params& p, const VehicleObs& nv) {
  const Q16 kappa = clamp01(nv.kappa);
  const Q16 ek = fx::exp<Q16>(kappa);
  const Meters len = nv.length > Meters::zero() ? nv.length : p.default_length;
  const Meters wid = nv.width > Meters::zero() ? nv.width : p.default_width;
  ApfShape s{};
  s.inv_2sx2_q30 = inv_2s2_q30(sx_of(p, ek, len));
  s.inv_2sy2_q30 = inv_2s2_q30(p.apf_b_y * wid);  // sigma_y = b_y W (Eq. 22)
  s.lam_num = p.apf_lambda0 * ek;                 // lambda0 e^kappa (Eq. 23)
  s.kappa = kappa;
  return s;
}

Seconds apf_ttc(const Params& p, Meters x_host, MetersPerSecond v_host, Meters x_nv,
                MetersPerSecond v_nv) {
  const bool nv_behind = x_nv <= x_host;
  const MetersPerSecond closing = nv_behind ? v_nv - v_host : v_host - v_nv;
  return ttc_of(p, abs(x_nv - x_host), closing);
}

Q16 apf_field(const Params& p, const ApfShape& s, Meters dx, Meters dy, Seconds ttc) {
  const Q16 qa = power(shape_q(s, dx, dy), p.apf_a);
  const UnitInterval e = fx::exp<UnitInterval>(-qa);
  const Seconds t = ttc + p.apf_eps;
  const Q16 lambda = s.lam_num / (t * t);  // Eq. 23
  return mul<Q16>(lambda, e);              // Eq. 22
}

namespace {
// Eq. 25 for a given q^a without a division (the M4 has no 64-bit divide): with TTC = gap/closing,
// lambda0 e^kappa e^-q^a / (TTC + eps)^2 > Y_sf  <=>  L c^2 > Y_sf (gap + eps c)^2, L = lambda0 e^kappa e^-q^a.
bool fires_band(const Params& p, const ApfShape& s, Q16 qa, Meters gap, MetersPerSecond closing) {
  const UnitInterval e = fx::exp<UnitInterval>(-qa);
  const int64_t le = (static_cast<int64_t>(s.lam_num.raw()) * e.raw() + (int64_t{1} << 29)) >> 30;  // Q16
  if (closing <= MetersPerSecond::zero() || gap >= p.ttc_max * closing) {
    return le > p.apf_cap_rhs.raw();  // TTC = TTC_max: Y_sf (TTC_max + eps)^2 precomputed
  }
  const int64_t c = closing.raw();
  const int64_t c2 = (c * c + (int64_t{1} << 15)) >> 16;                                    // Q16
  const int64_t g = gap.raw() + ((static_cast<int64_t>(p.apf_eps.raw()) * c + (int64_t{1} << 15)) >> 16);
  const int64_t g2 = (g * g + (int64_t{1} << 15)) >> 16;                                    // Q16
  return ((le * c2 + (int64_t{1} << 15)) >> 16) > ((g2 * p.apf_y_sf.raw() + (int64_t{1} << 15)) >> 16);
}

// Eq. 25 with q^a from the Q8 squares; the field (and the TTC) only in the uncertain band.
bool fires_sq(const Params& p, const ApfShape& s, uint32_t dx2_q8, uint32_t dy2_q8, Meters gap,
              MetersPerSecond closing) {
  const Q16 qa = power(shape_q_sq(s, dx2_q8, dy2_q8), p.apf_a);
  // ln(field / Y_sf) = ln(lambda0/Y_sf) + kappa - 2 ln(TTC + eps) - q^a: certain outside the band.
  if (qa >= p.apf_log_cut + s.kappa + kLogMargin) {
    return false;
  }
  if (qa + kLogMargin < p.apf_log_sure + s.kappa) {
    return true;
  }
  return fires_band(p, s, qa, gap, closing);  // Eq. 25
}
}  // namespace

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

// ---------------------------------------------------------------- scene

Meters lane_centre(const Params& p, int lane) { return p.right_lane_centre + p.lane_width.mul_int(lane); }

int lane_of(const Params& p, Meters y) {
  const Q16 offset = (y - p.right_lane_centre + p.lane_width.div_int(2)) / p.lane_width;
  const int k = offset.floor_int();
  return (k < 0 || k >= p.lane_count) ? -1 : k;
}

Scene interpret_scene(const Params& p, const vehicle::State& ego, int ref_lane,
                      const VehicleObs (&objects)[kMaxObjects]) {
  Scene sc{static_cast<int8_t>(ref_lane), -1, {-1, -1}, {-1, -1}};
  int lanes[kMaxObjects];
  for (int i = 0; i < kMaxObjects; ++i) {
    lanes[i] = objects[i].valid ? lane_of(p, objects[i].y) : -1;
  }
  // leader: the nearest vehicle ahead in the reference lane
  for (int i = 0; i < kMaxObjects; ++i) {
    if (lanes[i] == ref_lane && ref_lane >= 0 && objects[i].x > ego.x &&
        (sc.leader_index < 0 || objects[i].x < objects[sc.leader_index].x)) {
      sc.leader_index = static_cast<int8_t>(i);
    }
  }
  for (int side = 0; side < 2; ++side) {  // 0: left (+Y, lane + 1), 1: right
    const int lane = side == 0 ? ref_lane + 1 : ref_lane - 1;
    SideScene& ss = side == 0 ? sc.left : sc.right;
    if (ref_lane < 0 || lane < 0 || lane >= p.lane_count) {
      continue;
    }
    // Roles (paper Sec. II: "after finishing the lane-change, the black bus is the LV"; SPEC 5
    // [choice]): a target-lane vehicle entirely ahead of the host (its rear bumper at or ahead of
    // the host's front bumper) is the host's leader after the change (LV), not the conflict
    // vehicle; the NV of Eq. 31-34 and the game is the nearest target-lane vehicle that is not
    // entirely ahead (behind or alongside). Otherwise a faster vehicle that passed the host keeps
    // Eq. 32's zeta term (v_host - v_nv < 0) on every lane-change row and the host never changes
    // into the free gap behind it (interaction case 3 after yielding).
    const Meters host_front = ego.x + p.default_length.div_int(2);
    int8_t lv_index = -1;  // the target-lane leader: the nearest vehicle entirely ahead
    for (int i = 0; i < kMaxObjects; ++i) {  // bounded
      if (lanes[i] != lane) {
        continue;
      }
      const Meters len = objects[i].length > Meters::zero() ? objects[i].length : p.default_length;
      if (objects[i].x - len.div_int(2) >= host_front) {
        if (lv_index < 0 || objects[i].x < objects[lv_index].x) {
          lv_index = static_cast<int8_t>(i);
        }
      } else if (ss.nv_index < 0 || abs(objects[i].x - ego.x) < abs(objects[ss.nv_index].x - ego.x)) {
        ss.nv_index = static_cast<int8_t>(i);  // NV: closest longitudinally, behind or alongside
      }
    }
    if (ss.nv_index < 0) {
      // No NV: the game has one column and no Gamma_slat vehicle term; the target-lane leader
      // still enters the lane-change rows' overlap exclusion through the nv_leader slot.
      ss.nv_leader_index = lv_index;
      continue;
    }
    const Meters x_nv = objects[ss.nv_index].x;
    for (int i = 0; i < kMaxObjects; ++i) {  // the NV's leader (the target-lane leader or nearer)
      if (lanes[i] == lane && i != ss.nv_index && objects[i].x > x_nv &&
          (ss.nv_leader_index < 0 || objects[i].x < objects[ss.nv_leader_index].x)) {
        ss.nv_leader_index = static_cast<int8_t>(i);
      }
    }
  }
  return sc;
}

// ---------------------------------------------------------------- game

void GameSolver::configure(const Params& p) {
  p_ = p;
  eps_q8_ = static_cast<uint32_t>(p.eps_gap.raw()) >> 8;
  model_.configure(p.vehicle);
  next_job_ = kJobCount;
  started_ = false;
}

void GameSolver::start(const Situation& s) {
  sit_ = s;
  const VehicleObs& h = sit_.host;
  sit_.host.v_x = clamp(h.v_x, MetersPerSecond::zero(), p_.v_max);
  // The game is invariant to a shift along X: positions relative to the host, clamped to +-8192 m,
  // so every difference of two predicted X fits int32 raw (the pair loop runs on raw values).
  const auto rel = [&s](Meters x) { return clamp(x - s.host.x, -kRelXMax, kRelXMax); };
  sit_.leader.x = rel(s.leader.x);
  sit_.neighbour.x = rel(s.neighbour.x);
  sit_.nv_leader.x = rel(s.nv_leader.x);
  sit_.host.x = Meters::zero();
  nv_present_ = s.neighbour.valid && s.alpha_side != 0;
  brake_option_ = s.leader.valid && s.alpha_side != 0 && can_stop_behind(p_, sit_.host, sit_.leader);
  cols_ = nv_present_ ? kMaxCols : 1;
  nv_follows_host_ = nv_present_ && s.host.x >= s.neighbour.x;  // the NV's leader is the HV if ahead
  const Q16 kh = clamp01(h.kappa);
  const Q16 kn = clamp01(s.neighbour.kappa);
  const auto weights = [this](Q16 k) {  // Eq. 26-27, 36 distributed: (1-kappa) k_s omega, kappa theta k_e
    const Q16 ks = Q16::one() - k;
    return Weights{ks * p_.k_slog * p_.omega_vlog, ks * p_.k_slog * p_.omega_slog,
                   ks * p_.k_slat * p_.omega_vlat, ks * p_.k_slat * p_.omega_slat,
                   k * p_.vartheta * p_.k_e};
  };
  wh_ = weights(kh);
  wn_ = weights(kn);  // SPEC 5: the NV's cost uses the host's parameter set with its own kappa
  if (nv_present_) {
    shape_ = apf_shape(p_, s.neighbour);
    cut_hi_ = (p_.apf_log_cut + shape_.kappa + kLogMargin).raw();
    cut_lo_ = (p_.apf_log_sure + shape_.kappa - kLogMargin).raw();
  }
  // Leader and the NV's leader: constant speed along X.
  for (int i = 0; i < kHorizonSamples; ++i) {
    const Seconds t = fixed_cast<Seconds>(kSampleDt.mul_int(i + 1));
    leader_.x[i] = sit_.leader.x + s.leader.v_x * t;
    leader_.y[i] = s.leader.y;
    leader_.v[i] = s.leader.v_x;
    nv_leader_.x[i] = sit_.nv_leader.x + s.nv_leader.v_x * t;
    nv_leader_.y[i] = s.nv_leader.y;
    nv_leader_.v[i] = s.nv_leader.v_x;
  }
  next_job_ = 0;
  slices_ = 0;
  started_ = true;
  result_ = GameResult{0, MetersPerSecond2::zero(), MetersPerSecond2::zero(), SolutionKind::kNone,
                       Cost::zero(), Cost::zero(), 0};
}

bool GameSolver::run_slice() {
  if (next_job_ >= kJobCount) {
    return true;
  }
  ++slices_;
  int used = 0;
  for (int n = 0; n < kMaxJobsPerSlice && next_job_ < kJobCount; ++n) {  // bounded
    const int j = next_job_;
    if (n > 0 && used + job_weight(j) > kSliceBudget) {
      break;
    }
    used += job_weight(j);
    if (j < kJobsNv) {
      job_nv(j);
    } else if (j < kJobsNv + kJobsHost) {
      job_host(j - kJobsNv);
    } else if (j < kJobsNv + kJobsHost + kJobsRows) {
      job_row(j - kJobsNv - kJobsHost);
    } else {
      job_search();
    }
    ++next_job_;
  }
  return next_job_ >= kJobCount;
}

const GameResult& GameSolver::solve(const Situation& s) {
  start(s);
  for (int i = 0; i < kJobCount && !run_slice(); ++i) {  // bounded: one job at least per slice
  }
  return result_;
}

// NV trajectory for column c, and the NV's costs that do not depend on the host's row.
void GameSolver::job_nv(int c) {
  if (!nv_present_ || c >= cols_) {
    return;
  }
  const VehicleObs& n = sit_.neighbour;
  vehicle::State st{clamp(n.v_x, MetersPerSecond::zero(), p_.v_max), n.yaw, n.x, n.y};
  const MetersPerSecond2 ax = ax_of(c);
  int64_t base = 0;
  int64_t lead = 0;
  for (int i = 0; i < kHorizonSamples; ++i) {
    st = model_.step(st, vehicle::Control{ax, Radians::zero()}, kSampleDt);
    nv_[c].x[i] = st.x;
    nv_[c].y[i] = st.y;
    nv_[c].v[i] = st.v_x;
    base += w_q16(wn_.e, sq_q16(st.v_x - p_.v_max)) + w_q16(p_.k_c, sq_q16(ax));  // Eq. 36 + comfort
    if (sit_.nv_leader.valid) {  // Eq. 28-31 with the NV's own leader
      const MetersPerSecond dv = nv_leader_.v[i] - st.v_x;
      if (dv < MetersPerSecond::zero()) {
        lead += w_q16(wn_.vlog, sq_q16(dv));
      }
      lead += w_q24(wn_.slog, inv_gap_q24(nv_leader_.x[i] - st.x, nv_leader_.y[i] - st.y, eps_q8_));
    }
  }
  nv_base_cost_[c] = base;
  nv_lead_cost_[c] = lead;
}

// Host trajectory of row r and its row-only costs.
void GameSolver::job_host(int r) {
  const int8_t alpha = row_alpha(r);
  const bool in_set = (r < kRowsPerAlpha || sit_.alpha_side != 0) &&
                      (!sit_.alpha_fixed || sit_.fixed_alpha == alpha);
  row_ok_[r] = in_set;
  if (!in_set) {
    return;
  }
  const VehicleObs& h = sit_.host;
  const MetersPerSecond2 ax = ax_of(r % kRowsPerAlpha);
  const Meters y_target = sit_.y_lane - p_.lane_width.mul_int(alpha);  // alpha = -1: left, +Y
  const Meters h_len = h.length > Meters::zero() ? h.length : p_.default_length;
  const Meters h_wid = h.width > Meters::zero() ? h.width : p_.default_width;
  const Meters half_w = h_wid.div_int(2);
  // Overlap windows (half sums + margins) of the two leaders; the NV's leader counts only in the
  // lane-change rows (it is ahead of the host in the target lane, or ahead of the NV).
  const auto window_x = [&](const VehicleObs& o) {
    return (h_len + (o.length > Meters::zero() ? o.length : p_.default_length)).div_int(2) + p_.overlap_margin_x;
  };
  const auto window_y = [&](const VehicleObs& o) {
    return (h_wid + (o.width > Meters::zero() ? o.width : p_.default_width)).div_int(2) + p_.overlap_margin_y;
  };
  const bool check_lead = sit_.leader.valid;
  const bool check_nv_lead = alpha != 0 && sit_.nv_leader.valid && sit_.alpha_side != 0;
  const Meters lx = window_x(sit_.leader), ly = window_y(sit_.leader);
  const Meters nx = window_x(sit_.nv_leader), ny = window_y(sit_.nv_leader);
  // The braking option before the line (lane-change rows, when the host can stop now).
  const bool keep_brake = alpha != 0 && brake_option_;
  const Meters line = sit_.y_lane - p_.lane_width.div_int(2).mul_int(alpha);
  const Meters lead_half_l = lx - p_.overlap_margin_x;
  bool before_line = true;
  bool clear = true;
  vehicle::State st{h.v_x, h.yaw, h.x, h.y};
  int64_t cost = 0;
  bool on_road = true;
  for (int i = 0; i < kHorizonSamples; ++i) {
    for (int k = 0; k < kHostSubsteps; ++k) {
      // The law's two quotients by v' through one 32-bit UDIV (v' >= pred_v_min >= 1 m/s keeps
      // 1/v' <= 1 in Q16) and products (SMULL): no 64-bit division on the M4.
      const MetersPerSecond v_eff = max(st.v_x, p_.pred_v_min);
      const int64_t inv_v = 0xFFFFFFFFU / static_cast<uint32_t>(v_eff.raw());             // Q16
      const int64_t g_lat = (inv_v * p_.pred_inv_t_lat.raw() + (int64_t{1} << 15)) >> 16;  // Q16
      const int64_t g_yaw = (inv_v * p_.pred_l_over_t_yaw.raw() + (int64_t{1} << 15)) >> 16;
      const int64_t yd = ((y_target - st.y).raw() * g_lat + (int64_t{1} << 7)) >> 8;     // Q24
      const Radians yaw_d = clamp(Radians::from_wide_raw(yd), -p_.pred_yaw_max, p_.pred_yaw_max);
      const int64_t dl = (static_cast<int64_t>((yaw_d - st.yaw).raw()) * g_yaw + (int64_t{1} << 15)) >> 16;
      const Radians delta = clamp(Radians::from_wide_raw(dl), -kDeltaMax, kDeltaMax);
      st = model_.step(st, vehicle::Control{ax, delta}, kHostSubDt);  // steer held over the step
    }
    host_[r].x[i] = st.x;
    host_[r].y[i] = st.y;
    host_[r].v[i] = st.v_x;
    on_road = on_road && st.y - half_w >= p_.right_road_edge && st.y + half_w <= p_.left_road_edge;
    // The leaders' rectangles (host-relative X, constant speed): an overlap excludes the row.
    if (check_lead && abs(leader_.x[i] - st.x) < lx && abs(leader_.y[i] - st.y) < ly) {
      clear = false;
    }
    if (check_nv_lead && abs(nv_leader_.x[i] - st.x) < nx && abs(nv_leader_.y[i] - st.y) < ny) {
      clear = false;
    }
    before_line = before_line && (alpha < 0 ? st.y <= line : st.y >= line);
    if (keep_brake && before_line && !stop_check(p_, leader_.x[i] - st.x - lead_half_l, st.v_x - leader_.v[i])) {
      clear = false;
    }
    cost += w_q16(wh_.e, sq_q16(st.v_x - p_.v_max)) + w_q16(p_.k_c, sq_q16(ax));  // Eq. 36 + comfort
    if (alpha == 0 && sit_.leader.valid) {  // (1 - alpha^2) k_slog Gamma_slog, Eq. 27-31
      const MetersPerSecond dv = leader_.v[i] - st.v_x;  // Eq. 29
      if (dv < MetersPerSecond::zero()) {                // zeta_vlog, Eq. 31
        cost += w_q16(wh_.vlog, sq_q16(dv));
      }
      cost += w_q24(wh_.slog, inv_gap_q24(leader_.x[i] - st.x, leader_.y[i] - st.y, eps_q8_));
    }
  }
  row_ok_[r] = on_road && clear;  // strategies that leave the road or hit a leader are excluded
  host_row_cost_[r] = cost;
}

// Bimatrix row r: the pair terms, the NV's cost, and the exclusions (overlap, trigger).
void GameSolver::job_row(int r) {
  const int8_t alpha = row_alpha(r);
  const VehicleObs& h = sit_.host;
  const VehicleObs& n = sit_.neighbour;
  const uint32_t half_l = static_cast<uint32_t>(
      (((h.length > Meters::zero() ? h.length : p_.default_length) +
        (n.length > Meters::zero() ? n.length : p_.default_length)).div_int(2) + p_.overlap_margin_x).raw());
  const uint32_t half_w = static_cast<uint32_t>(
      (((h.width > Meters::zero() ? h.width : p_.default_width) +
        (n.width > Meters::zero() ? n.width : p_.default_width)).div_int(2) + p_.overlap_margin_y).raw());
  // A started change (alpha fixed != 0) is not re-decided by the trigger here: the state machine
  // alone aborts it (SPEC 4, refined in decision.cpp); its rows choose a_x under the overlap rule.
  const bool trigger_rule = !(sit_.alpha_fixed && sit_.fixed_alpha != 0);
  for (int c = 0; c < cols_; ++c) {
    bool ok = row_ok_[r];
    int64_t hc = host_row_cost_[r];
    int64_t nc = 0;
    if (ok && nv_present_) {
      const bool follows = alpha != 0 && nv_follows_host_;
      nc = nv_base_cost_[c] + (follows ? 0 : nv_lead_cost_[c]);
      for (int i = 0; i < kHorizonSamples; ++i) {
        // Raw Q16 arithmetic: host-relative X within +-8192 m + 3 s * 40 m/s, so no overflow.
        const int32_t dx = nv_[c].x[i].raw() - host_[r].x[i].raw();
        const int32_t dy = nv_[c].y[i].raw() - host_[r].y[i].raw();
        const uint32_t adx = dx < 0 ? static_cast<uint32_t>(-dx) : static_cast<uint32_t>(dx);
        const uint32_t ady = dy < 0 ? static_cast<uint32_t>(-dy) : static_cast<uint32_t>(dy);
        if (adx < half_l && ady < half_w) {
          ok = false;  // predicted overlap of the two rectangles (+ margins; yaw neglected: <= 0.12 rad)
        }
        if (alpha == 0) {
          continue;
        }
        const int32_t dv = host_[r].v[i].raw() - nv_[c].v[i].raw();  // Eq. 32 (and Eq. 29 for the NV)
        const int32_t dv2 = dv < 0 ? sq_q16(Q16::from_raw(dv)) : 0;   // zeta, Eq. 34 / 31
        const uint32_t dx2 = sq_q8(q8_of(adx));
        const uint32_t dy2 = sq_q8(q8_of(ady));
        const uint32_t inv = 0xFFFFFFFFU / (dx2 + dy2 + eps_q8_);    // Eq. 33 in Eq. 31, Q24
        hc += w_q16(wh_.vlat, dv2) + w_q24(wh_.slat, inv);           // alpha^2 k_slat Gamma_slat
        if (follows) {  // the NV's leader is the HV: Gamma_slog of the NV on the same pair
          nc += w_q16(wn_.vlog, dv2) + w_q24(wn_.slog, inv);
        }
        if (!ok || !trigger_rule) {
          continue;
        }
        // Eq. 25 along the prediction: certain outside the band [cut_lo, cut_hi) of q^a.
        const int32_t qa = power(shape_q_sq(shape_, dx2, dy2), p_.apf_a).raw();
        bool fires = qa < cut_lo_;
        if (!fires && qa < cut_hi_) {
          const int32_t closing = dx <= 0 ? -dv : dv;  // the NV behind closes when it is faster
          fires = fires_band(p_, shape_, Q16::from_raw(qa), Meters::from_raw(static_cast<int32_t>(adx)),
                             MetersPerSecond::from_raw(closing));
        }
        if (fires) {
          ok = false;
        }
      }
    }
    feasible_[r][c] = ok;
    hcost_[r][c] = Cost::from_wide_raw(hc);
    ncost_[r][c] = Cost::from_wide_raw(nc);
  }
}

// Selection key within a tie (SPEC 5): alpha = 0 first, then the smaller |a_x| of the host, then
// the smaller |a_x| of the NV, then the lower host cost. Candidates are first narrowed to those
// within tie_tolerance of the lowest host cost, so the rule is transitive.
bool GameSolver::better(int8_t a1, int ax1, Cost c1, int8_t a2, int ax2, Cost c2) const {
  if ((a1 == 0) != (a2 == 0)) {
    return a1 == 0;
  }
  const MetersPerSecond2 m1 = abs(ax_of(ax1));
  const MetersPerSecond2 m2 = abs(ax_of(ax2));
  if (m1 != m2) {
    return m1 < m2;
  }
  return c1 < c2;
}

void GameSolver::job_search() {
  Cost col_min[kMaxCols];
  Cost row_min[kMaxRows];
  for (int c = 0; c < cols_; ++c) {
    col_min[c] = Cost::max();
  }
  for (int r = 0; r < kMaxRows; ++r) {
    row_min[r] = Cost::max();
    for (int c = 0; c < cols_; ++c) {
      if (feasible_[r][c]) {
        col_min[c] = min(col_min[c], hcost_[r][c]);
        row_min[r] = min(row_min[r], ncost_[r][c]);
      }
    }
  }
  // Pure Nash equilibria (Eq. 37): no player gains more than tie_tolerance by a unilateral change
  // among the feasible cells (the tolerance makes equal costs in double equal in fixed point too).
  const auto is_nash = [&](int r, int c) {
    return feasible_[r][c] && hcost_[r][c] <= col_min[c] + p_.tie_tolerance &&
           ncost_[r][c] <= row_min[r] + p_.tie_tolerance;
  };
  Cost lowest = Cost::max();
  int count = 0;
  for (int r = 0; r < kMaxRows; ++r) {
    for (int c = 0; c < cols_; ++c) {
      if (is_nash(r, c)) {
        ++count;
        lowest = min(lowest, hcost_[r][c]);
      }
    }
  }
  int best_r = -1;
  int best_c = -1;
  for (int r = 0; r < kMaxRows; ++r) {
    for (int c = 0; c < cols_; ++c) {
      if (!is_nash(r, c) || hcost_[r][c] > lowest + p_.tie_tolerance) {
        continue;
      }
      if (best_r < 0 || better(row_alpha(r), r % kRowsPerAlpha, hcost_[r][c], row_alpha(best_r),
                               best_r % kRowsPerAlpha, hcost_[best_r][best_c]) ||
          (r == best_r && abs(ax_of(c)) < abs(ax_of(best_c)))) {
        best_r = r;
        best_c = c;
      }
    }
  }
  SolutionKind kind = SolutionKind::kNash;
  if (best_r < 0) {
    // Security strategy: min over rows of the max over the NV's feasible replies; rows without an
    // excluded cell first (an excluded reply is a risk the host cannot bound).
    kind = SolutionKind::kSecurity;
    Cost worst_of[kMaxRows];
    bool usable[kMaxRows];
    Cost lowest_worst = Cost::max();
    for (int pass = 0; pass < 2 && lowest_worst == Cost::max(); ++pass) {
      for (int r = 0; r < kMaxRows; ++r) {
        Cost worst = Cost::min();
        bool any = false;
        bool all = true;
        for (int c = 0; c < cols_; ++c) {
          if (feasible_[r][c]) {
            worst = max(worst, hcost_[r][c]);
            any = true;
          } else {
            all = false;
          }
        }
        usable[r] = row_ok_[r] && any && (pass == 1 || all);
        worst_of[r] = worst;
        if (usable[r]) {
          lowest_worst = min(lowest_worst, worst);
        }
      }
    }
    for (int r = 0; r < kMaxRows; ++r) {
      if (usable[r] && worst_of[r] <= lowest_worst + p_.tie_tolerance &&
          (best_r < 0 || better(row_alpha(r), r % kRowsPerAlpha, worst_of[r], row_alpha(best_r),
                                best_r % kRowsPerAlpha, worst_of[best_r]))) {
        best_r = r;
      }
    }
    if (best_r >= 0) {  // the NV's best reply to it (ties: smaller |a_x|)
      for (int c = 0; c < cols_; ++c) {
        if (feasible_[best_r][c] &&
            (best_c < 0 || ncost_[best_r][c] < ncost_[best_r][best_c] ||
             (ncost_[best_r][c] == ncost_[best_r][best_c] && abs(ax_of(c)) < abs(ax_of(best_c))))) {
          best_c = c;
        }
      }
    }
  }
  if (best_r < 0 || best_c < 0) {  // nothing feasible: keep the lane and brake
    result_ = GameResult{0, kAxMin, MetersPerSecond2::zero(), SolutionKind::kNone, Cost::zero(),
                         Cost::zero(), 0};
    return;
  }
  result_ = GameResult{row_alpha(best_r), ax_of(best_r % kRowsPerAlpha),
                       nv_present_ ? ax_of(best_c) : MetersPerSecond2::zero(), kind,
                       hcost_[best_r][best_c], ncost_[best_r][best_c], count};
}

}  // namespace hlad::decision
