// Lane-change decision (firmware/decision): APF anchors, the cost against hand-computed values,
// the fixed-point game against the double reference (tests/reference/decision_reference.hpp) over
// random states, the qualitative cases of the lane-change decision, and the state machine.
#include "tests/cmocka_cxx.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <random>

#include "firmware/decision/decision.hpp"
#include "tests/decision/scene_builders.hpp"
#include "tests/reference/decision_reference.hpp"

namespace d = hlad::decision;
namespace rd = hlad::ref::decision;
using hlad::Meters;
using hlad::MetersPerSecond;
using hlad::Q16;
using hlad::Radians;

namespace {

using hlad::decision::test::car;
using hlad::decision::test::none;
using hlad::decision::test::situation;

const d::Params kA = d::make_params(hlad::params::kHlmA);
const d::Params kB = d::make_params(hlad::params::kHlmB);

rd::Car rcar(const d::VehicleObs& o) {
  rd::Car c;
  c.valid = o.valid;
  c.x = o.x.to_double();
  c.y = o.y.to_double();
  c.v = o.v_x.to_double();
  c.yaw = o.yaw.to_double();
  c.kappa = o.kappa.to_double();
  c.length = o.length.to_double();
  c.width = o.width.to_double();
  c.vy = o.v_y.to_double();
  return c;
}
rd::Situation rsit(const d::Situation& s) {
  rd::Situation r;
  r.host = rcar(s.host);
  r.leader = rcar(s.leader);
  r.nv = rcar(s.neighbour);
  r.nv_leader = rcar(s.nv_leader);
  r.lane_pace = rcar(s.lane_pace);
  r.y_lane = s.y_lane.to_double();
  r.alpha_side = s.alpha_side;
  r.alpha_fixed = s.alpha_fixed;
  r.fixed_alpha = s.fixed_alpha;
  r.lc_elapsed = s.lc_elapsed.to_double();
  r.leader_may_change = s.leader_may_change;
  r.leader_side = s.leader_side;
  r.patient = s.patient;
  return r;
}

d::GameSolver g_solver;  // static storage (the solver is large)

bool fires_at(const d::Params& p, double dx, double kappa, double dv = 0.0) {
  // NV at (dx, +1), host at (0, -3), host 12 m/s, NV 12 + dv.
  const d::VehicleObs host = car(0, -3, 12);
  const d::VehicleObs nv = car(dx, 1, 12 + dv, kappa);
  return d::apf_risk(p, host, nv) > p.apf_y_sf;
}

}  // namespace

// Trigger anchors (docs/model.md, "Collision risk and trigger"): fires alongside (|dx| <= one car length,
// equal speed), not 20 m behind.
static void test_apf_trigger_meets_spec4_anchors(void**) {
  for (double k = 0.2; k <= 1.0001; k += 0.1) {
    for (double dx = -4.5; dx <= 4.5001; dx += 1.5) {
      assert_true(fires_at(kA, dx, k));
      assert_true(fires_at(kB, dx, k));
    }
  }
  for (double k = 0.0; k <= 1.0001; k += 0.1) {
    assert_false(fires_at(kA, -20, k));
    assert_false(fires_at(kB, -20, k));
    assert_true(fires_at(kA, 0, k));
    assert_true(fires_at(kB, 0, k));
  }
  // Case 3 geometry (NV 10 m behind, equal speed): HLM-A yields to assertive NVs only, HLM-B never
  // up to kappa 0.7.
  assert_true(fires_at(kA, -10, 0.6));
  assert_true(fires_at(kA, -10, 0.8));
  assert_false(fires_at(kA, -10, 0.4));
  assert_false(fires_at(kB, -10, 0.7));
  // Closing speed raises lambda (Eq. 24): 2 m/s closing at 10 m makes HLM-A fire for kappa 0.4.
  assert_true(fires_at(kA, -10, 0.4, 2.0));
  std::printf("APF HLM-A 10 m behind: kappa 0.4 -> %.3f, 0.6 -> %.3f; HLM-B kappa 0.7 -> %.3f (Y_sf 1)\n",
              d::apf_risk(kA, car(0, -3, 12), car(-10, 1, 12, 0.4)).to_double(),
              d::apf_risk(kA, car(0, -3, 12), car(-10, 1, 12, 0.6)).to_double(),
              d::apf_risk(kB, car(0, -3, 12), car(-10, 1, 12, 0.7)).to_double());
}

// The fixed APF against the double formula over a grid.
static void test_apf_field_matches_double(void**) {
  rd::P pa{hlad::params::kHlmA};
  double worst = 0;
  for (double dx = -30; dx <= 30; dx += 2.5) {
    for (double dv = -3; dv <= 3; dv += 1.5) {
      for (double k = 0; k <= 1.0; k += 0.25) {
        const d::VehicleObs h = car(0, -3, 12), n = car(dx, 1, 12 + dv, k);
        const double f = d::apf_risk(kA, h, n).to_double();
        const rd::Car rn = rcar(n);
        const double r = rd::field(pa, rn, -dx, -4.0, rd::ttc(pa, 0, 12, dx, 12 + dv));
        worst = std::max(worst, std::fabs(f - r) / std::max(1.0, r));
      }
    }
  }
  std::printf("APF fixed vs double: worst error %.2e (relative above 1)\n", worst);
  assert_true(worst < 1e-3);
}

// Cost against hand-computed values (HLM-A: k_slog 10, k_slat 80, k_e 8, omega_v 3, omega_s 8,
// vartheta 0.1, eps_gap 1, v_max 16.67; kappa 0.5 for both, so W_vlog = 0.5*10*3 = 15,
// W_slog = 0.5*10*8 = 40, W_vlat = 0.5*80*3 = 120, W_slat = 0.5*80*8 = 320, W_e = 0.5*0.1*8 = 0.4).
// The hand values assume vartheta = 0.1 and k_c = 0 (the paper's cost); the file's HLM-A carries
// calibrated ones, so the set is pinned here.
constexpr hlad::params::Model hand_model() {
  hlad::params::Model m = hlad::params::kHlmA;
  m.vartheta = 0.1;
  m.k_c = 0.0;
  return m;
}
// Case 1's lane-keeping row (a_x = 0, 10.5 m behind a 5 m/s leader at the horizon's end) is inside
// the time gap and closing, so the time-gap rule ("Decision rules") excludes it and its cost is not
// evaluated: the rule is off here (no row above -0 m/s^2 is bound), as the paper's cost has no such
// rule; test_time_gap_rule_* and test_motorway_following_* test it.
constexpr d::Params hand_params() {
  d::Params p = d::make_params(hand_model());
  p.follow_decel = hlad::MetersPerSecond2::zero();
  return p;
}
constexpr d::Params kHand = hand_params();

static void test_cost_matches_hand_computed_values(void**) {
  // 1) Lane keeping behind a slower leader: host (0,-3) 10 m/s, a_x = 0, straight (at the lane
  // centre, yaw 0: the predictor steers 0); leader (30,-3) 5 m/s. At t = 0.5..3 s the gap is
  // s = 30 - 5t = 27.5, 25, 22.5, 20, 17.5, 15; dv = -5 -> zeta = 1.
  //   speed term 6 * 15 * 25 = 2250
  //   gap term 40 * (1/757.25 + 1/626 + 1/507.25 + 1/401 + 1/307.25 + 1/226) = 0.602507
  //   efficiency 6 * 0.4 * (10 - 16.67)^2 = 6 * 17.79556 = 106.77336
  //   total 2357.3759
  {
    const d::Situation s = situation(car(0, -3, 10), car(30, -3, 5), none(), none());
    g_solver.configure(kHand);
    g_solver.solve_exhaustive(s);  // the lane-keeping row is evaluated though a change is played
    HLAD_ASSERT_NEAR(g_solver.host_cost(8, 0).to_double(), 2357.3759, 0.01);
  }
  // 2) Lane change already at the target centre (host (0,+1) 10 m/s, y_lane -3, alpha -1 fixed),
  // NV (-20,+1) 12 m/s, both a_x = 0: dx = -20 + 2t = -19..-14, dv_lat = 10 - 12 = -2 -> zeta = 1.
  //   host: speed 6 * 120 * 4 = 2880; gap 320 * (1/362 + 1/325 + 1/290 + 1/257 + 1/226 + 1/197)
  //         = 7.257471; efficiency 106.77336; total 2994.0308
  //   NV (its leader is the HV, ahead): speed 6 * 15 * 4 = 360; gap 40 * (same sum) = 0.907184;
  //         efficiency 6 * 0.4 * (12 - 16.67)^2 = 52.34136; total 413.24854
  {
    d::Situation s = situation(car(0, 1, 10), none(), car(-20, 1, 12, 0.5), none());
    s.alpha_fixed = true;
    s.fixed_alpha = -1;
    g_solver.configure(kHand);
    g_solver.solve(s);
    assert_true(g_solver.cell_feasible(21, 8));
    HLAD_ASSERT_NEAR(g_solver.host_cost(21, 8).to_double(), 2994.0308, 0.01);
    HLAD_ASSERT_NEAR(g_solver.nv_cost(21, 8).to_double(), 413.24854, 0.01);
    assert_false(g_solver.row_in_set(8));  // alpha fixed: lane keeping rows out of the set
  }
}

