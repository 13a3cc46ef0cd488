// The simulator's speed in the embedded default (plant at 1 ms RK4 + sensors + the firmware ECU
// cycle on the loopback bus, lock-stepped): wall time per simulated second for one scenario run,
// and for `hlad-sim tables` (all 36 runs, 2 threads). No assertions: figures for the report.
#include <benchmark/benchmark.h>

#include <chrono>

#include "host_sim/experiments/tables.hpp"
#include "host_sim/loop/simulation.hpp"

namespace {

using hlad::sim::ScenarioId;
using hlad::sim::ScenarioSet;

void BM_SimEmbeddedRun(benchmark::State& state) {
  // The interaction set's tightest case: the decision works hardest (abort, yield).
  const ScenarioId id{ScenarioSet::kInteraction, 3, 1, "HLM-A"};
  double wall = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    hlad::sim::RunOptions opt;
    opt.id = id;
    auto link = hlad::sim::make_embedded_link();
    hlad::sim::RunResult r = hlad::sim::run_scenario(opt, *link);
    benchmark::DoNotOptimize(r.metrics.vx_avg_mps);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double sim_s = hlad::sim::kRunDuration * static_cast<double>(state.iterations());
  state.counters["wall_ms_per_sim_s"] = wall * 1e3 / sim_s;
  state.counters["x_real_time"] = sim_s / wall;
}
BENCHMARK(BM_SimEmbeddedRun)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_SimTables(benchmark::State& state) {
  const int jobs = static_cast<int>(state.range(0));
  const auto ids = hlad::sim::all_cases();
  double wall = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = hlad::sim::run_cases(ids, jobs, hlad::sim::make_embedded_link, "", false);
    benchmark::DoNotOptimize(r.data());
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double sim_s = hlad::sim::kRunDuration * static_cast<double>(ids.size() * state.iterations());
  state.counters["runs"] = static_cast<double>(ids.size());
  state.counters["wall_ms_per_sim_s"] = wall * 1e3 / sim_s;
}
BENCHMARK(BM_SimTables)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
