// The discrete dynamic game between the host (HV) and the neighbour in the target lane (NV)
// (Eq. 26-39; docs/model.md, "Cost" and "Game"), resumable in slices so that one solve spreads over
// kCyclesPerSolve 10 ms cycles.
#pragma once

#include <cstdint>

#include "firmware/decision/apf.hpp"
#include "firmware/decision/params.hpp"
#include "firmware/decision/vehicle_obs.hpp"
#include "firmware/vehicle/vehicle_model.hpp"

namespace hlad::decision {

// What the game needs: the host and the three other vehicles that enter its costs.
struct Situation {
  VehicleObs host;    // host kappa in host.kappa
  VehicleObs leader;  // host's leader in the reference lane (valid = false: none)
  // NV: the closest target-lane vehicle not entirely ahead of the host (behind or alongside; the
  // game's 2nd player, interpret_scene). A vehicle entirely ahead is the target-lane leader (LV).
  VehicleObs neighbour;
  VehicleObs nv_leader;  // the NV's own leader; without an NV, the target-lane leader
  // The target lane's pace (SideScene::pace_index): the slowest vehicle bound for it ahead of
  // nv_leader within the reason's range; it enters the reason's offer only (invalid: none).
  VehicleObs lane_pace;
  Meters y_lane;  // centre of the reference lane (alpha is relative to it)
  // The lane-change direction the game considers: -1 (left) or +1 (right); 0 = none (only lane
  // keeping); the side is chosen before the game (choose_side, scene.hpp).
  int8_t alpha_side;
  // A keep-right return is due (alpha_side = +1): it is the lane-change reason in place of a
  // leader that holds the host back (docs/model.md, "Decision rules").
  bool return_right;
  // true: only the rows of fixed_alpha (0 or alpha_side) are in the host's set: a change in
  // progress (a_x only), an abort or an inhibited / triggered start (lane keeping only).
  bool alpha_fixed;
  int8_t fixed_alpha;
  // How long the change in progress has run (0 in a free choice): the predictor's lateral start
  // delay counts from the change's start (docs/model.md, "Game").
  Seconds lc_elapsed;
  // The leader is itself held back by the next vehicle ahead in its lane (leader_may_change,
  // scene.hpp): it may change lanes too, so the pass bound applies to a change in progress.
  bool leader_may_change;
  // The side lane the leader is changing from or to, or came from within lc_leave_hold (leader_leaves,
  // kept by the decider; 0: none): that lane offers at most the leader's speed (side_offer).
  int8_t leader_side;
  // Patience: the same leader has been within the reason's range at v_max - lc_patience_dv or slower
  // for lc_patience_time (kept by the decider): it is a reason, and the lane must gain lc_patience_dv.
  bool patient;
};

enum class SolutionKind : uint8_t { kNone = 0, kNash = 1, kSecurity = 2 };

struct GameResult {
  int8_t alpha;
  MetersPerSecond2 hv_ax;
  MetersPerSecond2 nv_ax;
  SolutionKind kind;
  Cost hv_cost;
  Cost nv_cost;
  int nash_count;
  // The lane-change rule of a free choice (docs/model.md, "Decision rules"): the origin-lane leader
  // holds the host back (reason), and the target lane has room for some lane-change row by the
  // safe-gap rule with the trigger quiet (room). alpha != 0 exactly when both hold.
  bool reason;
  bool room;
};

// Rows: r < kRowsPerAlpha is alpha = 0 with a_x = ax_of(r); r >= kRowsPerAlpha is alpha_side with
// a_x = ax_of(r - kRowsPerAlpha). Columns: the NV's a_x = ax_of(c) (one column when no NV).
// In a free choice (alpha not fixed) the lane-change rule picks the alpha and the game is solved
// over that alpha's rows: the host's a_x and the NV's reply (docs/model.md, "Decision rules").
class GameSolver {
 public:
  // Work items of one solve, in order (a row needs only its own host trajectory and the NV's):
  //   1. one NV trajectory (+ its own-leader cost) per column;
  //   2. per a_x (ascending: the no-swerve rule reads the lower rows), the lane-change row's host
  //      trajectory, then its steady cell (the NV at constant speed: feasibility and the safe-gap
  //      rule, so the row's room is known);
  //   3. per a_x, the lane-keeping row's host trajectory, its bimatrix row, and the lane-change
  //      row's other cells (interleaved: one of the two is played, the slices stay even);
  //   4. the equilibrium search.
  // In a free choice with a side, the lane-change rule is known after 2 (a change exactly when the
  // leader holds the host back and some change row has room, the trigger quiet now), and the game
  // is played over that alpha's rows only: in 3 the lane-keeping jobs are skipped for a change, the
  // change rows' other cells otherwise. The equilibrium and the security strategy read the played
  // rows only, so the result is the exhaustive search's (solve_exhaustive evaluates every row;
  // tests/decision compares the two over the sweeps).
  enum class Job : uint8_t { kNv, kChangeHost, kChangeSteady, kKeepHost, kKeepRow, kChangeRest, kSearch };
  static constexpr int kJobsStage2 = kMaxCols, kJobsStage3 = kJobsStage2 + 2 * kRowsPerAlpha;
  static constexpr int kJobsSearch = kJobsStage3 + 3 * kRowsPerAlpha;
  static constexpr int kJobCount = kJobsSearch + 1;
  static constexpr Job job_kind(int j) {
    if (j < kJobsStage2) {
      return Job::kNv;
    }
    if (j < kJobsStage3) {
      return (j - kJobsStage2) % 2 == 0 ? Job::kChangeHost : Job::kChangeSteady;
    }
    if (j < kJobsSearch) {
      const int k = (j - kJobsStage3) % 3;
      return k == 0 ? Job::kKeepHost : (k == 1 ? Job::kKeepRow : Job::kChangeRest);
    }
    return Job::kSearch;
  }
  // The job's row (its column for an NV trajectory; 0 for the search).
  static constexpr int job_index(int j) {
    if (j < kJobsStage2) {
      return j;
    }
    if (j < kJobsStage3) {
      return kRowsPerAlpha + (j - kJobsStage2) / 2;
    }
    if (j < kJobsSearch) {
      const int k = j - kJobsStage3;
      return k / 3 + (k % 3 == 2 ? kRowsPerAlpha : 0);
    }
    return 0;
  }
  // Worst-case weight of each job in units of 100 Cortex-M4 instructions, measured under QEMU with
  // tools/insncount (`make bench-arm` runs every job alone in five situations with both models'
  // parameter sets and checks each count against its weight) and tools/insn_profile.py, with
  // margin (largest seen in brackets): an NV trajectory, a straight run of 6 steps + its costs
  // (2.3k; 4.0k keeps the 13 of them alone in the first slice, which shares its cycle with start());
  // a host trajectory, 6 model steps + the steering law + the leaders' overlap and
  // safe-gap tests, steered for either alpha (a lane-keeping row steers back when the host is off
  // its lane centre; 11.3k); a change row's steady cell (4.5k, HLM-B: the field's exponent 4 and
  // the exp band); a lane-keeping bimatrix row, 13 x 6 overlap tests + cost assembly (3.6k); a
  // lane-change row's other cells, 12 x 6 pair terms + trigger tests (13.5k here, a whole row up to
  // 17.6k seen in the ECU run); the search: the Nash equilibrium's two passes over the played
  // cells and the selection (10.0k), with every cell an equilibrium at most 169 more selections,
  // or the security strategy's two passes when there is none (never reached in 422,500 random
  // states); a skipped job (a row out of the set, or not played) clears its row (0.24k).
  // Host proxy: tools/decision_callgrind.sh (x86-64, about 0.7x).
  static constexpr int kWeightNv = 40;
  static constexpr int kWeightHost = 125;
  static constexpr int kWeightSteady = 50;
  static constexpr int kWeightRowKeep = 40;
  static constexpr int kWeightRowRest = 165;
  static constexpr int kWeightSearch = 200;
  static constexpr int kWeightSkipped = 3;
  static constexpr int kSliceBudget = 540;
  // The spread of a solve over its slices: a slice stops once it has charged an even share of what
  // the previous solve charged and this one has not yet, over the slices left, unless the next
  // job's latest slice (game.cpp, latest_slices) is this one. Before the first solve: the charge of
  // a lane-keeping solve (the NV's trajectories, the lane-keeping rows, the change rows skipped).
  static constexpr int kChargeFirst = kMaxCols * kWeightNv +
                                      kRowsPerAlpha * (kWeightHost + kWeightRowKeep + 3 * kWeightSkipped) +
                                      kWeightSearch;
  static constexpr int job_weight(Job k) {
    switch (k) {
      case Job::kNv:
        return kWeightNv;
      case Job::kChangeHost:
      case Job::kKeepHost:
        return kWeightHost;
      case Job::kChangeSteady:
        return kWeightSteady;
      case Job::kKeepRow:
        return kWeightRowKeep;
      case Job::kChangeRest:
        return kWeightRowRest;
      case Job::kSearch:
        break;
    }
    return kWeightSearch;
  }
  static constexpr int job_weight(int j) { return job_weight(job_kind(j)); }
  // The weight of job j when the groups flagged in skip (bit 0: the change rows' trajectories and
  // steady cells, bit 1: the lane-keeping rows, bit 2: the change rows' other cells) are skipped.
  static constexpr int job_weight(int j, int skip) {
    const Job k = job_kind(j);
    const bool skipped = ((skip & 1) != 0 && (k == Job::kChangeHost || k == Job::kChangeSteady)) ||
                         ((skip & 2) != 0 && (k == Job::kKeepHost || k == Job::kKeepRow)) ||
                         ((skip & 4) != 0 && k == Job::kChangeRest);
    return skipped ? kWeightSkipped : job_weight(k);
  }
  // Slices the greedy schedule of run_slice needs (a slice runs jobs while their weights fit
  // kSliceBudget, at least one), the most over the patterns of skipped groups a sliced solve can
  // have: it skips the lane-keeping rows or the change rows' other cells (not played, or out of
  // the set: a change in progress has no lane-keeping row, lane keeping only no change row).
  static constexpr int slices_needed() {
    int most = 0;
    for (int skip = 2; skip < 8; ++skip) {  // skip & 6 != 0
      int slices = 0;
      int j = 0;
      while (j < kJobCount && slices < 1000) {  // bounded
        int used = 0;
        ++slices;
        do {
          used += job_weight(j, skip);
          ++j;
        } while (j < kJobCount && used + job_weight(j, skip) <= kSliceBudget);
      }
      most = slices > most ? slices : most;
    }
    return most;
  }
  // The most instructions one slice can charge (units of 100): kSliceBudget, or one job above it.
  static constexpr int slice_bound() {
    int most = kSliceBudget;
    for (int j = 0; j < kJobCount; ++j) {
      most = job_weight(j) > most ? job_weight(j) : most;
    }
    return most;
  }