// Fixed game vs double game over random states.
// started: every state is a lane change in progress (alpha fixed to -1, host anywhere between the
// lane centres), where the trigger does not exclude cells and the leaders' overlap rule does.
// lateral: every other vehicle moves sideways at a random lateral speed (a lane change under way,
// |v_y| <= 1.5 m/s, docs/model.md, "Lateral speed of the tracks") in half of the states.
static void game_sweep(uint32_t seed, int kStates, bool started, bool lateral = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int agree = 0, total = 0, explained = 0, same_as_exhaustive = 0;
  double max_cost = 0;  // the largest feasible cost seen: the Q21.10 format's headroom
  for (int n = 0; n < kStates; ++n) {
    const bool model_a = (n % 2) == 0;
    const d::Params& p = model_a ? kA : kB;
    rd::P rp{model_a ? hlad::params::kHlmA : hlad::params::kHlmB};
    const double vh = 4 + 12.67 * U(rng);
    const d::VehicleObs host = car(0, -3 + 0.4 * (U(rng) - 0.5), vh, 0.1 + 0.8 * U(rng));
    const d::VehicleObs leader = U(rng) < 0.85 ? car(8 + 52 * U(rng), -3, 16 * U(rng)) : none();
    const d::VehicleObs nv =
        U(rng) < 0.9 ? car(-45 + 75 * U(rng), 1, 3 + 13.67 * U(rng), 0.1 + 0.8 * U(rng)) : none();
    const d::VehicleObs nvl =
        (nv.valid && U(rng) < 0.5) ? car(nv.x.to_double() + 10 + 40 * U(rng), 1, 16 * U(rng)) : none();
    d::Situation s = situation(host, leader, nv, nvl);
    if (lateral && U(rng) < 0.5) {
      for (d::VehicleObs* o : {&s.leader, &s.neighbour, &s.nv_leader}) {
        o->v_y = MetersPerSecond::from_double(std::round(3.0 * (U(rng) - 0.5) * 64.0) / 64.0);
        if (o == &s.leader) o->y = Meters::from_double(-3 + 1.5 * U(rng));  // leaving or drifting
        if (o != &s.leader) o->y = Meters::from_double(1 - 1.5 * U(rng));   // moving towards the host
      }
    }
    if (started) {
      s.host.y = Meters::from_double(-3 + 4 * U(rng));
      s.host.yaw = Radians::from_double(0.1 * U(rng));
      s.alpha_fixed = true;
      s.fixed_alpha = -1;
      // further across, longer into the change (0-3 s in 10 ms cycles): the lateral start delay
      s.lc_elapsed =
          decltype(s.lc_elapsed)::from_double(0.01 * std::round(75.0 * (s.host.y.to_double() + 3.0)));
      s.leader_may_change = (n / 2) % 2 == 0;  // half the states: the pass bound applies (both models)
    }
    g_solver.configure(p);
    const d::GameResult fr = g_solver.solve(s);
    // The solve the ECU runs evaluates the played rows only: exactly the exhaustive search's result.
    const d::GameResult ex = g_solver.solve_exhaustive(s);
    same_as_exhaustive += fr.alpha == ex.alpha && fr.hv_ax == ex.hv_ax && fr.nv_ax == ex.nv_ax &&
                          fr.kind == ex.kind && fr.hv_cost == ex.hv_cost && fr.nv_cost == ex.nv_cost &&
                          fr.nash_count == ex.nash_count && fr.reason == ex.reason && fr.room == ex.room;
    const rd::Game rg = rd::solve(rp, rsit(s));
    ++total;
    for (int r = 0; r < 26; ++r)
      for (int c = 0; c < g_solver.cols(); ++c)
        if (g_solver.cell_feasible(r, c))
          max_cost =
              std::max({max_cost, g_solver.host_cost(r, c).to_double(), g_solver.nv_cost(r, c).to_double()});
    const bool same = fr.alpha == rg.res.alpha && fr.hv_ax.to_double() == rg.res.hv_ax &&
                      fr.nv_ax.to_double() == rg.res.nv_ax && static_cast<int>(fr.kind) == rg.res.kind;
    if (same) {
      ++agree;
      continue;
    }
    // Explain by a near-tie in double: the fixed choice's double host cost within 2 tolerances of
    // the double choice's, or the fixed choice an equilibrium of the double game within tolerance.
    const int fr_row = (fr.alpha == 0 ? 0 : 13) + static_cast<int>((fr.hv_ax.to_double() + 4.0) * 2 + 0.5);
    const int fr_col = rg.cols == 1 ? 0 : static_cast<int>((fr.nv_ax.to_double() + 4.0) * 2 + 0.5);
    const double tol = hlad::params::kDecision.tie_tolerance;
    bool near = false;
    if (rg.res.row >= 0 && rg.feas[fr_row][fr_col]) {
      const double dh = std::fabs(rg.H[fr_row][fr_col] - rg.H[rg.res.row][rg.res.col]);
      double col_min = 1e300, row_min = 1e300;
      for (int r = 0; r < 26; ++r)
        if (rg.feas[r][fr_col]) col_min = std::min(col_min, rg.H[r][fr_col]);
      for (int c = 0; c < rg.cols; ++c)
        if (rg.feas[fr_row][c]) row_min = std::min(row_min, rg.N[fr_row][c]);
      const bool eps_nash = rg.H[fr_row][fr_col] <= col_min + tol && rg.N[fr_row][fr_col] <= row_min + tol;
      near = dh <= 2 * tol || eps_nash;
    }
    // A trigger/overlap exclusion exactly at its boundary also counts as a near-tie.
    if (!near && rg.res.row >= 0 &&
        g_solver.cell_feasible(rg.res.row, rg.res.col) != rg.feas[rg.res.row][rg.res.col]) {
      near = true;
    }
    if (!near && rg.feas[fr_row][fr_col] != g_solver.cell_feasible(fr_row, fr_col)) near = true;
    explained += near ? 1 : 0;
    if (std::getenv("HLAD_DEC_DEBUG") && rg.res.row >= 0) {
      std::printf(
          "   fixed H[fr]=%.4f H[dr]=%.4f N[fr]=%.4f N[dr]=%.4f | double H[fr]=%.4f H[dr]=%.4f N[fr]=%.4f "
          "N[dr]=%.4f\n",
          g_solver.host_cost(fr_row, fr_col).to_double(),
          g_solver.host_cost(rg.res.row, rg.res.col).to_double(),
          g_solver.nv_cost(fr_row, fr_col).to_double(), g_solver.nv_cost(rg.res.row, rg.res.col).to_double(),
          rg.H[fr_row][fr_col], rg.H[rg.res.row][rg.res.col], rg.N[fr_row][fr_col],
          rg.N[rg.res.row][rg.res.col]);
    }
    std::printf(
        "  disagreement %d: fixed a=%d ax=%.1f nv=%.1f k=%d | double a=%d ax=%.1f nv=%.1f k=%d | near-tie "
        "%s\n",
        n, fr.alpha, fr.hv_ax.to_double(), fr.nv_ax.to_double(), static_cast<int>(fr.kind), rg.res.alpha,
        rg.res.hv_ax, rg.res.nv_ax, rg.res.kind, near ? "yes" : "NO");
  }
  const double rate = 100.0 * agree / total;
  std::printf("largest feasible cost in the sweep: %.1f (Cost range %.0f)\n", max_cost,
              d::Cost::max().to_double());
  assert_true(max_cost < 0.5 * d::Cost::max().to_double());
  std::printf(
      "fixed vs double game%s%s: %d/%d agree (%.2f %%), %d of %d disagreements explained by near-ties\n",
      started ? " (lane change in progress)" : "", lateral ? " (other vehicles moving sideways)" : "", agree,
      total, rate, explained, total - agree);
  assert_true(total >= 500);
  assert_true(rate >= 99.0);
  assert_int_equal(explained, total - agree);
  std::printf("pruned solve = exhaustive solve: %d of %d states\n", same_as_exhaustive, total);
  assert_int_equal(same_as_exhaustive, total);
}

static void test_fixed_game_agrees_with_double_game(void**) {
  game_sweep(20261214, 2000, false);
}
static void test_fixed_game_agrees_with_double_game_in_a_started_change(void**) {
  game_sweep(20261215, 500, true);
}
static void test_fixed_game_agrees_with_double_game_with_lateral_speeds(void**) {
  game_sweep(20261218, 2000, false, true);
  game_sweep(20261219, 500, true, true);
}

// Slow leader close ahead, neighbour far behind -> change lane (both models), 30 m and 25 m ahead
// closing at 7 m/s; and the first example of docs/model.md, "Decision rules": the NV 40 m behind
// and slower (8 m/s) leaves room, so HLM-B changes lanes too (it kept the lane and braked at
// -2 m/s^2 when the braking option excluded the accelerating change rows).
static void test_game_changes_lane_behind_slow_leader_with_free_target_lane(void**) {
  for (const d::Params* p : {&kA, &kB}) {
    for (const double x_leader : {-70.0, -75.0}) {
      for (const double x_nv : {-150.0, -140.0}) {
        const double v_nv = x_nv < -145 ? 10.0 : 8.0;
        const d::Situation s =
            situation(car(-100, -3, 12), car(x_leader, -3, 5), car(x_nv, 1, v_nv, 0.5), none());
        g_solver.configure(*p);
        const d::GameResult r = g_solver.solve(s);
        assert_true(r.reason);
        assert_true(r.room);
        assert_int_equal(r.alpha, -1);
        assert_int_equal(static_cast<int>(r.kind), static_cast<int>(d::SolutionKind::kNash));
      }
    }
  }
}

// The safe-gap rule's kernel against hand numbers and the double reference (docs/model.md,
// "Safe-gap rule"; t_react 1 s, both decelerations 4 m/s^2, gap_min 2 m):
//   rear 12, front 5 m/s: 12 + 144/8 - 25/8 = 26.875 m; rear 8, front 12: 8 + 8 - 18 < 2: 2 m;
//   rear 16.67, front 0: 16.67 + 34.74 = 51.41 m.
static void test_safe_gap_matches_hand_numbers_and_reference(void**) {
  const auto sg = [](double vr, double vf) {
    return d::safe_gap(kA, MetersPerSecond::from_double(vr), MetersPerSecond::from_double(vf)).to_double();
  };
  HLAD_ASSERT_NEAR(sg(12, 5), 26.875, 1e-3);
  HLAD_ASSERT_NEAR(sg(8, 12), 2.0, 1e-9);
  HLAD_ASSERT_NEAR(sg(16.67, 0), 16.67 + 16.67 * 16.67 / 8, 2e-3);
  HLAD_ASSERT_NEAR(sg(-3, 0), 2.0, 1e-9);  // a negative speed counts as standing
  // The pair test picks the rear vehicle by position: the host 20 m (centres) behind a car at 5 m/s.
  const auto pair = [](double xa, double va, double xb, double vb) {
    return d::gap_safe(kA, Meters::from_double(xa), MetersPerSecond::from_double(va), Meters::from_double(xb),
                       MetersPerSecond::from_double(vb), Meters::from_double(4.5));
  };
  assert_false(pair(0, 12, 31.0, 5));  // bumper 26.5 < 26.875
  assert_true(pair(0, 12, 31.5, 5));   // bumper 27.0
  assert_true(pair(31.5, 5, 0, 12));   // the same pair, named the other way round
  const rd::P rp{hlad::params::kHlmA};
  int agree = 0, n = 0;
  double worst = 0;
  for (double vr = 0; vr <= 16.7; vr += 0.7) {
    for (double vf = 0; vf <= 16.7; vf += 0.9) {
      worst = std::max(worst, std::fabs(sg(vr, vf) - rd::safe_gap(rp, vr, vf)));
      for (double gap = 0; gap <= 60; gap += 1.3) {
        agree += pair(0, vr, gap + 4.5, vf) == rd::gap_safe(rp, 0, vr, 4.5, gap + 4.5, vf, 4.5) ? 1 : 0;
        ++n;
      }
    }
  }
  std::printf("safe gap fixed vs double: worst %.2e m; the pair test %d/%d agree\n", worst, agree, n);
  assert_true(worst < 2e-3);
  assert_true(agree >= n - n / 500);  // only where the gap falls within the rounding of the need
}

// The speed a lane-keeping row heads for behind its leader (docs/model.md, "Game", "Safe-gap rule"):
// The time-gap rule (docs/model.md, "Decision rules"): gap + (v_f - v_r) 3 s >= 2 m + 1.0 s v_r.
// Hand numbers: 31.1 m at 29 behind 29 m/s keeps it (31 needed), 30.9 does not; 3 m at 30 behind
// 29: 3 - 3 = 0 < 32, out; 20 m at 20 behind 25 (inside the time gap, opening at 5 m/s): 20 + 15 = 35
// >= 22, in; a stopped host keeps it at gap_min. Firmware and reference agree over a grid.
static void test_time_gap_rule_matches_hand_numbers_and_reference(void**) {
  const auto keeps = [](double gap, double vr, double vf) {
    return d::keeps_time_gap(kA, Meters::from_double(gap), MetersPerSecond::from_double(vr),
                             MetersPerSecond::from_double(vf));
  };
  assert_true(keeps(31.1, 29, 29));
  assert_false(keeps(30.9, 29, 29));
  assert_false(keeps(3, 30, 29));
  assert_true(keeps(20, 20, 25));
  assert_true(keeps(2.0, 0, 0));
  assert_false(keeps(1.9, 0, 0));
  const rd::P rp{hlad::params::kHlmA};
  int agree = 0, total = 0;
  for (double gap = 0.25; gap < 80; gap += 1.5) {
    for (double vr = 0; vr <= 36; vr += 1.25) {
      for (double vf = 0; vf <= 36; vf += 1.75) {
        const double slack = gap + (vf - vr) * 3.0 - 2.0 - vr;  // the hand formula, 0 on the boundary
        if (std::fabs(slack) < 1e-3) continue;
        ++total;
        agree +=
            keeps(gap, vr, vf) == rd::keeps_time_gap(rp, gap, vr, vf) && keeps(gap, vr, vf) == (slack > 0);
      }
    }
  }
  std::printf("time-gap rule: firmware = reference = hand formula in %d of %d states\n", agree, total);
  assert_int_equal(agree, total);
}

namespace {
constexpr double kMotorwayLimit = 33.33;  // m/s, the motorway's speed limit
}  // namespace

