// The game's cost evaluation (Eq. 26-36) in jobs: the NV's trajectories, the host's rows, the
// bimatrix cells; the set-up (configure, start) is in game_setup.cpp, the equilibrium search in
// equilibrium.cpp.
//
// Host prediction under alpha (mirrored by tests/reference/decision_reference.hpp): the fixed-point
// vehicle model (Heun), one 0.5 s step per sample (kHostSubsteps), a_x held, steered towards the
// lane centre of its alpha (alpha = 0: the reference lane's centre) by a cascade:
//   yaw demand  psi_d = clamp(e_y / (v' * pred_t_lat), +-pred_yaw_max),  e_y = Y_target - Y
//   steer       delta = clamp(L * (psi_d - psi) / (v' * pred_t_yaw), +-pred_delta_max)
// with v' = max(v_x, pred_v_min) and L = b_f + b_r, so that d psi/dt ~ (psi_d - psi)/pred_t_yaw and
// dY/dt ~ e_y / pred_t_lat: a 4 m change in about 4 s. In a lane-change row the target is the
// host's own Y for the first pred_lat_delay of the change (less the time it has run, in whole
// samples), for a path that leaves the lane late (docs/model.md, "Game"; shipped: 0, no delay).
// A lane-keeping row of a_x > 0 with the leader in its cost accelerates up to the speed it follows
// the leader at (the leader's, no more than keeps the safe gap behind it now, gap_rule.hpp
// safe_speed, no less than its own) and holds it.
// The NV through the model with delta = 0 and its a_x, the leader and the NV's leader at constant
// speed along X (they are not players); the three move sideways at their tracks' lateral speed
// until the next lane centre (predicted_y, docs/model.md, "Lateral speed of the tracks").
//
// Exclusions (docs/model.md, "Decision rules"): a strategy is out of the set if its prediction
// leaves the road, fires the trigger (free-choice change rows only, see job_cells), or puts the
// host's rectangle over another vehicle's: the NV's (per cell), the origin-lane leader's (every
// row) and, for alpha != 0, the target-lane leader's (the NV's leader; with no NV, the nearest
// target-lane vehicle entirely ahead of the host, which interpret_scene puts in the same slot),
// each enlarged by overlap_margin_x/_y (yaw neglected; the margin covers it). The leaders are
// predicted at constant speed, as in the cost. The overlap window along X is L_h/2 + L_l/2 + 2 m_x
// = 13 m wide: a closing of 8.3 m per 0.5 s sample (16.67 m/s) cannot step over a vehicle, one of
// 18 m (36 m/s against a stopped car) can, so a sign change of the X distance between two samples
// that are both outside the window counts as an overlap too (stepped_over).
// The safe-gap rule (docs/model.md, "Safe-gap rule"; free choice only): a lane-change row has room
// when, with the NV holding its speed (column kAxSteady) and the target-lane leader at constant
// speed, the host keeps the safe gap (gap_rule.hpp) to both at every sample where its rectangle
// reaches into the target lane and at the horizon's end, and that cell is feasible (no overlap,
// the trigger quiet). A row without room is excluded; the lane-change rule (job_search) changes
// lanes only when some row has room.
// The time-gap rule (docs/model.md, "Decision rules"; every lane-keeping row above -follow_decel): a
// row is out when at the horizon's end, the origin-lane leader still ahead in the host's lane, it
// leaves less than gap_min + follow_time_gap v and its closing speed does not bring the gap back to
// that within follow_restore_time (gap_rule.hpp keeps_time_gap).
// The pass bound (docs/model.md, "Decision rules"; a change in progress, its rows of a_x above
// -pass_decel, a leader that is itself held back): a row is out when, at a sample where the host is behind
// the origin-lane leader and its yawed rectangle within pass_clearance of the leader's sideways, the host
// could no longer stop behind it (stop_check): that leader may start its own change into it.
#include "firmware/decision/game.hpp"

#include "firmware/decision/gap_math.hpp"
#include "firmware/decision/gap_rule.hpp"
#include "firmware/decision/scene.hpp"
#include "firmware/decision/stop_check.hpp"
#include "firmware/fixed/wide.hpp"