  // Set-up: built for size.
  [[gnu::cold]] void configure(const Params& p);
  // The road's lanes as the lane camera counts and measures them (road::from_camera); between solves.
  void set_lanes(const road::Lanes& lanes) { p_.lanes = lanes; }
  // The speed limit in force (within kSpeedLimitMax, where the cost format is proven); between solves.
  void set_speed_limit(MetersPerSecond v_max) {
    p_.v_max = v_max;
    p_.vehicle.v_x_max = v_max;
    model_.configure(p_.vehicle);
  }
  // Captures the situation; no heavy work.
  void start(const Situation& s);
  // The same for a solve that evaluates every row, played or not (solve_exhaustive; the bench's
  // jobs one by one).
  void start_exhaustive(const Situation& s) {
    start(s);
    exhaustive_ = true;
  }
  // Runs the next bounded chunk; true when the solve is complete (then result() is valid).
  bool run_slice();
  // Runs the next job alone; true when the solve is complete (the bench's per-job counts).
  bool run_job();
  int next_job() const { return next_job_; }
  // What job j charges in this solve: its weight, or kWeightSkipped when it is skipped (final for
  // stage 3 and 4 once the steady cells are done).
  int job_weight_now(int j) const { return job_runs(j) ? job_weight(j) : kWeightSkipped; }
  bool done() const { return next_job_ == kJobCount; }
  bool started() const { return started_; }
  const GameResult& result() const { return result_; }
  // Whole solve at once (host tools, tests): start + run_slice until done (bounded).
  const GameResult& solve(const Situation& s);
  // The same with every row evaluated, played or not (tests and inspection of the whole bimatrix):
  // the same result as solve().
  const GameResult& solve_exhaustive(const Situation& s);
  int slices_used() const { return slices_; }