// Lane keeping at motorway speed (docs/model.md, "Decision rules", the time-gap rule): the host at
// 30 m/s 3-10 m behind a car at 29 m/s, lane keeping only (no side), brakes, at most at
// follow_decel, in firmware and reference alike (60 m behind: printed, the rule does not bind).
static void test_motorway_following_inside_the_time_gap_brakes(void**) {
  const double decel = hlad::params::kDecision.follow_decel;
  for (const d::Params* p : {&kA, &kB}) {
    rd::P rp{p == &kA ? hlad::params::kHlmA : hlad::params::kHlmB};
    rp.r.v_max = kMotorwayLimit;
    g_solver.configure(*p);
    g_solver.set_speed_limit(MetersPerSecond::from_double(kMotorwayLimit));
    for (const double gap : {3.0, 6.0, 10.0, 60.0}) {
      d::Situation s = situation(car(0, -3, 30), car(4.5 + gap, -3, 29), none(), none());
      s.alpha_side = 0;
      const d::GameResult fr = g_solver.solve(s);
      const rd::Game rg = rd::solve(rp, rsit(s));
      std::printf("%s host 30 m/s, leader 29 m/s %.0f m ahead: a_x %.1f (reference %.1f)\n",
                  p == &kA ? "HLM-A" : "HLM-B", gap, fr.hv_ax.to_double(), rg.res.hv_ax);
      assert_int_equal(fr.alpha, 0);
      HLAD_ASSERT_NEAR(fr.hv_ax.to_double(), rg.res.hv_ax, 1e-9);
      if (gap < 30) {  // 60 m: outside the time gap, the paper's cost alone chooses
        assert_true(fr.hv_ax.to_double() < 0.0);
        assert_true(fr.hv_ax.to_double() >= -decel);
      }
    }
  }
}

// safe_speed solves v t + v^2/8 = gap - 2 + v_f^2/8 (t_react 1 s, both decelerations 4, gap_min 2).
// Hand numbers: gap 12 behind 10 m/s: v + v^2/8 = 22.5, v = 10; gap 2 behind 16 m/s: v + v^2/8 = 32,
// v = 4 (sqrt(17) - 1) = 12.49; gap 1.5 behind a stopped car: none (0).
static void test_safe_speed_matches_hand_numbers_and_reference(void**) {
  const auto ss = [](double gap, double vf) {
    return d::safe_speed(kA, Meters::from_double(gap), MetersPerSecond::from_double(vf)).to_double();
  };
  HLAD_ASSERT_NEAR(ss(12, 10), 10.0, 1e-3);
  HLAD_ASSERT_NEAR(ss(2, 16), 4.0 * (std::sqrt(17.0) - 1.0), 1e-3);
  HLAD_ASSERT_NEAR(ss(1.5, 0), 0.0, 1e-9);
  HLAD_ASSERT_NEAR(ss(2, -3), 0.0, 1e-9);  // a negative speed counts as standing
  const rd::P rp{hlad::params::kHlmA};
  double worst = 0;
  for (double vf = 0; vf <= 16.7; vf += 0.7) {
    for (double gap = 0; gap <= 150; gap += 1.3) {
      worst = std::max(worst, std::fabs(ss(gap, vf) - rd::safe_speed(rp, gap, vf)));
    }
  }
  std::printf("safe speed fixed vs double: worst %.2e m/s\n", worst);
  assert_true(worst < 2e-3);
}

// A lane-keeping row that accelerates heads for the leader's speed (docs/model.md, "Game"). Hand
// case (SUMO medium traffic, docs/traffic.md): the host at 14.4 m/s 45.5 m (bumper) behind a leader
// at 14.85 m/s, no lane-change side. Held over 3 s, +0.5 m/s^2 would end at 15.9 m/s, 1.05 above the
// leader, and Eq. 31 charged it: a_x = 0 won. Stopping at 14.85 m/s (safe speed 20.2 m/s) it gains on
// v_max at every sample: the host accelerates. Inside the safe gap it does not: the same host 8 m
// behind a leader at 12.5 m/s (safe speed 10.85 m/s, below its own 12) keeps a_x <= 0.
static void test_lane_keeping_heads_for_the_leaders_speed(void**) {
  const auto keep = [](double vh, double xl, double vl) {
    d::Situation s = situation(car(0, -3, vh), car(xl, -3, vl), none(), none());
    s.alpha_side = 0;  // lane keeping only
    return s;
  };
  for (const d::Params* p : {&kA, &kB}) {
    const rd::P rp{p == &kA ? hlad::params::kHlmA : hlad::params::kHlmB};
    g_solver.configure(*p);
    const d::GameResult far = g_solver.solve(keep(14.4, 50, 14.85));
    assert_int_equal(far.alpha, 0);
    assert_true(far.hv_ax.to_double() > 0.0);
    assert_true(rd::solve(rp, rsit(keep(14.4, 50, 14.85))).res.hv_ax > 0.0);  // the double reference too
    const d::GameResult near = g_solver.solve(keep(12, 12.5, 12.5));
    assert_true(near.hv_ax.to_double() <= 0.0);
    assert_true(rd::solve(rp, rsit(keep(12, 12.5, 12.5))).res.hv_ax <= 0.0);
  }
}

// The lane-change reason (docs/model.md, "Decision rules"; lc_reason_dv 1 m/s, lc_reason_time 8 s,
// lc_reason_headway 4 s, v_max 16.67): a leader at 5 m/s matters up to (16.67 - 5) * 8 + 5 * 4 =
// 113.4 m of bumper gap, one at 15.66 m/s up to 1.01 * 8 + 15.66 * 4 = 70.7 m, one at 15.7 m/s or
// faster never; no leader, no reason. Against the reference over a grid.
static void test_lane_change_reason_matches_hand_numbers_and_reference(void**) {
  const auto holds = [](double gap, double v) {
    return d::leader_holds_back(kA, car(0, -3, 12), car(gap + 4.5, -3, v));
  };
  assert_true(holds(113.0, 5));
  assert_false(holds(114.0, 5));
  assert_true(holds(70.5, 15.66));
  assert_false(holds(71.0, 15.66));
  assert_false(holds(1.0, 15.7));
  assert_false(d::leader_holds_back(kA, car(0, -3, 12), none()));
  const rd::P rp{hlad::params::kHlmA};
  int agree = 0, n = 0;
  for (double gap = -2; gap <= 150; gap += 0.77) {
    for (double v = 0; v <= 17; v += 0.29) {
      rd::Car h;
      h.valid = true;
      h.y = -3;
      rd::Car l = h;
      l.x = gap + 4.5;
      l.v = v;
      agree += holds(gap, v) == rd::leader_holds_back(rp, h, l) ? 1 : 0;
      ++n;
    }
  }
  std::printf("lane-change reason fixed vs double: %d/%d agree\n", agree, n);
  assert_true(agree >= n - n / 500);
  // The lane's offer: its first vehicle's speed within that range, whatever the speed: 15.7 m/s 30 m
  // ahead (range 0.97 * 8 + 15.7 * 4 = 70.6 m) offers 15.7, not v_max; 80 m ahead it offers v_max; a
  // car above v_max offers v_max.
  const auto offer = [](double gap, double v) {
    return d::lane_offer(kA, car(0, -3, 12), car(gap + 4.5, -3, v)).to_double();
  };
  HLAD_ASSERT_NEAR(offer(30, 15.7), 15.7, 1e-4);
  HLAD_ASSERT_NEAR(offer(30, 5), 5.0, 1e-4);
  HLAD_ASSERT_NEAR(offer(80, 15.7), kA.v_max.to_double(), 1e-9);
  HLAD_ASSERT_NEAR(offer(30, 20), kA.v_max.to_double(), 1e-9);
  rd::Car h, l;
  h.valid = l.valid = true;
  l.x = 34.5;
  l.v = 15.7;
  HLAD_ASSERT_NEAR(rd::lane_offer(rp, h, l), 15.7, 1e-9);
}

// The lane's pace (docs/model.md, "Decision rules", "The lane's offer"): the offer is the slowest of
// the target lane's vehicles within the reason's range, not its first one alone. Host (0, -3) at
// 12 m/s, its leader 20 m ahead at 11.5 m/s (holds it back: range 5.17 * 8 + 11.5 * 4 = 87.4 m);
// the left lane's first car 20 m ahead at 15 m/s (a gain of 3.5 m/s), a truck beyond it at 10 m/s:
// within its range ((16.67 - 10) * 8 + 10 * 4 = 93.4 m) at 60 m the lane offers 10 m/s, no gain
// (no reason); at 100 m it is out of range and the lane offers 15 m/s (a reason). A faster car
// beyond the first never raises the offer; the truck counts where it is going: leaving the lane
// (at 60 m in it, moving right at 1 m/s) it is not the pace, moving in (from the host's lane) it
// is. Firmware, side choice and double reference alike.
static void test_lane_offer_is_the_lane_pace_within_range(void**) {
  const rd::P rp{hlad::params::kHlmA};
  const double v_max = kA.v_max.to_double();
  struct Case {
    double pace_gap, pace_v, pace_y, pace_vy, offer;
    bool reason, is_pace;
  };
  const Case cases[] = {{60, 10, 1, 0, 10, false, true},    {100, 10, 1, 0, 15, true, false},
                        {60, 16, 1, 0, 15, true, true},     {-1, 0, 1, 0, 15, true, false},
                        {60, 10, 0.5, -1, 15, true, false}, {60, 10, -2, 1, 10, false, true}};
  for (const Case& c : cases) {
    d::VehicleObs objects[d::kMaxObjects] = {};
    objects[0] = car(20 + 4.5, -3, 11.5);
    objects[1] = car(20 + 4.5, 1, 15);
    if (c.pace_gap > 0) {
      objects[2] = car(c.pace_gap + 4.5, c.pace_y, c.pace_v);
      objects[2].v_y = MetersPerSecond::from_double(c.pace_vy);
    }
    const d::VehicleObs host = car(0, -3, 12);
    const hlad::vehicle::State ego{host.v_x, host.yaw, host.x, host.y};
    const d::Scene sc = d::interpret_scene(kA, ego, 0, objects);
    assert_int_equal(sc.left.nv_leader_index, 1);
    assert_int_equal(sc.left.pace_index, c.is_pace ? 2 : -1);
    const d::VehicleObs none_obs = none();
    const d::VehicleObs pace = sc.left.pace_index >= 0 ? objects[sc.left.pace_index] : none_obs;
    HLAD_ASSERT_NEAR(d::lane_offer(kA, host, objects[1], pace).to_double(), std::min(c.offer, v_max), 1e-3);
    assert_int_equal(d::choose_side(kA, host, 0, sc, objects, 0).side, -1);  // two lanes: the one side
    d::Situation s = situation(host, objects[0], none(), objects[1]);
    s.lane_pace = pace;
    const d::GameResult r = g_solver.solve(s);
    assert_int_equal(r.reason, c.reason);
    rd::Car cars[2];
    int n = 0;
    cars[n++] = rcar(objects[1]);
    if (c.pace_gap > 0) cars[n++] = rcar(objects[2]);
    const rd::Roles roles = rd::target_lane_roles(rp, rcar(host), cars, n, 1.0);
    assert_int_equal(roles.nv_leader, 0);
    assert_int_equal(roles.pace, c.is_pace ? 1 : -1);
    const rd::Game g = rd::solve(rp, rsit(s));
    assert_int_equal(g.res.reason, c.reason);
    HLAD_ASSERT_NEAR(rd::lane_offer(rp, rcar(host), cars[0], roles.pace >= 0 ? cars[roles.pace] : rd::Car{}),
                     std::min(c.offer, v_max), 1e-9);
  }
}

