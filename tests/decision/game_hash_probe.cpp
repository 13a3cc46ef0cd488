// Probe (not a test): hashes of the game's solution and of its whole bimatrix (feasibility, room,
// the feasible cells' costs) over the random states of test_decision's sweeps (2000 free choices, 500 started
// changes, same generators and seeds) and 20,000 wider states (either side, yaw, NV's leader,
// lateral offsets). A change to the solve's arithmetic or its pruning must leave the solution
// hashes (solve) as they are, and the bimatrix hashes (solve_exhaustive) unless it changes what an
// excluded cell holds.
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <random>

#include "firmware/decision/decision.hpp"
#include "tests/decision/scene_builders.hpp"

namespace d = hlad::decision;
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
d::GameSolver g_solver;

struct Fnv {
  uint64_t h = 1469598103934665603ULL;
  void add(int64_t v) {
    for (int i = 0; i < 8; ++i) {
      h ^= static_cast<uint64_t>(v >> (8 * i)) & 0xFFU;
      h *= 1099511628211ULL;
    }
  }
};

struct Hashes {
  Fnv result, matrix;
  int nash = 0, security = 0, none = 0;
};

void add_result(Fnv* f, const d::GameResult& r) {
  f->add(r.alpha);
  f->add(r.hv_ax.raw());
  f->add(r.nv_ax.raw());
  f->add(static_cast<int>(r.kind));
  f->add(r.hv_cost.raw());
  f->add(r.nv_cost.raw());
  f->add(r.reason);
  f->add(r.room);
}

// The solution of the solve the ECU runs (solve: only the played rows); the bimatrix of the
// exhaustive one (every row evaluated).
void solve_and_hash(const d::Params& p, const d::Situation& s, Hashes* out) {
  g_solver.configure(p);
  const d::GameResult r = g_solver.solve(s);
  add_result(&out->result, r);
  out->result.add(r.nash_count);
  add_result(&out->matrix, g_solver.solve_exhaustive(s));
  out->nash += r.kind == d::SolutionKind::kNash;
  out->security += r.kind == d::SolutionKind::kSecurity;
  out->none += r.kind == d::SolutionKind::kNone;
  for (int row = 0; row < d::kMaxRows; ++row) {
    out->matrix.add(g_solver.row_in_set(row));
    out->matrix.add(g_solver.row_has_room(row));
    for (int c = 0; c < g_solver.cols(); ++c) {
      const bool f = g_solver.cell_feasible(row, c);
      out->matrix.add(f);
      if (f) {  // an excluded cell's costs are not evaluated
        out->matrix.add(g_solver.host_cost(row, c).raw());
        out->matrix.add(g_solver.nv_cost(row, c).raw());
      }
    }
  }
}

// test_decision.cpp's game_sweep generator, draw for draw.
void sweep(uint32_t seed, int states, bool started, Hashes* out) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int n = 0; n < states; ++n) {
    const bool model_a = (n % 2) == 0;
    const double vh = 4 + 12.67 * U(rng);
    const d::VehicleObs host = car(0, -3 + 0.4 * (U(rng) - 0.5), vh, 0.1 + 0.8 * U(rng));
    const d::VehicleObs leader = U(rng) < 0.85 ? car(8 + 52 * U(rng), -3, 16 * U(rng)) : none();
    const d::VehicleObs nv =
        U(rng) < 0.9 ? car(-45 + 75 * U(rng), 1, 3 + 13.67 * U(rng), 0.1 + 0.8 * U(rng)) : none();
    const d::VehicleObs nvl =
        (nv.valid && U(rng) < 0.5) ? car(nv.x.to_double() + 10 + 40 * U(rng), 1, 16 * U(rng)) : none();
    d::Situation s = situation(host, leader, nv, nvl);
    if (started) {
      s.host.y = Meters::from_double(-3 + 4 * U(rng));
      s.host.yaw = Radians::from_double(0.1 * U(rng));
      s.alpha_fixed = true;
      s.fixed_alpha = -1;
      s.lc_elapsed =
          decltype(s.lc_elapsed)::from_double(0.01 * std::round(75.0 * (s.host.y.to_double() + 3.0)));
    }
    solve_and_hash(model_a ? kA : kB, s, out);
  }
}

// Wider states: either side, any started/fixed mode, yaw, speeds to 20 m/s, NVs ahead and behind.
void wide_sweep(uint32_t seed, int states, Hashes* out) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int n = 0; n < states; ++n) {
    const bool model_a = (n % 2) == 0;
    const int side = U(rng) < 0.5 ? -1 : 1;
    const double lane = -3.0;
    const double target = lane - 4.0 * side;
    d::VehicleObs host = car(0, lane + 3.0 * (U(rng) - 0.5), 20 * U(rng), U(rng));
    host.yaw = Radians::from_double(0.2 * (U(rng) - 0.5));
    const d::VehicleObs leader = U(rng) < 0.8 ? car(5 + 70 * U(rng), lane, 20 * U(rng), U(rng)) : none();
    const d::VehicleObs nv = U(rng) < 0.9 ? car(-60 + 80 * U(rng), target, 20 * U(rng), U(rng)) : none();
    const d::VehicleObs nvl =
        U(rng) < 0.5 ? car((nv.valid ? nv.x.to_double() : 0.0) + 6 + 50 * U(rng), target, 20 * U(rng))
                     : none();
    d::Situation s = situation(host, leader, nv, nvl);
    s.alpha_side = static_cast<int8_t>(side);
    const double mode = U(rng);
    if (mode < 0.2) {
      s.alpha_fixed = true;
      s.fixed_alpha = static_cast<int8_t>(side);
      s.lc_elapsed = decltype(s.lc_elapsed)::from_double(0.01 * std::round(300 * U(rng)));
    } else if (mode < 0.3) {
      s.alpha_fixed = true;
      s.fixed_alpha = 0;
    } else if (mode < 0.35) {
      s.alpha_side = 0;
    }
    solve_and_hash(model_a ? kA : kB, s, out);
  }
}

void print(const char* what, const Hashes& h) {
  std::printf("%-34s solution %016" PRIx64 " bimatrix %016" PRIx64 " (nash %d, security %d, none %d)\n", what,
              h.result.h, h.matrix.h, h.nash, h.security, h.none);
}

}  // namespace

int main() {
  Hashes free_choice, started, wide;
  sweep(20261214, 2000, false, &free_choice);
  sweep(20261215, 500, true, &started);
  wide_sweep(20261216, 20000, &wide);
  print("2000-state sweep", free_choice);
  print("500 started-change sweep", started);
  print("20,000 wider states", wide);
  return 0;
}