  // Inspection (tests, hlad-sim). After solve(), the rows the lane-change rule does not play are not
  // evaluated (out of the set, no feasible cell); after solve_exhaustive() every row is.
  bool row_in_set(int r) const { return row_ok_[r]; }
  // A lane-change row of a free choice that passes the safe-gap rule and the trigger with the NV at
  // constant speed (docs/model.md, "Safe-gap rule").
  bool row_has_room(int r) const { return room_[r]; }
  bool cell_feasible(int r, int c) const { return feasible_[r][c]; }
  Meters host_y(int r, int i) const { return host_[r].y[i]; }  // row r's predicted Y at sample i
  Cost host_cost(int r, int c) const { return hcost_[r][c]; }
  Cost nv_cost(int r, int c) const { return ncost_[r][c]; }
  int cols() const { return cols_; }
  int8_t row_alpha(int r) const { return r < kRowsPerAlpha ? int8_t{0} : sit_.alpha_side; }

 private:
  struct Track {
    Meters x[kHorizonSamples];
    Meters y[kHorizonSamples];
    MetersPerSecond v[kHorizonSamples];
  };
  struct Weights {  // per player, per solve (kappa known): Q16
    Q16 vlog, slog, vlat, slat, e;
  };
  struct Cell {  // a cell of the bimatrix, -1: none
    int r;
    int c;
  };
  bool job_runs(int j) const;
  bool room_settled() const;
  int job_row(int j) const;
  void run_job_at(int j, bool runs);
  void insert_rest_row(int r);
  void start_pruning();
  bool rest_pruned(int r) const;
  void note_row_bounds(int r);
  void update_prune_above();
  void clear_row(int r, int c_skip);
  // Cost evaluation (game.cpp).
  void job_nv(int c);
  void job_host(int r);
  void job_cells(int r, bool steady_only);
  Radians predictor_steer(const vehicle::State& st, Meters y_target) const;
  void reset_pruning(bool prune);
  void host_trajectory(int r, int8_t alpha, MetersPerSecond2 ax);
  bool host_row_clear(int r, int8_t alpha, MetersPerSecond2 ax);
  // Only a change in progress past a leader that may change lanes: built for size.
  [[gnu::cold]] bool pass_bound_holds(int r, int i) const;
  // The time-gap rule on a lane-keeping row (13 calls a solve): built for size.
  [[gnu::cold]] bool time_gap_holds(int r) const;
  int64_t host_sample_cost(int8_t alpha, int64_t comfort, const vehicle::State& st, int i) const;
  bool trigger_fires(uint32_t dx2, uint32_t dy2, int32_t dx, int32_t dv) const;
  // The solution (equilibrium.cpp): the Nash equilibrium, else the security strategy, else braking.
  void job_search();
  Cell nash_equilibrium(int r_lo, int r_hi, int* count) const;
  Cell security_strategy(int r_lo, int r_hi) const;
  bool better(int8_t a1, int ax1, Cost c1, int8_t a2, int ax2, Cost c2) const;

