// Lane-change decision: host ns per full game solve (all slices), fixed point against the double
// reference, on a case-3-like situation (slow leader, NV behind, NV leader), and per slice.
#include <benchmark/benchmark.h>

#include "firmware/decision/decision.hpp"
#include "tests/reference/decision_reference.hpp"

namespace {

namespace d = hlad::decision;
namespace rd = hlad::ref::decision;

d::VehicleObs car(double x, double y, double v, double k) {
  return d::VehicleObs{true,
                       hlad::Meters::from_double(x),
                       hlad::Meters::from_double(y),
                       hlad::MetersPerSecond::from_double(v),
                       hlad::Radians::zero(),
                       hlad::Q16::from_double(k),
                       hlad::Meters::from_double(4.5),
                       hlad::Meters::from_double(1.8),
                       1,
                       hlad::MetersPerSecond::zero()};
}

d::Situation fixed_situation() {
  d::Situation s{};
  s.host = car(-100, -3, 12, 0.5);
  s.leader = car(-65, -3, 5, 0.5);
  s.neighbour = car(-110, 1, 12, 0.5);
  s.nv_leader = car(-60, 1, 10, 0.5);
  s.y_lane = hlad::Meters::from_double(-3);
  s.alpha_side = -1;
  return s;
}

rd::Situation double_situation() {
  rd::Situation s;
  s.host = rd::Car{true, -100, -3, 12, 0, 0.5, 4.5, 1.8};
  s.leader = rd::Car{true, -65, -3, 5, 0, 0.5, 4.5, 1.8};
  s.nv = rd::Car{true, -110, 1, 12, 0, 0.5, 4.5, 1.8};
  s.nv_leader = rd::Car{true, -60, 1, 10, 0, 0.5, 4.5, 1.8};
  s.y_lane = -3;
  s.alpha_side = -1;
  return s;
}

d::GameSolver g_solver;

void BM_decision_game_solve_fixed(benchmark::State& state) {
  g_solver.configure(d::make_params(hlad::params::kHlmA));
  const d::Situation s = fixed_situation();
  for (auto _ : state) {
    benchmark::DoNotOptimize(g_solver.solve(s).hv_ax);
  }
}
BENCHMARK(BM_decision_game_solve_fixed);

void BM_decision_game_solve_double(benchmark::State& state) {
  const rd::P p{hlad::params::kHlmA};
  const rd::Situation s = double_situation();
  for (auto _ : state) {
    const rd::Game g = rd::solve(p, s);
    benchmark::DoNotOptimize(g.res.hv_ax);
  }
}
BENCHMARK(BM_decision_game_solve_double);

// The longest slice of the fixed solve (the per-cycle cost the cycle budget sees).
void BM_decision_game_longest_slice_fixed(benchmark::State& state) {
  g_solver.configure(d::make_params(hlad::params::kHlmA));
  const d::Situation s = fixed_situation();
  const int slice = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    g_solver.start(s);
    for (int i = 0; i < slice; ++i) g_solver.run_slice();
    state.ResumeTiming();
    benchmark::DoNotOptimize(g_solver.run_slice());
  }
}
BENCHMARK(BM_decision_game_longest_slice_fixed)->DenseRange(0, 8, 1);

}  // namespace