namespace hlad::decision {
namespace {

// a^2 in Q16 for |a| <= 181 m/s (speed differences of clamped speeds, accelerations).
int32_t sq_q16(Q16 a) {
  return static_cast<int32_t>(wide::mul_round_up(a.raw(), a.raw(), 16));
}

// w * x for w, x >= 0 (weights and squares): Q16 * Q16 -> Q10 and Q16 * Q24 -> Q10, half up.
// Both factors are int32 (x_q24 <= 2^24, inv_gap_q24), so the product is one SMULL.
int64_t w_q16(Q16 w, int32_t x_q16) {
  return (static_cast<int64_t>(w.raw()) * x_q16 + (int64_t{1} << 21)) >> 22;
}
int64_t w_q24(Q16 w, uint32_t x_q24) {
  return (static_cast<int64_t>(w.raw()) * static_cast<int32_t>(x_q24) + (int64_t{1} << 29)) >> 30;
}

// Two rectangles met between two samples though neither sample overlaps: the signed distance
// along X changed sign while it was a window or more at both (a closing of two windows per 0.5 s
// sample, above 26 m/s for 13 m: the bus's limits up to 36 m/s reach it against a stopped car).
bool stepped_over(int32_t dx_before, int32_t dx_now, uint32_t window) {
  const uint32_t a = dx_before < 0 ? static_cast<uint32_t>(-dx_before) : static_cast<uint32_t>(dx_before);
  const uint32_t b = dx_now < 0 ? static_cast<uint32_t>(-dx_now) : static_cast<uint32_t>(dx_now);
  return (dx_before < 0) != (dx_now < 0) && a >= window && b >= window;
}

// Along X against one vehicle over the samples: met at a sample (inside the window), or stepped
// over since the previous one.
class PassCheck {
 public:
  PassCheck(Meters dx_start, Meters window)
      : dx_before_(dx_start.raw()), window_(static_cast<uint32_t>(window.raw())) {}
  bool met(Meters dx) {
    const int32_t d = dx.raw();
    const uint32_t a = d < 0 ? static_cast<uint32_t>(-d) : static_cast<uint32_t>(d);
    const bool m = a < window_ || stepped_over(dx_before_, d, window_);
    dx_before_ = d;
    return m;
  }