// The lane a leader leaves (docs/model.md, "Decision rules"; lc_leave_offset 1 m, lc_leave_v_y
// 0.3 m/s): host (0, -3) at 12 m/s in the right lane, the left lane's first car 20 m ahead at
// 15 m/s. Its leader 30 m ahead at 11.5 m/s in the host's lane holds it back and the left lane
// gains 3.5 m/s: a reason. The same leader pulling out of the left lane into the host's (centre at
// -1.5 or -2.5, moving right at 1 m/s) leaves that lane for being held back there: the lane offers
// at most its 11.5 m/s, no reason; 1.2 m off the centre towards the left with no lateral speed (a
// track new in its slot) the same; 0.5 m off moving right at 0.2 m/s (below lc_leave_v_y), or
// 0.5 m off to the right (the other side) moving left, the reason stays. Three lanes, the host in
// the middle with the same leader pulling out of the right lane and both neighbour lanes gaining:
// the side is the left even when the left found no room in its last solve (the right lane is the
// one the leader leaves). Firmware and double reference alike.
static void test_a_leader_leaving_a_lane_gives_no_reason_to_change_into_it(void**) {
  const rd::P rp{hlad::params::kHlmA};
  struct Case {
    double y, vy;
    bool reason;
  };
  const Case cases[] = {{-3, 0, true},    {-1.5, -1, false},  {-2.5, -1, false},
                        {-1.8, 0, false}, {-2.5, -0.2, true}, {-3.5, 1, true}};
  for (const Case& c : cases) {
    d::VehicleObs leader = car(30 + 4.5, c.y, 11.5);
    leader.v_y = MetersPerSecond::from_double(c.vy);
    const d::VehicleObs lane_first = car(20 + 4.5, 1, 15);
    d::Situation s = situation(car(0, -3, 12), leader, none(), lane_first);
    s.leader_side = d::leader_leaves(kA, leader, s.y_lane);
    assert_int_equal(s.leader_side, rd::leader_leaves(rp, rcar(leader), -3.0));
    assert_int_equal(s.leader_side, c.reason ? (c.vy > 0 ? 1 : 0) : -1);
    g_solver.configure(kA);
    assert_int_equal(g_solver.solve(s).reason, c.reason);
    assert_int_equal(rd::solve(rp, rsit(s)).res.reason, c.reason);
    const double offer = d::side_offer(kA, s.host, leader, s.leader_side, -1, lane_first, none()).to_double();
    HLAD_ASSERT_NEAR(offer, c.reason ? 15.0 : 11.5, 1e-3);
  }
  // three lanes, the host in the middle (y 1), the leader pulling out of the right lane
  d::Params p3 = kA;
  p3.lanes = hlad::road::with_count(kA.lanes, 3);
  rd::P rp3{hlad::params::kHlmA};
  rp3.r.left_road_edge = rp3.r.right_road_edge + 3 * rp3.r.lane_width;
  for (const double vy : {0.0, 1.0}) {
    d::VehicleObs objects[d::kMaxObjects] = {};
    objects[0] = car(30 + 4.5, vy > 0 ? -0.5 : 1, 11.5);
    objects[0].v_y = MetersPerSecond::from_double(vy);
    objects[1] = car(20 + 4.5, 5, 15);   // the left lane's first car
    objects[2] = car(20 + 4.5, -3, 15);  // the right lane's
    const d::VehicleObs host = car(0, 1, 12);
    const hlad::vehicle::State ego{host.v_x, host.yaw, host.x, host.y};
    const d::Scene sc = d::interpret_scene(p3, ego, 1, objects);
    assert_int_equal(sc.leader_index, 0);
    const int8_t ls = d::leader_leaves(p3, objects[0], host.y);
    const int8_t fw = d::choose_side(p3, host, 1, sc, objects, -1, ls).side;
    rd::Car cars[3] = {rcar(objects[0]), rcar(objects[1]), rcar(objects[2])};
    const rd::Side ref =
        rd::choose_side(rp3, 3, 1, rcar(host), cars[0], &cars[1], &cars[2], -1, nullptr, nullptr, ls);
    assert_int_equal(fw, vy > 0 ? -1 : 1);  // no room on the left last time: the right, unless it is left
    assert_int_equal(ref.side, fw);
  }
}

// Patience (docs/model.md, "Decision rules"; lc_patience_dv 0.5 m/s, v_max 16.67): host (0, -3) at
// 16 m/s following a leader 20 m ahead at 16.07 m/s (0.6 m/s below v_max, below lc_reason_dv: no
// instantaneous reason), the left lane free. The flag off: no reason, lane keeping, as without
// patience. On: a reason and a change to the left. On with the leader at 16.3 m/s (0.37 below v_max)
// or with the left lane's first car 20 m ahead at 16.47 m/s (a gain of 0.4 m/s): no reason. The
// 5 m/s leader's reason holds either way. Firmware and double reference alike; then a grid of
// leader gaps and speeds with the flag on and off, the reason fixed vs double.
static void test_patience_makes_a_slightly_slower_leader_a_reason(void**) {
  const rd::P rp{hlad::params::kHlmA};
  struct Case {
    double v_lead, lane_v;  // lane_v < 0: the left lane empty
    bool patient, reason;
  };
  const Case cases[] = {{16.07, -1, false, false},   {16.07, -1, true, true},    {16.3, -1, true, false},
                        {16.07, 16.47, true, false}, {16.07, 16.67, true, true}, {5, -1, false, true},
                        {5, -1, true, true}};
  for (const Case& c : cases) {
    d::Situation s = situation(car(0, -3, 16), car(20 + 4.5, -3, c.v_lead), none(),
                               c.lane_v < 0 ? none() : car(20 + 4.5, 1, c.lane_v));
    s.patient = c.patient;
    assert_int_equal(d::leader_reason(kA, s.host, s.leader, c.patient),
                     c.v_lead <= 15.67 || (c.patient && c.v_lead <= 16.17));
    g_solver.configure(kA);
    const d::GameResult r = g_solver.solve(s);
    const rd::Game g = rd::solve(rp, rsit(s));
    std::printf(
        "patience: leader %.2f lane %.2f patient %d: reason %d/%d room %d alpha %d/%d a_x %.1f/%.1f\n",
        c.v_lead, c.lane_v, c.patient, r.reason, g.res.reason, r.room, r.alpha, g.res.alpha,
        r.hv_ax.to_double(), g.res.hv_ax);
    assert_int_equal(r.reason, c.reason);
    assert_int_equal(g.res.reason, c.reason);
    if (c.v_lead > 16.0 && c.lane_v < 0) {  // the left lane free: a change exactly with the reason
      assert_int_equal(r.alpha, c.reason ? -1 : 0);
      assert_int_equal(g.res.alpha, r.alpha);
    }
  }
  int agree = 0, n = 0;
  for (const bool patient : {false, true}) {
    for (double gap = 0; gap <= 90; gap += 3.7) {
      for (double v = 14.5; v <= 17; v += 0.07) {
        d::Situation s = situation(car(0, -3, 15), car(gap + 4.5, -3, v), none(), none());
        s.patient = patient;
        g_solver.configure(kA);
        agree += g_solver.solve(s).reason == rd::solve(rp, rsit(s)).res.reason ? 1 : 0;
        ++n;
      }
    }
  }
  std::printf("patience reason fixed vs double: %d/%d agree\n", agree, n);
  assert_true(agree >= n - n / 100);
}

// No swerve past the leader (docs/model.md, "Decision rules"): in a free choice the lane-change rows
// clear of the origin-lane leader are those below the first that meets it, in the firmware as in
// the reference; scenes where some change row meets the leader, over a grid of gaps and speeds.
static void test_change_rows_clear_of_the_leader_are_the_slow_ones(void**) {
  const rd::P rp{hlad::params::kHlmA};
  int scenes = 0, agree = 0;
  for (double gap = 2; gap <= 30; gap += 1.0) {
    for (double vl = 0; vl <= 10; vl += 1.0) {
      for (double vh : {8.0, 12.0, 16.0}) {
        const d::Situation s = situation(car(0, -3, vh), car(gap + 4.5, -3, vl), none(), none());
        g_solver.configure(kA);
        g_solver.solve(s);
        const rd::Game rg = rd::solve(rp, rsit(s));
        bool any_meets = false, clear_after_meeting = false, same = true;
        for (int k = 0; k < 13; ++k) {
          const bool in = g_solver.row_in_set(13 + k);
          clear_after_meeting = clear_after_meeting || (any_meets && in);
          any_meets = any_meets || rg.meets_leader[13 + k];
          same = same && in == rg.row_ok[13 + k];
        }
        if (!any_meets) continue;
        ++scenes;
        agree += same ? 1 : 0;
        assert_false(clear_after_meeting);
      }
    }
  }
  std::printf("change rows near the leader: %d scenes, rows in the set as the reference's in %d\n", scenes,
              agree);
  assert_true(scenes > 200);
  assert_true(agree >= scenes - scenes / 50);
}

// Neighbour alongside at the same speed: the trigger fires, keep lane, slow down behind the leader.
static void test_neighbour_alongside_fires_trigger_and_host_slows_behind_leader(void**) {
  for (const d::Params* p : {&kA, &kB}) {
    const d::VehicleObs host = car(-100, -3, 12);
    const d::VehicleObs nv = car(-101, 1, 12, 0.5);
    assert_true(d::apf_risk(*p, host, nv) > p->apf_y_sf);
    const d::Situation s = situation(host, car(-80, -3, 5), nv, none());
    g_solver.configure(*p);
    const d::GameResult r = g_solver.solve(s);
    assert_int_equal(r.alpha, 0);
    assert_true(r.hv_ax.to_double() < 0.0);
    std::printf("alongside: alpha %d, a_x %.1f\n", r.alpha, r.hv_ax.to_double());
  }
}

// Free road: keep lane, accelerate towards v_max; at v_max: hold (tie -> smaller |a_x|).
static void test_free_road_keeps_lane_and_accelerates(void**) {
  for (const d::Params* p : {&kA, &kB}) {
    g_solver.configure(*p);
    d::GameResult r = g_solver.solve(situation(car(0, -3, 10), none(), none(), none()));
    assert_int_equal(r.alpha, 0);
    HLAD_ASSERT_NEAR(r.hv_ax.to_double(), 2.0, 1e-9);
    r = g_solver.solve(situation(car(0, -3, 16.67), none(), none(), none()));
    assert_int_equal(r.alpha, 0);
    HLAD_ASSERT_NEAR(r.hv_ax.to_double(), 0.0, 1e-9);
  }
}

// An aggressive neighbour (high kappa) makes the host yield where a conservative one does not
// (interaction case 3 geometry: NV 10 m behind at equal speed). HLM-B does not yield up to kappa 0.7.
static void test_aggressive_neighbour_makes_host_yield(void**) {
  const auto run = [](const d::Params& p, double k_nv) {
    g_solver.configure(p);
    return g_solver.solve(situation(car(-100, -3, 12), car(-65, -3, 5), car(-110, 1, 12, k_nv), none()));
  };
  assert_int_equal(run(kA, 0.8).alpha, 0);
  assert_int_equal(run(kA, 0.3).alpha, -1);
  assert_int_equal(run(kB, 0.7).alpha, -1);
  assert_int_equal(run(kB, 0.3).alpha, -1);
  std::printf("case 3: HLM-A kappa_nv 0.8 -> a=%d ax=%.1f; 0.3 -> a=%d; HLM-B 0.7 -> a=%d\n",
              run(kA, 0.8).alpha, run(kA, 0.8).hv_ax.to_double(), run(kA, 0.3).alpha, run(kB, 0.7).alpha);
}

// The game works on host-relative X: shifting the whole scene along X changes nothing.
static void test_game_is_invariant_to_a_shift_along_x(void**) {
  const auto scene = [](double x0) {
    return situation(car(x0, -3, 12), car(x0 + 30, -3, 5), car(x0 - 12, 1, 13, 0.6), car(x0 + 25, 1, 9));
  };
  g_solver.configure(kA);
  const d::GameResult a = g_solver.solve(scene(-100));
  d::Cost ha[26][13];
  for (int r = 0; r < 26; ++r)
    for (int c = 0; c < 13; ++c) ha[r][c] = g_solver.host_cost(r, c);
  const d::GameResult b = g_solver.solve(scene(5000));
  assert_int_equal(a.alpha, b.alpha);
  assert_int_equal(a.hv_ax.raw(), b.hv_ax.raw());
  assert_int_equal(a.nv_ax.raw(), b.nv_ax.raw());
  for (int r = 0; r < 26; ++r)
    for (int c = 0; c < 13; ++c) assert_int_equal(ha[r][c].raw(), g_solver.host_cost(r, c).raw());
}