  Params p_{};
  uint32_t eps_q8_ = 256;  // eps_gap in Q8
  int32_t cut_hi_ = 0;     // q^a (raw Q16) at and above which the trigger cannot fire
  int32_t cut_lo_ = 0;     // q^a below which it fires whatever the TTC
  vehicle::Model model_{};
  Situation sit_{};
  Weights wh_{}, wn_{};
  ApfShape shape_{};
  bool nv_present_ = false;
  bool nv_follows_host_ = false;   // the NV's leader is the HV in lane-change rows
  bool free_choice_ = false;       // alpha not fixed: the lane-change rule and the safe-gap rule apply
  bool reason_ = false;            // the origin-lane leader holds the host back (start)
  bool leader_counts_ = false;     // the leader is within its range: it enters the host's cost (start)
  MetersPerSecond v_follow_{};     // the speed lane-keeping rows of a_x > 0 head for (start; v_max: none)
  bool fires_now_ = false;         // Eq. 25 on the current positions (start)
  bool exhaustive_ = false;        // every row evaluated (solve_exhaustive)
  bool prune_ = false;             // free choice with a side: only the played rows are evaluated
  bool any_room_ = false;          // some change row has room (after the steady cells)
  bool leader_met_below_ = false;  // a change row of lower a_x meets the origin-lane leader (job_host)
  int lat_hold_ = 0;               // change rows: samples before the predictor steers across
  // Pruning of the played change rows' other cells (insert_rest_row, rest_pruned): their jobs run in
  // order of the row-only cost, a lower bound of every host cost in the row; a row whose bound is
  // above every column's lowest host cost so far and the security strategy's bound cannot hold an
  // equilibrium nor change the solution.
  bool pruning_ = false;
  int8_t rest_order_[kRowsPerAlpha]{};  // the change row of each kChangeRest job
  int rest_count_ = 0;                  // change rows ordered so far (stage 2)
  Cost col_ub_[kMaxCols]{};             // lowest feasible host cost per column so far
  Cost sec_ub_ = Cost::max();           // lowest worst host cost of a fully feasible row so far
  Cost prune_above_ = Cost::max();      // max(sec_ub_, col_ub_[c]) + tie_tolerance
  int cols_ = 1;
  int col_steady_ = 0;  // the NV's constant-speed column (a_x = 0), the safe-gap rule's
  Track leader_{}, nv_leader_{};
  Meters leader_half_lengths_{};    // the host's and the leader's half lengths: centre gap to bumper gap
  Meters nv_y_[kHorizonSamples]{};  // the NV's predicted Y from its lateral speed (start)
  fx::SinCos host_sc_{}, nv_sc_{};  // sin and cos of the host's and the NV's yaw (start)
  vehicle::StepStart first_[2]{};   // per alpha group (0, alpha_side): the rows' shared first step
  bool first_ok_[2]{};
  Track host_[kMaxRows]{};
  Track nv_[kMaxCols]{};
  int64_t nv_base_cost_[kMaxCols]{};   // Q10, NV efficiency + comfort (column only)
  int64_t nv_lead_cost_[kMaxCols]{};   // Q10, NV Gamma_slog terms with its own leader
  int64_t host_row_cost_[kMaxRows]{};  // Q10, host terms that depend on the row only
  bool row_ok_[kMaxRows]{};
  bool room_[kMaxRows]{};
  uint8_t gap_samples_[kMaxRows]{};               // bit i: sample i is checked by the safe-gap rule
  Meters host_ext_[kMaxRows][kHorizonSamples]{};  // (L/2)|psi|: the host's yawed rectangle's extra half width
  bool feasible_[kMaxRows][kMaxCols]{};
  Cost hcost_[kMaxRows][kMaxCols]{};
  Cost ncost_[kMaxRows][kMaxCols]{};
  GameResult result_{};
  int next_job_ = kJobCount;
  int slices_ = 0;
  int charged_ = 0;                 // units this solve's slices have charged so far
  int charge_prev_ = kChargeFirst;  // the whole previous solve's charge
  bool keep_skipped_ = false;       // stage 3 skips the lane-keeping rows (set at its first job)
  bool started_ = false;
};

static_assert(GameSolver::slices_needed() <= kCyclesPerSolve, "one solve must fit kCyclesPerSolve slices");

}  // namespace hlad::decision