 private:
  int32_t dx_before_;
  uint32_t window_;
};

// The latest slice each job may start in: the greedy schedule at kSliceBudget run backwards from
// the last slice, for a stage 3 that skips the lane-keeping rows (skip 2) or the change rows' other
// cells (skip 4), every other job at its weight (a skipped one charges less, which only frees room).
// If every job whose latest slice is before s is done when slice s starts, the jobs left fit the
// slices left: so a slice may stop early (the spread), except before a job whose latest slice it is.
struct LatestSlices {
  uint8_t slice[GameSolver::kJobCount];
  bool fits;  // the backward schedule starts at slice 0 or later
};
constexpr LatestSlices latest_slices(int skip) {
  LatestSlices d{};
  int s = kCyclesPerSolve - 1;
  int used = 0;
  for (int j = GameSolver::kJobCount - 1; j >= 0; --j) {
    const int w = GameSolver::job_weight(j, skip);
    if (used > 0 && used + w > GameSolver::kSliceBudget) {
      --s;
      used = 0;
    }
    used += w;
    d.slice[j] = static_cast<uint8_t>(s < 0 ? 0 : s);
  }
  d.fits = s >= 0;
  return d;
}
// Before stage 3 it is not known which group it skips: the earlier of the two.
constexpr LatestSlices latest_before_stage3(LatestSlices d, const LatestSlices& other) {
  for (int j = 0; j < GameSolver::kJobsStage3; ++j) {
    d.slice[j] = d.slice[j] < other.slice[j] ? d.slice[j] : other.slice[j];
  }
  return d;
}
constexpr LatestSlices kLatestKeepSkipped = latest_before_stage3(latest_slices(2), latest_slices(4));
constexpr LatestSlices kLatestRestSkipped = latest_before_stage3(latest_slices(4), latest_slices(2));
static_assert(kLatestKeepSkipped.fits && kLatestRestSkipped.fits,
              "the backward schedule must fit kCyclesPerSolve slices");

}  // namespace

bool GameSolver::run_slice() {
  if (next_job_ >= kJobCount) {
    return true;
  }
  const int s = slices_ < kCyclesPerSolve ? slices_ : kCyclesPerSolve - 1;
  ++slices_;
  // This slice's target: what the previous solve charged beyond this one so far, spread evenly
  // over the slices left.
  const int left = charge_prev_ > charged_ ? charge_prev_ - charged_ : 0;
  const int target = charged_ + left / (kCyclesPerSolve - s);
  int used = 0;
  for (int n = 0; n < kJobCount && next_job_ < kJobCount; ++n) {  // bounded
    const int j = next_job_;
    const bool runs = job_runs(j);
    const int w = runs ? job_weight(j) : kWeightSkipped;
    if (j == kJobsStage3) {
      keep_skipped_ = !runs;  // the first lane-keeping host trajectory: the group's fate
    }
    const int latest = (keep_skipped_ ? kLatestKeepSkipped : kLatestRestSkipped).slice[j];
    if (n > 0 && (used + w > kSliceBudget || (charged_ + used >= target && latest > s))) {
      break;
    }
    used += w;
    run_job_at(j, runs);
    ++next_job_;
  }
  charged_ += used;
  if (next_job_ >= kJobCount) {
    charge_prev_ = charged_;
  }
  return next_job_ >= kJobCount;
}

bool GameSolver::run_job() {
  if (next_job_ < kJobCount) {
    run_job_at(next_job_, job_runs(next_job_));
    ++next_job_;
  }
  return next_job_ >= kJobCount;
}

// Whether job j does its work (else it clears its row): rows out of the set, and in a pruned solve
// the rows the lane-change rule does not play, are skipped. Stage 3 and 4 come after every steady
// cell, so any_room_ is final there.
bool GameSolver::job_runs(int j) const {
  const Job k = job_kind(j);
  if (k == Job::kNv || k == Job::kSearch) {
    return true;
  }
  const int r = job_row(j);
  const int8_t alpha = row_alpha(r);
  if ((r >= kRowsPerAlpha && sit_.alpha_side == 0) || (sit_.alpha_fixed && sit_.fixed_alpha != alpha)) {
    return false;  // not in the host's set
  }
  if ((k == Job::kChangeHost || k == Job::kChangeSteady) && room_settled()) {
    return false;  // the lane-change rule and the reported room no longer depend on this row
  }
  if (k == Job::kChangeRest && free_choice_ && !room_[r]) {
    return false;  // a change row without room: out, its cells cleared with the steady cell
  }
  if (k == Job::kChangeRest && rest_pruned(r)) {
    return false;  // no equilibrium and no security strategy in the row's other cells
  }
  if (!prune_ || exhaustive_) {
    return true;
  }
  const bool change = reason_ && any_room_ && !fires_now_;  // the lane-change rule (job_search)
  return k == Job::kChangeRest ? change : (k == Job::kKeepHost || k == Job::kKeepRow ? !change : true);
}

// In a pruned free choice the change rows serve the lane-change rule and the reported room
// (job_search: room = some change row has room and the trigger is quiet now; a change = the reason
// and room). The trigger firing now settles both (no room, no change); without the reason the rule
// keeps the lane whatever the room, and once one row has room the room is true: the remaining
// change rows' trajectories and steady cells change nothing that is read (docs/model.md, "Game").
bool GameSolver::room_settled() const {
  return prune_ && !exhaustive_ && (fires_now_ || (!reason_ && any_room_));
}

// The row of job j: the kChangeRest jobs take the change rows in the order of insert_rest_row.
int GameSolver::job_row(int j) const {
  return job_kind(j) == Job::kChangeRest ? rest_order_[(j - kJobsStage3) / 3] : job_index(j);
}

// runs = job_runs(j), evaluated by the caller before the job (for its weight).
void GameSolver::run_job_at(int j, bool runs) {
  if (j == kJobsStage3) {
    start_pruning();  // every steady cell is done
  }
  const Job k = job_kind(j);
  const int i = job_row(j);
  if (k == Job::kChangeSteady && !runs && rest_count_ < kRowsPerAlpha) {
    rest_order_[rest_count_++] = static_cast<int8_t>(i);  // out of the set: any place
  }
  if (!runs) {
    if (k == Job::kChangeHost || k == Job::kKeepHost) {
      row_ok_[i] = false;
      room_[i] = false;
    } else {
      clear_row(i, k == Job::kChangeRest ? col_steady_ : -1);  // the cells jobs clear the row
    }
    return;
  }
  switch (k) {
    case Job::kNv:
      job_nv(i);
      break;
    case Job::kChangeHost:
    case Job::kKeepHost:
      job_host(i);
      break;
    case Job::kChangeSteady:
      job_cells(i, true);
      any_room_ = any_room_ || room_[i];
      insert_rest_row(i);
      break;
    case Job::kKeepRow:
      job_cells(i, false);
      break;
    case Job::kChangeRest:
      job_cells(i, false);
      note_row_bounds(i);
      break;
    case Job::kSearch:
      job_search();
      break;
  }
}

// Pruning (docs/model.md, "Game"). When the change rows are the played ones (a free choice that
// changes lanes, or a change in progress), every host cost of row r is at least its row-only cost
// host_row_cost_[r] (the pair terms are sums of non-negative weights times squares and inverse
// gaps). So once that bound B_r is above col_ub_[c] + tie_tolerance for every column c, where
// col_ub_[c] is the lowest feasible host cost of column c over the rows evaluated so far, no cell of
// row r is a Nash equilibrium (Eq. 37: the host gains more than the tolerance in its column), and
// no cell of it lowers a column's minimum, so the other rows' equilibria stay as they are; the NV's
// best replies are per row. If the bound is also above sec_ub_ + tie_tolerance (the lowest worst
// host cost of an evaluated row whose cells are all feasible), the security strategy's first pass
// has that row, and row r's worst cost is above it by more than the tolerance: row r is not the
// security strategy either. Its other cells are then not evaluated (cleared, as an excluded cell):
// the result, the count of equilibria included, is the exhaustive search's. The rows run in order
// of B_r, so the pruned ones are the last; the steady cells (stage 2) give col_ub_ its first value.

// Row r into the order of the kChangeRest jobs by its bound (after its steady cell; stable).
void GameSolver::insert_rest_row(int r) {
  if (rest_count_ >= kRowsPerAlpha) {
    return;  // one per change row and solve (start resets the count)
  }
  int m = rest_count_++;
  for (; m > 0 && host_row_cost_[rest_order_[m - 1]] > host_row_cost_[r]; --m) {  // bounded by 13
    rest_order_[m] = rest_order_[m - 1];
  }
  rest_order_[m] = static_cast<int8_t>(r);
  if (feasible_[r][col_steady_]) {
    col_ub_[col_steady_] = min(col_ub_[col_steady_], hcost_[r][col_steady_]);
  }
}

// Whether the change rows are played and pruned (at the first job of stage 3; O(1): the job may be a
// skipped one). Until a row's other cells are evaluated prune_above_ stays Cost::max().
void GameSolver::start_pruning() {
  const bool change_played =
      sit_.alpha_fixed ? sit_.fixed_alpha != 0 : (prune_ && reason_ && any_room_ && !fires_now_);
  const bool weights_non_negative = wh_.vlat >= Q16::zero() && wh_.slat >= Q16::zero();
  pruning_ = !exhaustive_ && nv_present_ && sit_.alpha_side != 0 && change_played && weights_non_negative &&
             rest_count_ == kRowsPerAlpha;
}

// O(1) (a skipped job charges kWeightSkipped): prune_above_ is the largest of the bounds plus tol.
bool GameSolver::rest_pruned(int r) const {
  return pruning_ && Cost::from_wide_raw(host_row_cost_[r]) > prune_above_;
}

void GameSolver::update_prune_above() {
  Cost most = sec_ub_;
  for (int c = 0; c < cols_; ++c) {
    most = max(most, col_ub_[c]);
  }
  prune_above_ = most + p_.tie_tolerance;  // saturated: Cost::max() prunes nothing
}

// The bounds after change row r's cells are evaluated.
void GameSolver::note_row_bounds(int r) {
  if (!pruning_) {
    return;
  }
  Cost worst = Cost::min();
  bool all = row_ok_[r];
  for (int c = 0; c < cols_; ++c) {
    if (feasible_[r][c]) {
      col_ub_[c] = min(col_ub_[c], hcost_[r][c]);
      worst = max(worst, hcost_[r][c]);
    } else {
      all = false;
    }
  }
  if (all) {
    sec_ub_ = min(sec_ub_, worst);
  }
  update_prune_above();
}

// Row r's cells out (not feasible, costs 0), but column c_skip (-1: none).
void GameSolver::clear_row(int r, int c_skip) {
  for (int c = 0; c < kMaxCols; ++c) {
    if (c != c_skip) {
      feasible_[r][c] = false;
      hcost_[r][c] = Cost::zero();
      ncost_[r][c] = Cost::zero();
    }
  }
}

const GameResult& GameSolver::solve(const Situation& s) {
  start(s);
  for (int i = 0; i < kJobCount && !run_slice(); ++i) {  // bounded: one job at least per slice
  }
  return result_;
}

const GameResult& GameSolver::solve_exhaustive(const Situation& s) {
  start_exhaustive(s);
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
  const int64_t comfort = w_q16(p_.k_c, sq_q16(ax));  // a_x is held: the same at every sample
  vehicle::State run[kHorizonSamples];
  model_.predict_straight(st, ax, kSampleDt, nv_sc_, kHorizonSamples,
                          run);  // delta = 0: the yaw stays (Eq. 2-3)
  for (int i = 0; i < kHorizonSamples; ++i) {
    st = run[i];
    nv_[c].x[i] = st.x;
    nv_[c].y[i] = st.y + (nv_y_[i] - n.y);  // its lateral motion on top of the model's (yaw held)
    nv_[c].v[i] = st.v_x;
    base += w_q16(wn_.e, sq_q16(st.v_x - p_.v_max)) + comfort;  // Eq. 36 + comfort
    if (sit_.nv_leader.valid) {                                 // Eq. 28-31 with the NV's own leader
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

// The predictor's steering for one step towards y_target (the cascade of the file comment). Its
// two quotients by v' go through one 32-bit UDIV (v' >= pred_v_min >= 1 m/s keeps 1/v' <= 1 in
// Q16) and products (SMULL): no 64-bit division on the M4.
Radians GameSolver::predictor_steer(const vehicle::State& st, Meters y_target) const {
  const MetersPerSecond v_eff = max(st.v_x, p_.pred_v_min);
  const int64_t inv_v = 0xFFFFFFFFU / static_cast<uint32_t>(v_eff.raw());           // Q16
  const int64_t g_lat = wide::mul_round_up(inv_v, p_.pred_inv_t_lat.raw(), 16);     // Q16
  const int64_t g_yaw = wide::mul_round_up(inv_v, p_.pred_l_over_t_yaw.raw(), 16);  // Q16
  // The lateral speed bound: e_y clamped to pred_v_lat_max * pred_t_lat before the quotient.
  const Meters e_y = clamp(y_target - st.y, -p_.pred_e_lat_max, p_.pred_e_lat_max);
  const int64_t yd = wide::mul_round_up(e_y.raw(), g_lat, 8);  // Q24
  const Radians yaw_d = clamp(Radians::from_wide_raw(yd), -p_.pred_yaw_max, p_.pred_yaw_max);
  const int64_t dl = wide::mul_round_up((yaw_d - st.yaw).raw(), g_yaw, 16);
  return clamp(Radians::from_wide_raw(dl), -p_.pred_delta_max, p_.pred_delta_max);
}

// The host's row-only cost at sample i of its trajectory.
// comfort: the comfort term of the row's a_x (held over the horizon).
int64_t GameSolver::host_sample_cost(int8_t alpha, int64_t comfort, const vehicle::State& st, int i) const {
  int64_t cost = w_q16(wh_.e, sq_q16(st.v_x - p_.v_max)) + comfort;  // Eq. 36 + comfort
  if (alpha == 0 && leader_counts_) {                  // (1 - alpha^2) k_slog Gamma_slog, Eq. 27-31
    const MetersPerSecond dv = leader_.v[i] - st.v_x;  // Eq. 29
    if (dv < MetersPerSecond::zero()) {                // zeta_vlog, Eq. 31
      cost += w_q16(wh_.vlog, sq_q16(dv));
    }
    cost += w_q24(wh_.slog, inv_gap_q24(leader_.x[i] - st.x, leader_.y[i] - st.y, eps_q8_));
  }
  return cost;
}

// Host trajectory of row r, its row-only costs and its exclusions.
void GameSolver::job_host(int r) {
  room_[r] = false;  // a change row's steady cell decides it
  const int8_t alpha = row_alpha(r);
  const bool in_set =
      (r < kRowsPerAlpha || sit_.alpha_side != 0) && (!sit_.alpha_fixed || sit_.fixed_alpha == alpha);
  row_ok_[r] = in_set;
  if (!in_set) {
    return;
  }
  const MetersPerSecond2 ax = ax_of(r % kRowsPerAlpha);
  host_trajectory(r, alpha, ax);
  row_ok_[r] = host_row_clear(r, alpha, ax);  // strategies that leave the road or hit a leader are out
}

// Row r's predicted samples (position, speed, the yawed rectangle's extra half width) and its
// row-only cost.
void GameSolver::host_trajectory(int r, int8_t alpha, MetersPerSecond2 ax) {
  const VehicleObs& h = sit_.host;
  const Meters y_goal = sit_.y_lane - p_.lanes.lane_width.mul_int(alpha);  // alpha = -1: left, +Y
  const Meters half_l = length_of(p_, h).div_int(2);
  vehicle::State st{h.v_x, h.yaw, h.x, h.y};
  Radians sc_yaw = st.yaw;
  fx::SinCos sc = host_sc_;
  const int group = alpha != 0 ? 1 : 0;
  vehicle::StepStart part{};
  int64_t cost = 0;
  const int64_t comfort = w_q16(p_.k_c, sq_q16(ax));
  // A lane-keeping row that accelerates heads for the speed it follows the leader at (start) and no
  // further, as the speed governor holds v_max (docs/model.md, "Game").
  const bool capped = alpha == 0 && v_follow_ < p_.v_max && ax > MetersPerSecond2::zero();
  const MetersPerSecond v_cap = v_follow_;
  for (int i = 0; i < kHorizonSamples; ++i) {
    const Meters y_target = alpha != 0 && i < lat_hold_ ? h.y : y_goal;  // the lateral start delay
    for (int k = 0; k < kHostSubsteps; ++k) {                            // steer held over the step
      if (st.yaw != sc_yaw) {  // sin and cos of the yaw again only when it moved
        sc_yaw = st.yaw;
        sc = fx::sincos(st.yaw);
      }
      // The first step of every row of an alpha starts from the same state towards the same target:
      // its steer and the part of the step without a_x are the same, evaluated once per solve.
      const bool first = i == 0 && k == 0;
      if (!first || !first_ok_[group]) {
        part = model_.start(st, predictor_steer(st, y_target), kHostSubDt, sc);
      }
      if (first && !first_ok_[group]) {
        first_[group] = part;
        first_ok_[group] = true;
      }
      // a_x up to the cap within the step, (v_cap - v) / kHostSubDt: the model's v_x_max clamp alike
      const MetersPerSecond2 ax_step = capped ? min(ax, (v_cap - st.v_x).mul_int(2 * kHostSubsteps)) : ax;
      st = model_.finish(st, first ? first_[group] : part, ax_step, kHostSubDt);
    }
    host_[r].x[i] = st.x;
    host_[r].y[i] = st.y;
    host_[r].v[i] = st.v_x;
    // The host's yawed rectangle reaches (L/2)|psi| further sideways (|sin psi| <= |psi|).
    host_ext_[r][i] = mul<Meters>(half_l, abs(st.yaw));
    cost += host_sample_cost(alpha, comfort, st, i);
  }
  host_row_cost_[r] = cost;
}

// Row r's exclusions along its samples: off the road, into a leader (at a sample or stepped over
// since the last one), the pass bound, the target-lane leader's safe gap; and the samples the
// safe-gap rule checks.
bool GameSolver::host_row_clear(int r, int8_t alpha, MetersPerSecond2 ax) {
  const VehicleObs& h = sit_.host;
  const Track& hr = host_[r];
  const Meters half_w = width_of(p_, h).div_int(2);
  // The leaders' overlap windows; the NV's leader counts only in the lane-change rows (it is ahead
  // of the host in the target lane, or ahead of the NV).
  const bool check_lead = sit_.leader.valid;
  const bool check_nv_lead = alpha != 0 && sit_.nv_leader.valid && sit_.alpha_side != 0;
  const Meters lx = window_x(p_, h, sit_.leader), ly = window_y(p_, h, sit_.leader);
  const Meters nx = window_x(p_, h, sit_.nv_leader), ny = window_y(p_, h, sit_.nv_leader);
  // The safe-gap rule's samples: the host's rectangle reaches past the lane line, or the last one.
  const bool gap_rule = alpha != 0 && free_choice_;
  const Meters line = sit_.y_lane - p_.lanes.lane_width.div_int(2).mul_int(alpha);
  const Meters nv_lead_half_l = nx - p_.overlap_margin_x;
  // The pass bound's scope: a row above -pass_decel of a change in progress past a leader that may
  // change lanes itself.
  const bool pass_bound =
      alpha != 0 && sit_.alpha_fixed && sit_.leader_may_change && check_lead && ax > -p_.pass_decel;
  uint8_t gap_samples = 0;
  bool clear = true, meets_leader = false, on_road = true;
  PassCheck lead_pass(sit_.leader.x - h.x, lx), nv_lead_pass(sit_.nv_leader.x - h.x, nx);
  for (int i = 0; i < kHorizonSamples; ++i) {
    const Meters ext = host_ext_[r][i];
    const Meters reach = half_w + ext;
    on_road = on_road && hr.y[i] - reach >= p_.lanes.right_edge && hr.y[i] + reach <= p_.lanes.left_edge;
    const bool l_over = lead_pass.met(leader_.x[i] - hr.x[i]);
    const bool n_over = nv_lead_pass.met(nv_leader_.x[i] - hr.x[i]);
    if (check_lead && l_over && abs(leader_.y[i] - hr.y[i]) < ly + ext) {
      clear = false;
      meets_leader = true;
    }
    if (check_nv_lead && n_over && abs(nv_leader_.y[i] - hr.y[i]) < ny + ext) {
      clear = false;
    }
    if (pass_bound && !pass_bound_holds(r, i)) {
      clear = false;  // a leader that moves over now could no longer be avoided
    }
    const bool in_target = alpha < 0 ? hr.y[i] + reach > line : hr.y[i] - reach < line;
    if (gap_rule && (in_target || i == kHorizonSamples - 1)) {
      gap_samples = static_cast<uint8_t>(gap_samples | (1U << i));
      if (check_nv_lead &&
          !gap_safe(p_, hr.x[i], hr.v[i], nv_leader_.x[i], nv_leader_.v[i], nv_lead_half_l)) {
        clear = false;  // the target-lane leader ahead: the host is the rear vehicle
      }
    }
  }
  if (alpha == 0 && check_lead && ax > -p_.follow_decel && !time_gap_holds(r)) {
    clear = false;  // it would follow inside the time gap and not open it
  }
  // No swerve past the leader (free choice): a change row faster than one that meets the origin-lane
  // leader passes it only by moving over sooner, which is the predictor's lateral speed growing with
  // v, not a driver's way; it is out too (rows run in order of a_x).
  if (gap_rule) {
    clear = clear && !leader_met_below_;
    leader_met_below_ = leader_met_below_ || meets_leader;
  }
  gap_samples_[r] = gap_samples;
  return on_road && clear;
}

// The pass bound at row r's sample i: behind the leader and within pass_clearance of its rectangle
// sideways (with the host's yawed extra half width), the host can still stop behind it.
bool GameSolver::pass_bound_holds(int r, int i) const {
  const VehicleObs& h = sit_.host;
  const Track& hr = host_[r];
  const Meters gap = leader_.x[i] - hr.x[i] - leader_half_lengths_;
  const Meters reach =
      (width_of(p_, h) + width_of(p_, sit_.leader)).div_int(2) + host_ext_[r][i] + p_.pass_clearance;
  return gap < Meters::zero() || abs(leader_.y[i] - hr.y[i]) >= reach ||
         stop_check(p_, gap, hr.v[i] - leader_.v[i]);
}

// The time-gap rule at row r's horizon end, while the leader is still ahead in the host's lane.
bool GameSolver::time_gap_holds(int r) const {
  const VehicleObs& h = sit_.host;
  const Track& hr = host_[r];
  const int i = kHorizonSamples - 1;
  const Meters dx = leader_.x[i] - hr.x[i];
  if (dx <= Meters::zero() || abs(leader_.y[i] - hr.y[i]) >= window_y(p_, h, sit_.leader) + host_ext_[r][i]) {
    return true;
  }
  const Meters gap = dx - leader_half_lengths_;
  return keeps_time_gap(p_, gap, hr.v[i], leader_.v[i]);
}

// Eq. 25 along the prediction at one sample (dx, dv raw Q16, the NV minus the host; dx2, dy2 the
// squared distances in Q8): certain outside the band [cut_lo, cut_hi) of q^a.
bool GameSolver::trigger_fires(uint32_t dx2, uint32_t dy2, int32_t dx, int32_t dv) const {
  const int32_t qa = apf_power(apf_q_sq(shape_, dx2, dy2), p_.apf_a).raw();
  if (qa < cut_lo_ || qa >= cut_hi_) {
    return qa < cut_lo_;
  }
  const uint32_t adx = dx < 0 ? static_cast<uint32_t>(-dx) : static_cast<uint32_t>(dx);
  const int32_t closing = dx <= 0 ? -dv : dv;  // the NV behind closes when it is faster
  return apf_fires_band(p_, shape_, Q16::from_raw(qa), Meters::from_raw(static_cast<int32_t>(adx)),
                        MetersPerSecond::from_raw(closing));
}

// Bimatrix row r: the pair terms, the NV's cost, and the exclusions (overlap, trigger). A cell's
// loop ends at its first exclusion: an excluded cell's costs are not evaluated (0), nothing reads
// them (the equilibrium, the security strategy and the safe-gap rule use feasible cells only).
// steady_only: a change row's steady cell and its room (a change row without room is out: its
// cells are cleared); else the other cells (a lane-keeping row: all).
void GameSolver::job_cells(int r, bool steady_only) {
  const int8_t alpha = row_alpha(r);
  const VehicleObs& h = sit_.host;
  const VehicleObs& n = sit_.neighbour;
  const Meters half_l_sum = (length_of(p_, h) + length_of(p_, n)).div_int(2);
  const uint32_t half_l = static_cast<uint32_t>((half_l_sum + p_.overlap_margin_x).raw());
  const uint32_t half_w =
      static_cast<uint32_t>(((width_of(p_, h) + width_of(p_, n)).div_int(2) + p_.overlap_margin_y).raw());
  // A started change (alpha fixed != 0) is not re-decided by the trigger or the safe-gap rule here:
  // the state machine alone aborts it (decision.cpp); its rows choose a_x under the overlap rule.
  const bool trigger_rule = free_choice_;
  const bool follows = alpha != 0 && nv_follows_host_;
  const Track& hr = host_[r];
  // The overlap window across per sample: the margins and the host's yaw (host_ext_).
  uint32_t half_w_at[kHorizonSamples];
  for (int i = 0; i < kHorizonSamples; ++i) {
    half_w_at[i] = half_w + static_cast<uint32_t>(host_ext_[r][i].raw());
  }
  const uint32_t gap_samples = trigger_rule ? gap_samples_[r] : 0U;
  const Weights wh = wh_;
  const Weights wn = wn_;
  bool nv_gap_ok = true;  // the safe-gap rule against the NV holding its speed
  for (int c = 0; c < cols_; ++c) {
    if (steady_only ? c != col_steady_ : (alpha != 0 && c == col_steady_)) {
      continue;
    }
    bool ok = row_ok_[r];
    int64_t hc = host_row_cost_[r];
    int64_t nc = nv_present_ ? nv_base_cost_[c] + (follows ? 0 : nv_lead_cost_[c]) : 0;
    const Track& nvt = nv_[c];
    const uint32_t gap_here = c == col_steady_ ? gap_samples : 0U;
    int32_t dx_before = (n.x - h.x).raw();  // along X at the last sample (at the start: now)
    for (int i = 0; ok && nv_present_ && i < kHorizonSamples; ++i) {
      // Raw Q16 arithmetic: host-relative X within +-8192 m + 3 s * 40 m/s, so no overflow.
      const int32_t dx = nvt.x[i].raw() - hr.x[i].raw();
      const int32_t dy = nvt.y[i].raw() - hr.y[i].raw();
      const uint32_t adx = dx < 0 ? static_cast<uint32_t>(-dx) : static_cast<uint32_t>(dx);
      const uint32_t ady = dy < 0 ? static_cast<uint32_t>(-dy) : static_cast<uint32_t>(dy);
      const bool x_over = adx < half_l || stepped_over(dx_before, dx, half_l);
      dx_before = dx;
      if (x_over && ady < half_w_at[i]) {
        ok = false;  // predicted overlap of the two rectangles (+ margins, the host's yaw)
        break;
      }
      if (alpha == 0) {
        continue;
      }
      if (((gap_here >> i) & 1U) != 0 && !gap_safe(p_, hr.x[i], hr.v[i], nvt.x[i], nvt.v[i], half_l_sum)) {
        nv_gap_ok = false;
      }
      const int32_t dv = hr.v[i].raw() - nvt.v[i].raw();           // Eq. 33 (and Eq. 29 for the NV)
      const int32_t dv2 = dv < 0 ? sq_q16(Q16::from_raw(dv)) : 0;  // zeta, Eq. 35 / 31
      const uint32_t dx2 = sq_q8(q8_of(adx));
      const uint32_t dy2 = sq_q8(q8_of(ady));
      const uint32_t inv = inv_gap_q24(dx2, dy2, eps_q8_);  // Eq. 34 in Eq. 32, Q24
      hc += w_q16(wh.vlat, dv2) + w_q24(wh.slat, inv);      // alpha^2 k_slat Gamma_slat
      if (follows) {  // the NV's leader is the HV: Gamma_slog of the NV on the same pair
        nc += w_q16(wn.vlog, dv2) + w_q24(wn.slog, inv);
      }
      if (!trigger_rule) {
        continue;
      }
      if (trigger_fires(dx2, dy2, dx, dv)) {
        ok = false;
      }
    }
    feasible_[r][c] = ok;
    hcost_[r][c] = ok ? Cost::from_wide_raw(hc) : Cost::zero();
    ncost_[r][c] = ok ? Cost::from_wide_raw(nc) : Cost::zero();
  }
  if (!steady_only) {
    return;
  }
  // The safe-gap rule: a free-choice lane-change row without room is out of the set.
  room_[r] = alpha != 0 && trigger_rule && row_ok_[r] && feasible_[r][col_steady_] && nv_gap_ok;
  if (alpha != 0 && trigger_rule && !room_[r]) {
    clear_row(r, -1);
  }
}

}  // namespace hlad::decision