// The solve runs in slices and finishes within kCyclesPerSolve.
static void test_solver_finishes_within_ten_slices(void**) {
  g_solver.configure(kA);
  g_solver.start(situation(car(-100, -3, 12), car(-65, -3, 5), car(-110, 1, 12, 0.5), none()));
  int n = 0;
  while (!g_solver.run_slice() && n < 100) ++n;
  std::printf("slices used: %d (static bound %d); model steps/solve %d, pair samples %d, APF tests %d\n",
              g_solver.slices_used(), d::GameSolver::slices_needed(), d::kModelStepsPerSolve,
              d::kPairSamplesPerSolve, d::kApfEvalsPerSolve);
  assert_true(g_solver.slices_used() <= d::kCyclesPerSolve);
}

namespace {
d::Inputs g_in;
d::Decider g_dec;
void set_inputs(double x, double y, double v, double yaw = 0) {
  g_in.ego = hlad::vehicle::State{MetersPerSecond::from_double(v), Radians::from_double(yaw),
                                  Meters::from_double(x), Meters::from_double(y)};
}
d::Outputs run_cycles(int n) {
  d::Outputs o{};
  for (int i = 0; i < n; ++i) o = g_dec.step(g_in);
  return o;
}
}  // namespace

// The lane a leader leaves in the decider (lc_leave_hold 3 s): host (-100, -3) at 12 m/s, its leader
// 25 m ahead at 5 m/s (a reason, the left lane free: the scene of the state machine's test, which
// starts a change at the first solve). The leader pulling in from the left lane (1.5 m off the
// host's lane centre, moving right at 1 m/s) for 1 s: no change; centred, the same track, for 2.5 s
// more: still none (the hold); once the hold is over the change starts. A different track centred
// after the same pull-in is not held: the change starts at once.
static void test_decider_holds_the_lane_a_leader_left(void**) {
  for (const bool same_track : {true, false}) {
    g_dec.configure(kA);
    g_in = d::Inputs{};
    g_in.ego_kappa = Q16::from_double(0.5);
    for (auto& o : g_in.objects) o = none();
    g_in.objects[0] = car(-75, -1.5, 5);
    g_in.objects[0].v_y = MetersPerSecond::from_double(-1.0);
    g_in.objects[0].track_id = 7;
    g_in.objects[1] = car(-150, 1, 10, 0.5);  // NV far behind
    g_in.objects[1].track_id = 8;
    set_inputs(-100, -3, 12);
    d::Outputs o = run_cycles(100);
    assert_int_equal(o.lc_state, 0);  // pulling in: the left lane offers at most 5 m/s
    g_in.objects[0] = car(-75, -3, 5);
    g_in.objects[0].track_id = same_track ? 7 : 9;
    o = run_cycles(same_track ? 250 : 30);
    assert_int_equal(o.lc_state, same_track ? 0 : 1);
    if (same_track) {
      o = run_cycles(100);  // the hold (300 cycles from the last pulling-in cycle) is over
      assert_int_equal(o.lc_state, 1);
      assert_int_equal(o.alpha, -1);
    }
  }
}

// Patience in the decider (lc_patience_time 15 s, 1500 cycles): host (-100, -3) at 16 m/s, its leader
// (track 7) 25 m ahead at 16.07 m/s, the left lane free (a car 100 m behind at 10 m/s). No change
// for 14 s; after 15.2 s a change to the left. A new leader (track 9) in the same place after 14 s
// restarts the timer: no change 14 s later, one after 15.2 s; the same leader at 16.4 m/s (0.27 below
// v_max) for 0.1 s after 14 s restarts it as well.
static void test_decider_times_the_patience_with_the_same_leader(void**) {
  for (int variant = 0; variant < 3; ++variant) {
    g_dec.configure(kA);
    g_in = d::Inputs{};
    g_in.ego_kappa = Q16::from_double(0.5);
    for (auto& o : g_in.objects) o = none();
    g_in.objects[0] = car(-75, -3, 16.07);
    g_in.objects[0].track_id = 7;
    g_in.objects[1] = car(-200, 1, 10, 0.5);
    g_in.objects[1].track_id = 8;
    set_inputs(-100, -3, 16);
    d::Outputs o = run_cycles(1400);
    assert_int_equal(o.lc_state, 0);
    if (variant > 0) {
      if (variant == 1) {
        g_in.objects[0].track_id = 9;
      } else {
        g_in.objects[0].v_x = MetersPerSecond::from_double(16.4);
        o = run_cycles(10);
        assert_int_equal(o.lc_state, 0);
        g_in.objects[0].v_x = MetersPerSecond::from_double(16.07);
      }
      o = run_cycles(1400);
      assert_int_equal(o.lc_state, 0);
    }
    o = run_cycles(120);
    assert_int_equal(o.lc_state, 1);
    assert_int_equal(o.alpha, -1);
  }
}

// State machine: start, keep, abort before the line, complete after the line.
static void test_state_machine_start_keep_abort_complete(void**) {
  g_dec.configure(kA);
  g_in = d::Inputs{};
  g_in.ego_kappa = Q16::from_double(0.5);
  for (auto& o : g_in.objects) o = none();
  g_in.objects[0] = car(-75, -3, 5);        // slow leader
  g_in.objects[1] = car(-150, 1, 10, 0.5);  // NV far behind
  set_inputs(-100, -3, 12);
  d::Outputs o = run_cycles(9);
  assert_int_equal(o.lc_state, 0);  // no decision before the first solve completes
  o = run_cycles(1);
  assert_int_equal(o.lc_state, 1);  // started
  assert_int_equal(o.alpha, -1);
  HLAD_ASSERT_NEAR(o.y_target.to_double(), 1.0, 1e-9);
  // kept while the host moves (no trigger)
  set_inputs(-95, -2.0, 12, 0.05);
  o = run_cycles(20);
  assert_int_equal(o.lc_state, 1);
  // a neighbour appears alongside before the line: abort back to the origin lane
  g_in.objects[1] = car(-95, 1, 12, 0.5);
  o = run_cycles(1);
  assert_true(o.trigger);
  assert_int_equal(o.lc_state, 2);
  HLAD_ASSERT_NEAR(o.y_target.to_double(), -3.0, 1e-9);
  // back at the origin centre: lane keeping; the trigger keeps a new change from starting
  set_inputs(-90, -3.0, 12);
  o = run_cycles(30);
  assert_int_equal(o.lc_state, 0);
  assert_int_equal(o.alpha, 0);
  // new start with the neighbour gone, then the trigger after the line: the change completes
  g_in.objects[1] = car(-200, 1, 10, 0.5);
  o = run_cycles(20);  // the solve in flight was started with the neighbour alongside
  assert_int_equal(o.lc_state, 1);
  set_inputs(-85, -0.5, 12, 0.05);         // across the lane line Y = -1
  g_in.objects[1] = car(-85, 1, 12, 0.5);  // now alongside: fires, but too late to abort
  o = run_cycles(1);
  assert_true(o.trigger);
  assert_int_equal(o.lc_state, 1);
  set_inputs(-80, 0.9, 12, 0.0);  // within lc_done_tol of the target centre
  o = run_cycles(1);
  assert_int_equal(o.lc_state, 0);
  HLAD_ASSERT_NEAR(o.y_target.to_double(), 1.0, 1e-9);
  // inhibited: no new change starts
  g_dec.reset();
  g_in.lane_change_inhibited = true;
  g_in.objects[1] = car(-150, 1, 10, 0.5);
  set_inputs(-100, -3, 12);
  o = run_cycles(30);
  assert_int_equal(o.lc_state, 0);
}

// Car following at motorway speed in closed loop (docs/model.md, "Decision rules", the time-gap
// rule): the decider at 100 Hz on a point mass whose acceleration follows the command with the
// simulated powertrain's 0.25 s lag, lane changes inhibited, the speed limit 33.33 m/s; the host at
// 30 m/s 3, 6 and 10 m behind a car holding 29 m/s. Within 25 s the time gap reaches follow_time_gap
// (less 0.05 s) and stays there, the commanded braking is never harder than follow_decel, and the
// gap never falls below gap_min / 2 (no contact).
static void test_motorway_following_opens_the_time_gap_in_closed_loop(void**) {
  const double t_gap = hlad::params::kDecision.follow_time_gap, decel = hlad::params::kDecision.follow_decel;
  const double gap_min = hlad::params::kDecision.gap_min;
  for (const d::Params* p : {&kA, &kB}) {
    for (const double gap0 : {3.0, 6.0, 10.0}) {
      g_dec.configure(*p);
      g_in = d::Inputs{};
      g_in.ego_kappa = Q16::from_double(0.5);
      g_in.speed_limit = MetersPerSecond::from_double(kMotorwayLimit);
      g_in.lane_change_inhibited = true;
      for (auto& o : g_in.objects) o = none();
      const double dt = 0.01, v_lead = 29.0;
      double x = 0, v = 30, a = 0, x_lead = 4.5 + gap0;
      double min_gap = gap0, min_ax = 0, reached = -1, after_min = 1e9;
      for (int k = 0; k < 6000; ++k) {  // 60 s
        g_in.objects[0] = car(x_lead, -3, v_lead);
        set_inputs(x, -3, v);
        const d::Outputs o = g_dec.step(g_in);
        min_ax = std::min(min_ax, o.a_x.to_double());
        a += (o.a_x.to_double() - a) * dt / 0.25;
        v = std::max(0.0, v + a * dt);
        x += v * dt;
        x_lead += v_lead * dt;
        const double gap = x_lead - x - 4.5, tg = gap / std::max(v, 0.1);
        min_gap = std::min(min_gap, gap);
        if (reached < 0 && tg >= t_gap - 0.05) reached = (k + 1) * dt;
        if (reached >= 0) after_min = std::min(after_min, tg);
      }
      std::printf(
          "%s host 30 m/s %.0f m behind 29 m/s: time gap %.2f s reached after %.1f s, then >= %.2f s; "
          "min gap %.2f m, strongest command %.2f m/s^2\n",
          p == &kA ? "HLM-A" : "HLM-B", gap0, t_gap - 0.05, reached, after_min, min_gap, min_ax);
      assert_true(reached >= 0 && reached <= 25.0);
      assert_true(after_min >= t_gap - 0.05);
      assert_true(min_ax >= -decel);
      assert_true(min_gap >= gap_min / 2);
    }
  }
}

// After a completed change no new one starts for lc_hold_time (3 s = 300 cycles), even with a
// reason and room; an abort sets no hold (the state machine test above restarts after one).
static void test_no_new_change_within_the_hold_time_after_one_completes(void**) {
  g_dec.configure(kA);
  g_in = d::Inputs{};
  g_in.ego_kappa = Q16::from_double(0.5);
  for (auto& o : g_in.objects) o = none();
  g_in.objects[0] = car(-75, -3, 5);  // slow leader, the left lane free
  set_inputs(-100, -3, 12);
  d::Outputs o = run_cycles(10);
  assert_int_equal(o.lc_state, 1);
  set_inputs(-80, 0.9, 12);  // within lc_done_tol of the left lane's centre: complete
  o = run_cycles(1);
  assert_int_equal(o.lc_state, 0);
  // now a slow leader ahead in the left lane and the right lane free: a reason and room
  g_in.objects[0] = car(-55, 1, 5);
  const int hold = static_cast<int>(kA.lc_hold_cycles);
  assert_int_equal(hold, 300);
  for (int i = 1; i < hold; ++i) {
    o = g_dec.step(g_in);
    assert_int_equal(o.lc_state, 0);
  }
  o = run_cycles(2 * d::kCyclesPerSolve);  // the first solve started after the hold
  assert_int_equal(o.lc_state, 1);
  assert_int_equal(o.alpha, 1);
  HLAD_ASSERT_NEAR(o.y_target.to_double(), -3.0, 1e-9);
}

