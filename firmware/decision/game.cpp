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
#include "firmware/decision/decision.hpp"

#include "firmware/fixed/fixmath.hpp"

namespace hlad::decision {
namespace {

using fixed_detail::shift_right_round;

constexpr Radians kDeltaMax = Radians::from_double(0.5);  // model validity, as the supervisor's bound
constexpr Q16 kQMax = Q16::from_double(16.0);              // q beyond: exp(-q^a) is 0 in Q30
constexpr Q16 kLogMargin = Q16::from_raw(256);             // 0.004: fast trigger paths stay exact

// a^2 in Q16 on 64 bits (no overflow for any Q16 a); the square is >= 0, so round half up.
int64_t sq_q16(Q16 a) {
  const int64_t r = a.raw();
  return (r * r + (int64_t{1} << 15)) >> 16;
}

// 1 / (dx^2 + dy^2 + eps) in Q30; eps >= 1 m^2 keeps it <= 1 (Eq. 28/31 with Eq. 30/33).
int64_t inv_gap_q30(Meters dx, Meters dy, Q16 eps) {
  const int64_t s2 = sq_q16(dx) + sq_q16(dy) + eps.raw();
  return ((int64_t{1} << 46) + s2 / 2) / s2;
}

// w * x for w, x >= 0 (weights and squares): Q16 * Q16 -> Q10 and Q16 * Q30 -> Q10, half up.
int64_t w_q16(Q16 w, int64_t x_q16) { return (w.raw() * x_q16 + (int64_t{1} << 21)) >> 22; }
int64_t w_q30(Q16 w, int64_t x_q30) { return (w.raw() * x_q30 + (int64_t{1} << 35)) >> 36; }

Q16 clamp01(Q16 k) { return clamp(k, Q16::zero(), Q16::one()); }

Q16 power(Q16 q, int a) {
  Q16 r = q;
  for (int i = 1; i < a && i < 4; ++i) {  // bounded: a <= 4
    r = r * q;
  }
  return r;
}

Q16 shape_q(const ApfShape& s, Meters dx, Meters dy) {
  const int64_t q = shift_right_round(sq_q16(dx) * s.inv_2sx2_q30 + sq_q16(dy) * s.inv_2sy2_q30, 30);
  return min(Q16::from_wide_raw(q), kQMax);
}

Meters sx_of(const Params& p, Q16 e_kappa, Meters length) {
  return p.apf_b_x * e_kappa * length;  // sigma_x = b_x e^kappa L (Eq. 22)
}

int64_t inv_2s2_q30(Meters s) {
  const int64_t s2 = sq_q16(s);  // Q16
  const int64_t den = 2 * (s2 > 0 ? s2 : 1);
  return ((int64_t{1} << 46) + den / 2) / den;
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
  if (closing <= MetersPerSecond::zero()) {
    return p.ttc_max;  // not closing: capped (SPEC 4)
  }
  return min(abs(x_nv - x_host) / closing, p.ttc_max);
}

Q16 apf_field(const Params& p, const ApfShape& s, Meters dx, Meters dy, Seconds ttc) {
  const Q16 qa = power(shape_q(s, dx, dy), p.apf_a);
  const UnitInterval e = fx::exp<UnitInterval>(-qa);
  const Seconds t = ttc + p.apf_eps;
  const Q16 lambda = s.lam_num / (t * t);  // Eq. 23
  return mul<Q16>(lambda, e);              // Eq. 22
}

bool apf_fires(const Params& p, const ApfShape& s, Meters dx, Meters dy, Seconds ttc) {
  const Q16 qa = power(shape_q(s, dx, dy), p.apf_a);
  // ln(field / Y_sf) = ln(lambda0/Y_sf) + kappa - 2 ln(TTC + eps) - q^a: certain outside the band.
  if (qa >= p.apf_log_cut + s.kappa + kLogMargin) {
    return false;
  }
  if (qa + kLogMargin < p.apf_log_sure + s.kappa) {
    return true;
  }
  return apf_field(p, s, dx, dy, ttc) > p.apf_y_sf;  // Eq. 25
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
    for (int i = 0; i < kMaxObjects; ++i) {  // NV: closest longitudinally, ahead or behind
      if (lanes[i] == lane &&
          (ss.nv_index < 0 || abs(objects[i].x - ego.x) < abs(objects[ss.nv_index].x - ego.x))) {
        ss.nv_index = static_cast<int8_t>(i);
      }
    }
    if (ss.nv_index < 0) {
      continue;
    }
    const Meters x_nv = objects[ss.nv_index].x;
    for (int i = 0; i < kMaxObjects; ++i) {  // the NV's leader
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
  model_.configure(p.vehicle);
  next_job_ = kJobCount;
  started_ = false;
}

void GameSolver::start(const Situation& s) {
  sit_ = s;
  const VehicleObs& h = sit_.host;
  sit_.host.v_x = clamp(h.v_x, MetersPerSecond::zero(), p_.v_max);
  nv_present_ = s.neighbour.valid && s.alpha_side != 0;
  cols_ = nv_present_ ? kMaxCols : 1;
  nv_follows_host_ = nv_present_ && h.x >= s.neighbour.x;  // the NV's leader is the HV if ahead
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
  }
  // Leader and the NV's leader: constant speed along X.
  for (int i = 0; i < kHorizonSamples; ++i) {
    const Seconds t = fixed_cast<Seconds>(kSampleDt.mul_int(i + 1));
    leader_.x[i] = s.leader.x + s.leader.v_x * t;
    leader_.y[i] = s.leader.y;
    leader_.v[i] = s.leader.v_x;
    nv_leader_.x[i] = s.nv_leader.x + s.nv_leader.v_x * t;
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
      lead += w_q30(wn_.slog, inv_gap_q30(nv_leader_.x[i] - st.x, nv_leader_.y[i] - st.y, p_.eps_gap));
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
  const Meters wheelbase = p_.vehicle.b_f + p_.vehicle.b_r;
  const Meters half_w = (h.width > Meters::zero() ? h.width : p_.default_width).div_int(2);
  vehicle::State st{h.v_x, h.yaw, h.x, h.y};
  int64_t cost = 0;
  bool on_road = true;
  for (int i = 0; i < kHorizonSamples; ++i) {
    for (int k = 0; k < kHostSubsteps; ++k) {
      const MetersPerSecond v_eff = max(st.v_x, p_.pred_v_min);
      const Radians yaw_d = clamp(div<Radians>(y_target - st.y, v_eff * p_.pred_t_lat),
                                  -p_.pred_yaw_max, p_.pred_yaw_max);
      const Radians delta = clamp(div<Radians>(mul<Radians>(wheelbase, yaw_d - st.yaw),
                                               v_eff * p_.pred_t_yaw),
                                  -kDeltaMax, kDeltaMax);
      st = model_.step(st, vehicle::Control{ax, delta}, kHostSubDt);  // steer held over the step
    }
    host_[r].x[i] = st.x;
    host_[r].y[i] = st.y;
    host_[r].v[i] = st.v_x;
    on_road = on_road && st.y - half_w >= p_.right_road_edge && st.y + half_w <= p_.left_road_edge;
    cost += w_q16(wh_.e, sq_q16(st.v_x - p_.v_max)) + w_q16(p_.k_c, sq_q16(ax));  // Eq. 36 + comfort
    if (alpha == 0 && sit_.leader.valid) {  // (1 - alpha^2) k_slog Gamma_slog, Eq. 27-31
      const MetersPerSecond dv = leader_.v[i] - st.v_x;  // Eq. 29
      if (dv < MetersPerSecond::zero()) {                // zeta_vlog, Eq. 31
        cost += w_q16(wh_.vlog, sq_q16(dv));
      }
      cost += w_q30(wh_.slog, inv_gap_q30(leader_.x[i] - st.x, leader_.y[i] - st.y, p_.eps_gap));
    }
  }
  row_ok_[r] = on_road;  // strategies that leave the road are excluded
  host_row_cost_[r] = cost;
}

// Bimatrix row r: the pair terms, the NV's cost, and the exclusions (overlap, trigger).
void GameSolver::job_row(int r) {
  const int8_t alpha = row_alpha(r);
  const VehicleObs& h = sit_.host;
  const VehicleObs& n = sit_.neighbour;
  const Meters half_l = ((h.length > Meters::zero() ? h.length : p_.default_length) +
                         (n.length > Meters::zero() ? n.length : p_.default_length)).div_int(2);
  const Meters half_w = ((h.width > Meters::zero() ? h.width : p_.default_width) +
                         (n.width > Meters::zero() ? n.width : p_.default_width)).div_int(2);
  for (int c = 0; c < cols_; ++c) {
    bool ok = row_ok_[r];
    int64_t hc = host_row_cost_[r];
    int64_t nc = 0;
    if (ok && nv_present_) {
      const bool follows = alpha != 0 && nv_follows_host_;
      nc = nv_base_cost_[c] + (follows ? 0 : nv_lead_cost_[c]);
      for (int i = 0; i < kHorizonSamples; ++i) {
        const Meters dx = nv_[c].x[i] - host_[r].x[i];
        const Meters dy = nv_[c].y[i] - host_[r].y[i];
        if (abs(dx) < half_l && abs(dy) < half_w) {
          ok = false;  // predicted overlap of the two rectangles (yaw neglected: <= 0.12 rad)
        }
        if (alpha == 0) {
          continue;
        }
        const MetersPerSecond dv = host_[r].v[i] - nv_[c].v[i];  // Eq. 32 (and Eq. 29 for the NV)
        const int64_t dv2 = dv < MetersPerSecond::zero() ? sq_q16(dv) : 0;  // zeta, Eq. 34 / 31
        const int64_t inv = inv_gap_q30(dx, dy, p_.eps_gap);                // Eq. 33 in Eq. 31
        hc += w_q16(wh_.vlat, dv2) + w_q30(wh_.slat, inv);                  // alpha^2 k_slat Gamma_slat
        if (follows) {  // the NV's leader is the HV: Gamma_slog of the NV on the same pair
          nc += w_q16(wn_.vlog, dv2) + w_q30(wn_.slog, inv);
        }
        if (ok && apf_fires(p_, shape_, host_[r].x[i] - nv_[c].x[i], host_[r].y[i] - nv_[c].y[i],
                            apf_ttc(p_, host_[r].x[i], host_[r].v[i], nv_[c].x[i], nv_[c].v[i]))) {
          ok = false;  // Eq. 25 along the prediction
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
