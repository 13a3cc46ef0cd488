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
  Meters y_lane;         // centre of the reference lane (alpha is relative to it)
  // The lane-change direction the game considers: -1 (left) or +1 (right); 0 = none (only lane
  // keeping). On a two-lane road at most one direction stays on the road.
  int8_t alpha_side;
  // true: only the rows of fixed_alpha (0 or alpha_side) are in the host's set: a change in
  // progress (a_x only), an abort or an inhibited / triggered start (lane keeping only).
  bool alpha_fixed;
  int8_t fixed_alpha;
  // How long the change in progress has run (0 in a free choice): the predictor's lateral start
  // delay counts from the change's start (docs/model.md, "Game").
  Seconds lc_elapsed;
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
  // Work items of one solve, in order: one NV trajectory (+ its own-leader cost) per column, then
  // for each a_x the lane-keeping row and the lane-change row, each its host trajectory at once
  // followed by its bimatrix row (a row needs only its own host trajectory and the NV's; the
  // lane-change rows keep their order of a_x), the equilibrium search last. The interleaving
  // spreads the heavy lane-change rows evenly over the slices.
  static constexpr int kJobsNv = kMaxCols;
  static constexpr int kJobsHost = kMaxRows;
  static constexpr int kJobsRows = kMaxRows;
  static constexpr int kJobCount = kJobsNv + kJobsHost + kJobsRows + 1;
  // Worst-case weight of each job in units of 100 Cortex-M4 instructions, measured under QEMU with
  // tools/insncount (`make bench-arm`, one job per slice) and tools/insn_profile.py, with margin: an
  // NV trajectory (6 model steps at delta = 0 + its costs) 5.3k, a host trajectory (6 model steps
  // + the steering law + the leaders' overlap and safe-gap tests) 7.5k unsteered and 11.5-11.8k
  // steered, for either alpha (a lane-keeping row steers back when the host is off its lane
  // centre), a lane-keeping bimatrix row (13 x 6 overlap tests + cost assembly) 3.0k, a
  // lane-change row (13 x 6 pair terms + trigger tests, the bench's case has the trigger's exp
  // band) 14.2-17.0k, up to 17.6k seen in the ECU run, the search 9.5k (15.7k per solve in the ECU
  // run's profile).
  // Host proxy: tools/decision_callgrind.sh (x86-64, about 0.7x).
  static constexpr int kWeightNv = 65;
  static constexpr int kWeightHost = 120;
  static constexpr int kWeightRowKeep = 38;
  static constexpr int kWeightRowChange = 176;
  static constexpr int kWeightSearch = 160;
  static constexpr int kSliceBudget = 750;
  static constexpr int kMaxJobsPerSlice = 40;
  static constexpr int job_weight(int j) {
    if (j < kJobsNv) {
      return kWeightNv;
    }
    if (j == kJobCount - 1) {
      return kWeightSearch;
    }
    const int k = j - kJobsNv;  // in groups of 4: keep host, keep row, change host, change row
    const bool change = k % 4 >= 2;
    return k % 2 == 0 ? kWeightHost : (change ? kWeightRowChange : kWeightRowKeep);
  }
  // Slices the greedy schedule of run_slice needs (a slice runs jobs while their weights fit
  // kSliceBudget, at least one).
  static constexpr int slices_needed() {
    int slices = 0;
    int j = 0;
    while (j < kJobCount && slices < 1000) {  // bounded
      int used = 0;
      ++slices;
      int n = 0;
      do {
        used += job_weight(j);
        ++j;
        ++n;
      } while (j < kJobCount && n < kMaxJobsPerSlice && used + job_weight(j) <= kSliceBudget);
    }
    return slices;
  }

  void configure(const Params& p);
  // Captures the situation; no heavy work.
  void start(const Situation& s);
  // Runs the next bounded chunk; true when the solve is complete (then result() is valid).
  bool run_slice();
  // Runs the next job alone; true when the solve is complete (the bench's per-job counts).
  bool run_job();
  int next_job() const { return next_job_; }
  bool done() const { return next_job_ == kJobCount; }
  bool started() const { return started_; }
  const GameResult& result() const { return result_; }
  // Whole solve at once (host tools, tests): start + run_slice until done (bounded).
  const GameResult& solve(const Situation& s);
  int slices_used() const { return slices_; }

  // Inspection (tests, hlad-sim).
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
  void run_job_at(int j);
  // Cost evaluation (game.cpp).
  void job_nv(int c);
  void job_host(int r);
  void job_row(int r);
  Radians predictor_steer(const vehicle::State& st, Meters y_target) const;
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
  bool fires_now_ = false;         // Eq. 25 on the current positions (start)
  bool leader_met_below_ = false;  // a change row of lower a_x meets the origin-lane leader (job_host)
  int lat_hold_ = 0;               // change rows: samples before the predictor steers across
  int cols_ = 1;
  int col_steady_ = 0;  // the NV's constant-speed column (a_x = 0), the safe-gap rule's
  Track leader_{}, nv_leader_{};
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
  bool started_ = false;
};

static_assert(GameSolver::slices_needed() <= kCyclesPerSolve, "one solve must fit kCyclesPerSolve slices");

}  // namespace hlad::decision