// Roles in the target lane (paper Sec. II: after the lane change the vehicle ahead is the LV;
// docs/model.md, "Game"). Hand-derived: host (0, -3), L = 4.5 m, front bumper at X = 2.25 m; a target-lane
// car (Y = 1) whose rear bumper X - 2.25 is at or ahead of 2.25 (X >= 4.5) is entirely ahead: the
// target-lane leader, not the NV; behind or alongside (X < 4.5): an NV candidate (nearest |dx|).
namespace {
d::VehicleObs g_objs[d::kMaxObjects];
d::Scene scene_of(std::initializer_list<d::VehicleObs> cars) {
  for (auto& o : g_objs) o = none();
  int i = 0;
  for (const auto& c : cars) g_objs[i++] = c;
  const hlad::vehicle::State ego{MetersPerSecond::from_double(10), Radians::zero(), Meters::zero(),
                                 Meters::from_double(-3)};
  return d::interpret_scene(kA, ego, 0, g_objs);
}
}  // namespace

static void test_scene_roles_nv_behind_or_alongside_leader_entirely_ahead(void**) {
  d::Scene sc = scene_of({car(5, 1, 14)});  // rear bumper 2.75 > 2.25: entirely ahead
  assert_int_equal(sc.left.nv_index, -1);
  assert_int_equal(sc.left.nv_leader_index, 0);  // the target-lane leader (LV)
  sc = scene_of({car(4.5, 1, 14)});              // rear bumper 2.25 = front bumper: ahead
  assert_int_equal(sc.left.nv_index, -1);
  assert_int_equal(sc.left.nv_leader_index, 0);
  sc = scene_of({car(4.0, 1, 14)});  // rear bumper 1.75 < 2.25: alongside, NV
  assert_int_equal(sc.left.nv_index, 0);
  assert_int_equal(sc.left.nv_leader_index, -1);
  sc = scene_of({car(-10, 1, 10)});  // behind: NV
  assert_int_equal(sc.left.nv_index, 0);
  // Case 3 after the host yielded: V2 passed (8 m ahead, faster), V3 20 m behind. V2 is nearer
  // (|dx| 8 < 20) but entirely ahead: V3 is the NV, and V2 its leader (the target-lane leader).
  sc = scene_of({car(8, 1, 15), car(-20, 1, 11), car(25, -3, 8)});
  assert_int_equal(sc.left.nv_index, 1);
  assert_int_equal(sc.left.nv_leader_index, 0);
  assert_int_equal(sc.leader_index, 2);     // origin-lane leader unchanged
  assert_int_equal(sc.right.nv_index, -1);  // no lane on the right
  // Alongside and nearer than one behind: alongside wins; its leader the car 30 m ahead.
  sc = scene_of({car(-30, 1, 10), car(3, 1, 10), car(30, 1, 10)});
  assert_int_equal(sc.left.nv_index, 1);
  assert_int_equal(sc.left.nv_leader_index, 2);
  // A long vehicle (bus, L = 12 m) 7 m ahead: rear bumper 1 m < 2.25: alongside, NV.
  d::VehicleObs bus = car(7, 1, 12);
  bus.length = Meters::from_double(12.0);
  sc = scene_of({bus});
  assert_int_equal(sc.left.nv_index, 0);
  // Two cars entirely ahead, none behind: the nearer one is the target-lane leader.
  sc = scene_of({car(40, 1, 10), car(12, 1, 10)});
  assert_int_equal(sc.left.nv_index, -1);
  assert_int_equal(sc.left.nv_leader_index, 1);
}

// The same rule in the double reference (rd::target_lane_roles) over random scenes.
// A vehicle counts where its footprint is going (docs/model.md, "Lateral speed of the tracks"):
// in a lane when, now or within the 3 s horizon, it comes within the overlap window (1.8 / 2 +
// 1.8 / 2 + 0.3 = 2.1 m) of the lane's centre. The right-lane car 15 m ahead (Y = -3) moving left
// at 1 m/s reaches Y = 0 in 3 s, 1 m from the left centre: the host's leader and the left lane's
// leader too; at 0.2 m/s (Y = -2.4, 3.4 m from it) it stays in its lane; a left-lane car moving
// right into the host's lane becomes its leader.
static void test_scene_places_a_vehicle_by_where_its_footprint_is_going(void**) {
  d::VehicleObs cut = car(15, -3, 12);
  d::Scene sc = scene_of({cut});
  assert_int_equal(sc.leader_index, 0);
  assert_int_equal(sc.left.nv_leader_index, -1);
  cut.v_y = MetersPerSecond::from_double(1.0);
  sc = scene_of({cut});
  assert_int_equal(sc.leader_index, 0);
  assert_int_equal(sc.left.nv_leader_index, 0);
  assert_true(std::fabs(d::predicted_y(kA, cut, hlad::Seconds::from_double(1.5)).to_double() - (-1.5)) <
              1e-3);
  assert_true(std::fabs(d::predicted_y(kA, cut, hlad::Seconds::from_double(9.0)).to_double() - 1.0) < 1e-3);
  cut.v_y = MetersPerSecond::from_double(0.2);
  sc = scene_of({cut});
  assert_int_equal(sc.left.nv_leader_index, -1);
  d::VehicleObs in = car(20, 1, 12);
  sc = scene_of({in});
  assert_int_equal(sc.leader_index, -1);
  in.v_y = MetersPerSecond::from_double(-1.0);
  sc = scene_of({in});
  assert_int_equal(sc.leader_index, 0);
  // straddling the line without lateral speed: at Y = -1.05, 2.05 m from the left centre, in both
  // lanes; at Y = -0.65 (a sublane car 2.35 m from the host's lane centre: it covers 0.35 m of the
  // host's lane but misses a car at its centre) only in the left lane, so it does not hide the
  // host's real leader 6.8 m ahead (SUMO SL2015, HLM-B dense seed 7 before this rule: a rear-end)
  sc = scene_of({car(15, -1.05, 12)});
  assert_int_equal(sc.leader_index, 0);
  assert_int_equal(sc.left.nv_leader_index, 0);
  sc = scene_of({car(0.7, -0.65, 14.9), car(6.8, -3, 12.8)});
  assert_int_equal(sc.leader_index, 1);
}

// The lateral path found once (GameSolver::start) gives predicted_y at every sample, bit for bit:
// random Y over the road and beyond it, lateral speeds of both signs and zero.
static void test_lateral_path_is_predicted_y(void**) {
  std::mt19937 rng(20261218);
  std::uniform_real_distribution<double> uy(-7.0, 7.0), uvy(-2.5, 2.5);
  int moving = 0;
  for (int n = 0; n < 20000; ++n) {
    d::VehicleObs o = car(10, uy(rng), 12);
    o.v_y = n % 7 == 0 ? MetersPerSecond::zero() : MetersPerSecond::from_double(uvy(rng));
    const d::LateralPath path = d::lateral_path(kA, o);
    moving += path.v_y != MetersPerSecond::zero() ? 1 : 0;
    for (int i = 1; i <= d::kHorizonSamples; ++i) {
      const hlad::Seconds t = hlad::fixed_cast<hlad::Seconds>(d::kSampleDt.mul_int(i));
      assert_int_equal(d::lateral_at(path, t).raw(), d::predicted_y(kA, o, t).raw());
    }
  }
  std::printf("lateral path: 20000 vehicles x %d samples as predicted_y, %d moving\n", d::kHorizonSamples,
              moving);
  assert_true(moving > 8000);  // the rest: off the lanes, or no lateral speed
}

static void test_scene_roles_agree_with_double_reference(void**) {
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> ux(-60, 60), ul(3.5, 13.0), uoff(-1.2, 1.2);
  std::uniform_int_distribution<int> un(0, 6), ulane(0, 1);
  int agree = 0, with_lv_only = 0;
  const int kScenes = 2000;
  for (int k = 0; k < kScenes; ++k) {
    for (auto& o : g_objs) o = none();
    rd::Car rc[d::kMaxObjects];
    const int n = un(rng);
    for (int i = 0; i < n; ++i) {
      d::VehicleObs o = car(ux(rng), (ulane(rng) ? 1.0 : -3.0) + uoff(rng), 10);
      o.length = Meters::from_double(ul(rng));
      if (k % 2 == 1) {  // half the scenes: lane changes under way (a footprint entering a lane)
        o.v_y = MetersPerSecond::from_double(std::round(uoff(rng) * 64.0) / 64.0);
      }
      g_objs[i] = o;
      rc[i] = rcar(o);
    }
    const hlad::vehicle::State ego{MetersPerSecond::from_double(10), Radians::zero(), Meters::zero(),
                                   Meters::from_double(-3)};
    const d::Scene sc = d::interpret_scene(kA, ego, 0, g_objs);
    rd::Car host;
    host.valid = true;
    host.y = -3;
    host.length = hlad::params::kVehicle.length;
    rd::P p{hlad::params::kHlmA};
    const rd::Roles r = rd::target_lane_roles(p, host, rc, n, 1.0);
    if (r.nv == sc.left.nv_index && r.nv_leader == sc.left.nv_leader_index) ++agree;
    if (r.nv < 0 && r.nv_leader >= 0) ++with_lv_only;
  }
  print_message(
      "scene roles: %d of %d random scenes agree with the reference (%d with only a "
      "target-lane leader)\n",
      agree, kScenes, with_lv_only);
  assert_int_equal(agree, kScenes);
  assert_true(with_lv_only > 100);
}

// Closed-loop symptom (interaction case 3 after yielding): the host behind a slow leader, V2 has
// passed and is entirely ahead in the target lane and faster, the gap behind it free. V2 is the
// target-lane leader, so the game has no NV, the safe-gap rule holds behind V2 (the host the rear
// vehicle, slower than V2) and the host starts the change at the first solve.
static void test_host_changes_lane_behind_a_faster_vehicle_that_passed(void**) {
  g_dec.configure(kA);
  g_in = d::Inputs{};
  g_in.ego_kappa = Q16::from_double(0.5);
  for (auto& o : g_in.objects) o = none();
  g_in.objects[0] = car(25, -3, 8);  // slow origin-lane leader
  g_in.objects[1] = car(12, 1, 16);  // V2: passed, 12 m ahead, 6 m/s faster
  set_inputs(0, -3, 10);
  const d::Scene sc = d::interpret_scene(kA, g_in.ego, 0, g_in.objects);
  assert_int_equal(sc.left.nv_index, -1);
  assert_int_equal(sc.left.nv_leader_index, 1);
  const d::Outputs o = run_cycles(10);
  print_message("V2 ahead as target-lane leader: lc_state %d alpha %d a_x %.1f\n", o.lc_state, o.alpha,
                o.a_x.to_double());
  assert_int_equal(o.lc_state, 1);
  assert_int_equal(o.alpha, -1);
  // V2 close ahead and slower (6 m of bumper gap at 8 m/s): the safe-gap rule with the host as the
  // rear vehicle. Row +2, about where the host reaches into the target lane (t = 1 s): host at 11 m
  // and 12 m/s, V2 at 18.5 m, bumper gap 3 m < 12 * 1.0 + 144/8 - 64/8 = 22 m: no room. Row -3
  // falls back first: t = 1 s 8.5 m at 7 m/s, gap 5.5 m >= 7 + 49/8 - 8 = 5.1 m; later the host is
  // slower still: room. But V2 is as slow as the leader: the target lane gains nothing on it, so
  // there is no reason ("Decision rules", the reason) and the host keeps its lane. V2 at 10 m/s (a
  // gain of 2 m/s, 6 m ahead): room behind it for the braking rows, and the change goes in there.
  d::Situation s = situation(car(0, -3, 10), car(25, -3, 8), none(), car(10.5, 1, 8));
  const d::GameResult r = g_solver.solve(s);
  print_message("V2 6 m ahead at 8 m/s: alpha %d a_x %.1f reason %d room %d\n", r.alpha, r.hv_ax.to_double(),
                r.reason, r.room);
  assert_false(r.reason);
  assert_int_equal(r.alpha, 0);
  // Without the reason the pruned solve stops at the first change row with room: every row's room
  // from the solve that evaluates them all (the same result).
  assert_int_equal(g_solver.solve_exhaustive(s).alpha, r.alpha);
  assert_false(g_solver.row_has_room(13 + 12));
  assert_true(g_solver.row_has_room(13 + 2));
  s.nv_leader = car(10.5, 1, 10);
  const d::GameResult& r2 = g_solver.solve(s);
  print_message("V2 6 m ahead at 10 m/s: alpha %d a_x %.1f reason %d room %d\n", r2.alpha,
                r2.hv_ax.to_double(), r2.reason, r2.room);
  assert_true(r2.reason);
  assert_false(g_solver.row_has_room(13 + 12));
  assert_int_equal(r2.alpha, -1);
  assert_true(g_solver.row_has_room(13 + static_cast<int>(std::lround((r2.hv_ax.to_double() + 4.0) * 2.0))));
}

