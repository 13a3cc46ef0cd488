// The game's solution (Eq. 37-39; docs/model.md, "Game" and "Decision rules"): in a free choice the
// lane-change rule picks alpha (a lane change when the leader holds the host back and the target
// lane has room), then, over that alpha's rows, the pure Nash equilibrium of the feasible cells;
// without one, the host's security strategy and the NV's best reply to it; with no feasible cell
// at all, the strongest braking in the current lane (alpha 0, a_x = -4, SolutionKind::kNone).
#include "firmware/decision/game.hpp"

namespace hlad::decision {
namespace {

GameResult keep_lane_and_brake(bool reason, bool room) {
  return GameResult{
      0, kAxMin, MetersPerSecond2::zero(), SolutionKind::kNone, Cost::zero(), Cost::zero(), 0, reason, room};
}

}  // namespace

// Selection key within a tie: alpha = 0 first, then the smaller |a_x| of the host, then the
// smaller |a_x| of the NV, then the lower host cost. Candidates are first narrowed to those within
// tie_tolerance of the lowest host cost, so the rule is transitive.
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

// Pure Nash equilibria (Eq. 37): no player gains more than tie_tolerance by a unilateral change
// among the feasible cells (the tolerance makes equal costs in double equal in fixed point too).
// Rows r_lo .. r_hi - 1 are the host's strategies. Returns the selected one ({-1, -1}: none) and
// how many there are.
GameSolver::Cell GameSolver::nash_equilibrium(int r_lo, int r_hi, int* count) const {
  Cost col_min[kMaxCols];
  Cost row_min[kMaxRows];
  for (int c = 0; c < cols_; ++c) {
    col_min[c] = Cost::max();
  }
  for (int r = r_lo; r < r_hi; ++r) {
    row_min[r] = Cost::max();
    for (int c = 0; c < cols_; ++c) {
      if (feasible_[r][c]) {
        col_min[c] = min(col_min[c], hcost_[r][c]);
        row_min[r] = min(row_min[r], ncost_[r][c]);
      }
    }
  }
  // The equilibria once, as a column mask per row; then the selection over them.
  static_assert(kMaxCols <= 16, "a row's equilibria fit 16 bits");
  uint16_t nash_cols[kMaxRows]{};
  Cost lowest = Cost::max();
  *count = 0;
  for (int r = r_lo; r < r_hi; ++r) {
    for (int c = 0; c < cols_; ++c) {
      if (feasible_[r][c] && hcost_[r][c] <= col_min[c] + p_.tie_tolerance &&
          ncost_[r][c] <= row_min[r] + p_.tie_tolerance) {
        nash_cols[r] = static_cast<uint16_t>(nash_cols[r] | (1U << c));
        ++*count;
        lowest = min(lowest, hcost_[r][c]);
      }
    }
  }
  Cell best{-1, -1};
  for (int r = r_lo; r < r_hi; ++r) {
    for (int c = 0; c < cols_ && nash_cols[r] != 0; ++c) {
      if (((static_cast<uint32_t>(nash_cols[r]) >> static_cast<uint32_t>(c)) & 1U) == 0U ||
          hcost_[r][c] > lowest + p_.tie_tolerance) {
        continue;
      }
      if (best.r < 0 ||
          better(row_alpha(r), r % kRowsPerAlpha, hcost_[r][c], row_alpha(best.r), best.r % kRowsPerAlpha,
                 hcost_[best.r][best.c]) ||
          (r == best.r && abs(ax_of(c)) < abs(ax_of(best.c)))) {
        best = Cell{r, c};
      }
    }
  }
  return best;
}

// Security strategy: min over rows of the max over the NV's feasible replies; rows without an
// excluded cell first (an excluded reply is a risk the host cannot bound). Then the NV's best reply
// to it (ties: smaller |a_x|). Rows r_lo .. r_hi - 1; {-1, -1}: no row has a feasible cell.
GameSolver::Cell GameSolver::security_strategy(int r_lo, int r_hi) const {
  Cost worst_of[kMaxRows]{};
  bool usable[kMaxRows]{};
  Cost lowest_worst = Cost::max();
  for (int pass = 0; pass < 2 && lowest_worst == Cost::max(); ++pass) {
    for (int r = r_lo; r < r_hi; ++r) {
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
  Cell best{-1, -1};
  for (int r = r_lo; r < r_hi; ++r) {
    if (usable[r] && worst_of[r] <= lowest_worst + p_.tie_tolerance &&
        (best.r < 0 || better(row_alpha(r), r % kRowsPerAlpha, worst_of[r], row_alpha(best.r),
                              best.r % kRowsPerAlpha, worst_of[best.r]))) {
      best.r = r;
    }
  }
  if (best.r < 0) {
    return best;
  }
  for (int c = 0; c < cols_; ++c) {
    if (feasible_[best.r][c] &&
        (best.c < 0 || ncost_[best.r][c] < ncost_[best.r][best.c] ||
         (ncost_[best.r][c] == ncost_[best.r][best.c] && abs(ax_of(c)) < abs(ax_of(best.c))))) {
      best.c = c;
    }
  }
  return best;
}

void GameSolver::job_search() {
  // The lane-change rule of a free choice: a change exactly when the leader holds the host back
  // and some lane-change row has room (the trigger quiet now); the game then plays that alpha's
  // rows. A fixed alpha (a change in progress, an abort, an inhibited start) keeps its rows.
  int r_lo = 0;
  int r_hi = kMaxRows;
  bool room = false;
  if (free_choice_ && sit_.alpha_side != 0) {
    for (int r = kRowsPerAlpha; r < kMaxRows; ++r) {
      room = room || room_[r];
    }
    room = room && !fires_now_;
    const bool change = reason_ && room;
    r_lo = change ? kRowsPerAlpha : 0;
    r_hi = change ? kMaxRows : kRowsPerAlpha;
  }
  int count = 0;
  Cell best = nash_equilibrium(r_lo, r_hi, &count);
  SolutionKind kind = SolutionKind::kNash;
  if (best.r < 0) {
    kind = SolutionKind::kSecurity;
    best = security_strategy(r_lo, r_hi);
  }
  if (best.r < 0 || best.c < 0) {  // nothing feasible: keep the lane and brake
    result_ = keep_lane_and_brake(reason_, room);
    return;
  }
  result_ = GameResult{row_alpha(best.r),
                       ax_of(best.r % kRowsPerAlpha),
                       nv_present_ ? ax_of(best.c) : MetersPerSecond2::zero(),
                       kind,
                       hcost_[best.r][best.c],
                       ncost_[best.r][best.c],
                       count,
                       reason_,
                       room};
}

}  // namespace hlad::decision
