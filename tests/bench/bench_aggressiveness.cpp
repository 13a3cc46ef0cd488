// Aggressiveness: ns per firmware table lookup (fixed-point bilinear) against one exact
// Mamdani inference, ours (tools/gen/fuzzy_mamdani.hpp, the table's source, centroid on 1000 and
// on 4000 points) and fuzzylite's (centroid resolution 1000, its default 100 is below the table's 0.005
// target).
#include <benchmark/benchmark.h>

#include <cstdint>

#include "firmware/aggressiveness/aggressiveness.hpp"
#include "tests/reference/kappa_fuzzylite_reference.hpp"
#include "tools/gen/fuzzy_mamdani.hpp"

namespace {

// 64 input pairs spread over the universe (and a few beyond it), cycled through.
struct Inputs {
  double v[64], r[64];
  hlad::MetersPerSecond vq[64];
  hlad::RadiansPerSecond rq[64];
  Inputs() {
    uint32_t seed = 1U;
    for (int i = 0; i < 64; ++i) {
      seed = seed * 1664525U + 1013904223U;
      v[i] = 21.0 * (seed >> 8) / 16777216.0;
      seed = seed * 1664525U + 1013904223U;
      r[i] = 0.5 * (seed >> 8) / 16777216.0 - 0.25;
      vq[i] = hlad::MetersPerSecond::from_double(v[i]);
      rq[i] = hlad::RadiansPerSecond::from_double(r[i]);
    }
  }
};
const Inputs kIn;

void BM_kappa_table_lookup(benchmark::State& s) {
  int i = 0;
  for (auto _ : s) {
    benchmark::DoNotOptimize(hlad::aggressiveness::kappa_lookup(kIn.vq[i], kIn.rq[i]));
    i = (i + 1) & 63;
  }
}
BENCHMARK(BM_kappa_table_lookup);

void BM_kappa_exact_inference(benchmark::State& s) {
  const int resolution = static_cast<int>(s.range(0));
  int i = 0;
  for (auto _ : s) {
    benchmark::DoNotOptimize(hlad::fuzzy::kappa_exact(kIn.v[i], kIn.r[i], resolution));
    i = (i + 1) & 63;
  }
}
BENCHMARK(BM_kappa_exact_inference)->Arg(hlad::fuzzy::kMinResolution)->Arg(hlad::fuzzy::kExactResolution);

void BM_kappa_fuzzylite_inference(benchmark::State& s) {
  hlad::reference::FuzzyliteKappa fl_kappa(static_cast<int>(s.range(0)));
  int i = 0;
  for (auto _ : s) {
    // fuzzylite has no override: inputs clamped to its universe, as the table's nodes are built.
    const double v = kIn.v[i] < 20.0 ? kIn.v[i] : 20.0;
    const double r =
        kIn.r[i] < 0.0 ? (-kIn.r[i] < 0.24 ? -kIn.r[i] : 0.24) : (kIn.r[i] < 0.24 ? kIn.r[i] : 0.24);
    benchmark::DoNotOptimize(fl_kappa(v, r));
    i = (i + 1) & 63;
  }
}
BENCHMARK(BM_kappa_fuzzylite_inference)->Arg(hlad::fuzzy::kMinResolution);

}  // namespace