// The predictor's lateral start delay (docs/model.md, "Game"): a lane-change row holds the host's
// Y for pred_lat_delay (here the fitted 1 s = 2 samples and 0.5 s = 1; shipped: 0), counted from the
// change's start, and then moves over at most pred_v_lat_max per second; the double reference
// predicts the same path.
static void test_predictor_lateral_start_delay(void**) {
  for (const double delay : {1.0, 0.5, 0.0}) {
    d::Params fp = kA;
    fp.pred_lat_delay = decltype(fp.pred_lat_delay)::from_double(delay);
    const d::Params* p = &fp;
    rd::P rp{hlad::params::kHlmA};
    rp.m.pred_lat_delay = delay;
    const int hold = static_cast<int>(delay / 0.5);
    const double step_max = rp.d.pred_v_lat_max * 0.5;
    assert_int_equal(rd::lat_hold(rp, 0.0), hold);
    assert_int_equal(rd::lat_hold(rp, delay), 0);
    d::Situation s = situation(car(0, -3, 12), none(), none(), none());
    s.alpha_fixed = true;
    s.fixed_alpha = -1;
    g_solver.configure(*p);
    g_solver.solve(s);
    const rd::Traj rt = rd::predict_host(rp, rcar(s.host), 0.0, 1.0, hold);
    for (int i = 0; i < 6; ++i) {
      const double y = g_solver.host_y(13 + 8, i).to_double();  // a_x = 0
      if (i < hold) HLAD_ASSERT_NEAR(y, -3.0, 1e-3);
      if (i >= hold) assert_true(y > -3.0 + 0.05);
      if (i > 0) assert_true(y - g_solver.host_y(13 + 8, i - 1).to_double() <= step_max + 1e-3);
      HLAD_ASSERT_NEAR(y, rt.y[i], 1e-3);
    }
    s.lc_elapsed = p->pred_lat_delay;  // the delay has run out: the host moves over from the first sample
    g_solver.solve(s);
    assert_true(g_solver.host_y(13 + 8, 0).to_double() > -3.0 + 0.05);
  }
}

// The pass bound (docs/model.md, "Decision rules"): a change in progress past a leader that is
// itself held back keeps the host able to stop behind it while within pass_clearance of it
// sideways. Hand-derived (SUMO traffic, docs/traffic.md): host (0,-3) 12.4 m/s 0.1 s into a change
// to the left, leader (14.5,-3) 11.8 m/s (bumper gap 10 m). a_x = +2: at 1.5 s the host is at
// 20.85 m, 15.4 m/s, its centre about 2 m over (clearance below 1 m with its yaw); the leader at
// 32.2 m: bumper gap 6.85 m < 3.6 + 3.6^2/8 + 2 = 7.2 m -> out. a_x = 0: closing 0.6 m/s, gap
// >= 8.2 m > 2.65 m -> in. Without the flag (a leader with nobody ahead, as V3) +2 stays in.
static void test_pass_bound_limits_the_acceleration_past_a_held_back_leader(void**) {
  d::Situation s = situation(car(0, -3, 12.4), car(14.5, -3, 11.8), none(), none());
  s.alpha_fixed = true;
  s.fixed_alpha = -1;
  s.lc_elapsed = decltype(s.lc_elapsed)::from_double(0.1);
  const rd::P rp{hlad::params::kHlmA};
  g_solver.configure(kA);
  s.leader_may_change = false;
  g_solver.solve(s);
  assert_true(g_solver.row_in_set(13 + 12));
  s.leader_may_change = true;
  const d::GameResult r = g_solver.solve(s);
  assert_false(g_solver.row_in_set(13 + 12));  // a_x = +2
  assert_true(g_solver.row_in_set(13 + 8));    // a_x = 0
  assert_true(g_solver.row_in_set(13 + 0));    // braking is never limited by it
  const rd::Game rg = rd::solve(rp, rsit(s));
  for (int k = 13; k < 26; ++k) assert_int_equal(g_solver.row_in_set(k), rg.row_ok[k]);
  assert_true(r.hv_ax.to_double() < 2.0);
}

// The pass bound holds the host back, not only its acceleration: rows above -pass_decel are bounded.
// Hand-derived (SUMO motorway, docs/traffic.md "Roads"): host (0,-3) at 33 m/s 0.1 s into a change
// to the left, a held-back leader (43,-3) at 22 m/s (bumper gap 38.5 m). a_x = 0: at 1 s the host is
// at 33 m, the leader at 65 m: bumper gap 27.5 m < 11 + 11^2/8 + 2 = 28.1 m while the host is still
// within pass_clearance of it -> out; a_x = -2 and -4 (braking at pass_decel or harder) stay in.
// With pass_decel = 0 (the accelerating rows only) a_x = 0 is in. Firmware and reference agree.
static void test_pass_bound_holds_the_host_back_past_a_held_back_leader(void**) {
  d::Situation s = situation(car(0, -3, 33), car(43, -3, 22), none(), none());
  s.alpha_fixed = true;
  s.fixed_alpha = -1;
  s.lc_elapsed = decltype(s.lc_elapsed)::from_double(0.1);
  s.leader_may_change = true;
  for (const double pass_decel : {2.0, 0.0}) {
    d::Params p = kA;
    p.pass_decel = hlad::MetersPerSecond2::from_double(pass_decel);
    rd::P rp{hlad::params::kHlmA};
    rp.d.pass_decel = pass_decel;
    g_solver.configure(p);
    g_solver.set_speed_limit(hlad::MetersPerSecond::from_double(33.0));
    rp.r.v_max = 33.0;
    g_solver.solve(s);
    assert_int_equal(g_solver.row_in_set(13 + 8), pass_decel == 0.0);  // a_x = 0
    assert_true(g_solver.row_in_set(13 + 4));                          // a_x = -2
    assert_true(g_solver.row_in_set(13 + 0));                          // a_x = -4
    const rd::Game rg = rd::solve(rp, rsit(s));
    for (int k = 13; k < 26; ++k) assert_int_equal(g_solver.row_in_set(k), rg.row_ok[k]);
  }
}

// Overlap exclusion extended to the leaders (docs/model.md, "Decision rules"): a lane-keeping strategy
// predicted to run into the origin-lane leader is out of the set. Hand-derived: host (0,-3) 12 m/s, leader
// (20,-3) 5 m/s; window |dx| < 4.5 + 2 = 6.5 m. a_x = +2: at t = 2 s host 28 m, leader 30 m ->
// overlap; a_x = -4: the host stops at t = 3 s at 18 m, leader 35 m -> clear.
static void test_strategy_predicted_to_hit_the_leader_is_excluded(void**) {
  d::Situation s = situation(car(0, -3, 12), car(20, -3, 5), none(), none());
  s.alpha_side = 0;
  g_solver.configure(kA);
  const d::GameResult r = g_solver.solve(s);
  const rd::Game rg = rd::solve(rd::P{hlad::params::kHlmA}, rsit(s));
  assert_false(g_solver.row_in_set(12));  // a_x = +2
  assert_true(g_solver.row_in_set(0));    // a_x = -4
  int excluded = 0;
  for (int k = 0; k < 13; ++k) {
    assert_int_equal(g_solver.row_in_set(k), rg.row_ok[k]);
    excluded += g_solver.row_in_set(k) ? 0 : 1;
  }
  assert_true(r.hv_ax.to_double() <= 0.0);
  // The target-lane leader in a lane-change row: host (0,-3) 12 m/s changing left, the NV far
  // behind, the NV's leader (25,+1) at 6 m/s: alpha = -1 with a_x = +2 reaches it (X_h - X_l =
  // t^2 + 6t - 25 = -3.75 m at 2.5 s, the host by then in the target lane), -4 does not (18 m vs 43 m).
  d::Situation t = situation(car(0, -3, 12), none(), car(-60, 1, 10), car(25, 1, 6));
  t.alpha_fixed = true;
  t.fixed_alpha = -1;
  g_solver.solve(t);
  const rd::Game rt = rd::solve(rd::P{hlad::params::kHlmA}, rsit(t));
  assert_false(g_solver.row_in_set(13 + 12));
  assert_true(g_solver.row_in_set(13 + 0));
  for (int k = 0; k < 26; ++k) assert_int_equal(g_solver.row_in_set(k), rt.row_ok[k]);
  // The same target-lane leader with no NV (interpret_scene puts it in the nv_leader slot): one
  // column, no NV strategy, the same rows excluded by the same hand numbers.
  t.neighbour = none();
  const d::GameResult& rn = g_solver.solve(t);
  const rd::Game rtn = rd::solve(rd::P{hlad::params::kHlmA}, rsit(t));
  assert_int_equal(g_solver.cols(), 1);
  assert_int_equal(rtn.cols, 1);
  HLAD_ASSERT_NEAR(rn.nv_ax.to_double(), 0.0, 0.0);
  assert_false(g_solver.row_in_set(13 + 12));
  assert_true(g_solver.row_in_set(13 + 0));
  for (int k = 0; k < 26; ++k) assert_int_equal(g_solver.row_in_set(k), rtn.row_ok[k]);
  HLAD_ASSERT_NEAR(rn.hv_ax.to_double(), rtn.res.hv_ax, 0.0);
  std::printf("leader 20 m ahead at 5 m/s: %d of 13 lane-keeping a_x excluded, chosen a_x %.1f\n", excluded,
              r.hv_ax.to_double());
}

// Every strategy excluded: the strongest braking in the current lane (alpha 0, a_x = -4, kind kNone).
// Host 12 m/s 8 m behind a stopped leader (braking at -4 still overlaps at t = 0.5 s: 5.5 m < 6.5 m),
// and the lane change blocked by a neighbour alongside (trigger, overlap).
static void test_all_strategies_excluded_falls_back_to_strongest_braking(void**) {
  for (const d::Params* p : {&kA, &kB}) {
    const d::Situation s = situation(car(0, -3, 12), car(8, -3, 0), car(0, 1, 12, 0.5), none());
    g_solver.configure(*p);
    const d::GameResult r = g_solver.solve(s);
    const rd::Game rg = rd::solve(rd::P{p == &kA ? hlad::params::kHlmA : hlad::params::kHlmB}, rsit(s));
    g_solver.solve_exhaustive(s);  // every row's cells, played or not
    for (int rr = 0; rr < 26; ++rr)
      for (int c = 0; c < 13; ++c) assert_false(g_solver.cell_feasible(rr, c));
    assert_int_equal(r.alpha, 0);
    HLAD_ASSERT_NEAR(r.hv_ax.to_double(), -4.0, 1e-9);
    assert_int_equal(static_cast<int>(r.kind), static_cast<int>(d::SolutionKind::kNone));
    assert_int_equal(rg.res.kind, 0);
    HLAD_ASSERT_NEAR(rg.res.hv_ax, -4.0, 1e-12);
  }
}

// The abort's stop check against hand numbers and the double reference: host 12 m/s, leader 5 m/s
// (closing 7): needed bumper gap 7*1.0 + 49/8 + 2 = 15.125 m, i.e. a centre gap of 19.625 m.
static void test_abort_stop_check_matches_hand_numbers(void**) {
  const rd::P rp{hlad::params::kHlmA};
  assert_true(d::can_stop_behind(kA, car(0, -3, 12), car(19.8, -3, 5)));
  assert_false(d::can_stop_behind(kA, car(0, -3, 12), car(19.4, -3, 5)));
  assert_true(d::can_stop_behind(kA, car(0, -3, 12), none()));
  assert_true(d::can_stop_behind(kA, car(0, -3, 5), car(5, -3, 8)));  // not closing
  int agree = 0, n = 0;
  for (double gap = 5; gap <= 60; gap += 0.37) {
    for (double vh = 0; vh <= 16.7; vh += 1.3) {
      const d::VehicleObs h = car(0, -3, vh), l = car(gap, -3, 5);
      agree += d::can_stop_behind(kA, h, l) == rd::can_stop_behind(rp, rcar(h), rcar(l)) ? 1 : 0;
      ++n;
    }
  }
  std::printf("stop check fixed vs double: %d/%d agree\n", agree, n);
  assert_int_equal(agree, n);
}

// The abort rule (docs/model.md, "Decision rules"): the trigger before the line aborts only while the host
// can still stop behind the origin-lane leader; otherwise the change completes (and the game keeps a feasible
// a_x for it).
static void test_abort_taken_when_it_can_stop_else_change_completes(void**) {
  const auto start_change = [] {
    g_dec.configure(kA);
    g_in = d::Inputs{};
    g_in.ego_kappa = Q16::from_double(0.5);
    for (auto& o : g_in.objects) o = none();
    g_in.objects[0] = car(-75, -3, 5);
    g_in.objects[1] = car(-150, 1, 10, 0.5);
    set_inputs(-100, -3, 12);
    const d::Outputs o = run_cycles(10);
    assert_int_equal(o.lc_state, 1);
  };
  // Leader 22 m ahead (centre), closing 7 m/s: needs 19.6 m -> can stop: abort.
  start_change();
  set_inputs(-97, -2.0, 12, 0.05);
  g_in.objects[0] = car(-75, -3, 5);
  g_in.objects[1] = car(-97, 1, 12, 0.5);  // alongside: fires
  d::Outputs o = run_cycles(1);
  assert_true(o.trigger);
  assert_int_equal(o.lc_state, 2);
  // Leader 25 m ahead, closing 11 m/s: needs 11*1.0 + 121/8 + 2 + 4.5 = 32.6 m -> cannot: completes.
  // The NV (kappa 0.8) 4 m behind at 12 m/s fires; the host, faster, can pull ahead of it.
  start_change();
  set_inputs(-89, -1.6, 16, 0.05);
  g_in.objects[0] = car(-64, -3, 5);
  g_in.objects[1] = car(-93, 1, 12, 0.8);
  o = run_cycles(1);
  assert_true(o.trigger);
  assert_int_equal(o.lc_state, 1);
  HLAD_ASSERT_NEAR(o.y_target.to_double(), 1.0, 1e-9);
  o = run_cycles(10);      // still firing a full solve later: kept, and a_x from a feasible cell (the
  assert_true(o.trigger);  // trigger does not exclude the cells of a started change)
  assert_int_equal(o.lc_state, 1);
  assert_int_not_equal(static_cast<int>(o.solution), static_cast<int>(d::SolutionKind::kNone));
  std::printf("abort refused (cannot stop): change kept, a_x %.1f, solution %d\n", o.a_x.to_double(),
              static_cast<int>(o.solution));
}

// The supported ranges (check_params): each kind of unsupported set is refused with its reason.
// The cost bound by hand for HLM-A (v_max 16.67, omega_vlat 3, omega_slat 8, eps_gap 1, k_e 8 and
// vartheta 0.15088, k_c 0.01343, set here so that a calibration does not move the hand number):
// 6 (k_slat (3 * 277.89 + 8) + 0.15088 * 8 * 277.89 + 0.01343 * 16) <= 2^31 / 2048 holds up to
// k_slat = 207.24.
static void test_params_check_refuses_unsupported_sets(void**) {
  using hlad::params::Decision;
  using hlad::params::Model;
  const auto model = [](auto change) {
    Model m = hlad::params::kHlmA;
    change(m);
    return d::check_params(m);
  };
  const auto decision = [](auto change) {
    Decision dp = hlad::params::kDecision;
    change(dp);
    return d::check_params(hlad::params::kHlmA, dp);
  };
  assert_true(d::check_params(hlad::params::kHlmA) == d::ParamsCheck::kOk);
  assert_true(d::check_params(hlad::params::kHlmB) == d::ParamsCheck::kOk);
  assert_true(model([](Model& m) { m.apf_a = 2.5; }) == d::ParamsCheck::kApfShape);
  assert_true(model([](Model& m) { m.apf_a = 5.0; }) == d::ParamsCheck::kApfShape);
  assert_true(model([](Model& m) { m.apf_eps = 0.05; }) == d::ParamsCheck::kApfShape);
  assert_true(model([](Model& m) { m.apf_y_sf = 0.0; }) == d::ParamsCheck::kApfShape);
  assert_true(model([](Model& m) { m.apf_lambda0 = -1.0; }) == d::ParamsCheck::kApfShape);
  assert_true(model([](Model& m) { m.vartheta = -0.1; }) == d::ParamsCheck::kCostWeights);
  assert_true(model([](Model& m) { m.k_c = -0.1; }) == d::ParamsCheck::kCostWeights);
  assert_true(decision([](Decision& dp) { dp.eps_gap = 0.5; }) == d::ParamsCheck::kCostWeights);
  // The cost format at the highest speed limit, 36 m/s (hand-derived): per sample k_slat (3 * 1296 +
  // 8) + 0.15087890625 * 8 * 1296 + 0.013427734375 * 16 = 3896 k_slat + 1564.53, times 6 within
  // 0.95 * 2^31 / 1024 = 1992294.4: k_slat <= 84.83.
  const auto hand_cost = [](Model& m, double k_slat) {
    m.vartheta = 0.15087890625;
    m.k_c = 0.013427734375;
    m.k_slat = k_slat;
  };
  assert_true(model([&](Model& m) { hand_cost(m, 84.0); }) == d::ParamsCheck::kOk);
  assert_true(model([&](Model& m) { hand_cost(m, 85.0); }) == d::ParamsCheck::kCostFormat);
  assert_true(decision([](Decision& dp) { dp.pred_v_min = 0.5; }) == d::ParamsCheck::kPredictor);
  assert_true(decision([](Decision& dp) { dp.overlap_margin_x = -1.0; }) == d::ParamsCheck::kSafetyRules);
  assert_true(decision([](Decision& dp) { dp.abort_decel = 12.0; }) == d::ParamsCheck::kSafetyRules);
  assert_true(decision([](Decision& dp) { dp.abort_t_react = 6.0; }) == d::ParamsCheck::kSafetyRules);
  assert_true(decision([](Decision& dp) { dp.abort_margin = -0.5; }) == d::ParamsCheck::kSafetyRules);
  assert_true(decision([](Decision& dp) { dp.pred_v_lat_max = 0.0; }) == d::ParamsCheck::kPredictor);
  assert_true(decision([](Decision& dp) { dp.gap_t_react = -0.1; }) == d::ParamsCheck::kGapRule);
  assert_true(decision([](Decision& dp) { dp.gap_t_react = 5.5; }) == d::ParamsCheck::kGapRule);
  assert_true(decision([](Decision& dp) { dp.gap_rear_decel = 0.2; }) == d::ParamsCheck::kGapRule);
  assert_true(decision([](Decision& dp) { dp.gap_front_decel = 11.0; }) == d::ParamsCheck::kGapRule);
  assert_true(decision([](Decision& dp) { dp.gap_min = -1.0; }) == d::ParamsCheck::kGapRule);
  assert_true(decision([](Decision& dp) { dp.lc_reason_dv = 20.0; }) == d::ParamsCheck::kGapRule);
  assert_true(decision([](Decision& dp) { dp.lc_reason_time = 61.0; }) == d::ParamsCheck::kGapRule);
  assert_true(decision([](Decision& dp) { dp.lc_hold_time = -1.0; }) == d::ParamsCheck::kGapRule);
  assert_true(decision([](Decision& dp) { dp.lc_reason_headway = 8.0; }) == d::ParamsCheck::kGapRule);
  assert_true(decision([](Decision& dp) { dp.lc_patience_dv = 1.5; }) == d::ParamsCheck::kGapRule);
  assert_true(decision([](Decision& dp) { dp.lc_patience_dv = -0.1; }) == d::ParamsCheck::kGapRule);
  assert_true(decision([](Decision& dp) { dp.lc_patience_time = 601.0; }) == d::ParamsCheck::kGapRule);
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_apf_trigger_meets_spec4_anchors),
      cmocka_unit_test(test_apf_field_matches_double),
      cmocka_unit_test(test_cost_matches_hand_computed_values),
      cmocka_unit_test(test_fixed_game_agrees_with_double_game),
      cmocka_unit_test(test_fixed_game_agrees_with_double_game_in_a_started_change),
      cmocka_unit_test(test_fixed_game_agrees_with_double_game_with_lateral_speeds),
      cmocka_unit_test(test_game_changes_lane_behind_slow_leader_with_free_target_lane),
      cmocka_unit_test(test_safe_gap_matches_hand_numbers_and_reference),
      cmocka_unit_test(test_time_gap_rule_matches_hand_numbers_and_reference),
      cmocka_unit_test(test_motorway_following_inside_the_time_gap_brakes),
      cmocka_unit_test(test_safe_speed_matches_hand_numbers_and_reference),
      cmocka_unit_test(test_lane_keeping_heads_for_the_leaders_speed),
      cmocka_unit_test(test_lane_change_reason_matches_hand_numbers_and_reference),
      cmocka_unit_test(test_lane_offer_is_the_lane_pace_within_range),
      cmocka_unit_test(test_a_leader_leaving_a_lane_gives_no_reason_to_change_into_it),
      cmocka_unit_test(test_patience_makes_a_slightly_slower_leader_a_reason),
      cmocka_unit_test(test_change_rows_clear_of_the_leader_are_the_slow_ones),
      cmocka_unit_test(test_neighbour_alongside_fires_trigger_and_host_slows_behind_leader),
      cmocka_unit_test(test_free_road_keeps_lane_and_accelerates),
      cmocka_unit_test(test_aggressive_neighbour_makes_host_yield),
      cmocka_unit_test(test_game_is_invariant_to_a_shift_along_x),
      cmocka_unit_test(test_solver_finishes_within_ten_slices),
      cmocka_unit_test(test_state_machine_start_keep_abort_complete),
      cmocka_unit_test(test_decider_holds_the_lane_a_leader_left),
      cmocka_unit_test(test_decider_times_the_patience_with_the_same_leader),
      cmocka_unit_test(test_motorway_following_opens_the_time_gap_in_closed_loop),
      cmocka_unit_test(test_no_new_change_within_the_hold_time_after_one_completes),
      cmocka_unit_test(test_scene_roles_nv_behind_or_alongside_leader_entirely_ahead),
      cmocka_unit_test(test_scene_places_a_vehicle_by_where_its_footprint_is_going),
      cmocka_unit_test(test_lateral_path_is_predicted_y),
      cmocka_unit_test(test_scene_roles_agree_with_double_reference),
      cmocka_unit_test(test_host_changes_lane_behind_a_faster_vehicle_that_passed),
      cmocka_unit_test(test_strategy_predicted_to_hit_the_leader_is_excluded),
      cmocka_unit_test(test_predictor_lateral_start_delay),
      cmocka_unit_test(test_all_strategies_excluded_falls_back_to_strongest_braking),
      cmocka_unit_test(test_abort_stop_check_matches_hand_numbers),
      cmocka_unit_test(test_pass_bound_limits_the_acceleration_past_a_held_back_leader),
      cmocka_unit_test(test_pass_bound_holds_the_host_back_past_a_held_back_leader),
      cmocka_unit_test(test_abort_taken_when_it_can_stop_else_change_completes),
      cmocka_unit_test(test_params_check_refuses_unsupported_sets),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
