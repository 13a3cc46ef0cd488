// ns per lateral-control step (preview + BELCM learning + lag + limits): the fixed-point firmware
// controller beside the independent double reference, on a recorded lane-change input sequence.
#include <benchmark/benchmark.h>

#include <cmath>

#include "firmware/steering/steering.hpp"
#include "tests/reference/belcm_reference.hpp"

using namespace hlad;

namespace {

constexpr int kSeq = 1024;

struct Seq {
  double y[kSeq], yaw[kSeq], v[kSeq], target[kSeq];
  steering::Inputs in[kSeq];
};

// A 10 s lane change of the double plant under the double controller, replayed cyclically.
const Seq& sequence() {
  static Seq s = [] {
    Seq q{};
    reference::BelcmReference ctl(reference::belcm_ref_params(params::kHlmA));
    reference::KinematicPlantRef plant;
    plant.v = 14.0;
    plant.y = -3.0;
    for (int k = 0; k < kSeq; ++k) {
      q.y[k] = plant.y;
      q.yaw[k] = plant.yaw;
      q.v[k] = plant.v;
      q.target[k] = k < 100 ? -3.0 : 1.0;
      q.in[k] = steering::Inputs{Meters::from_double(q.y[k]), Radians::from_double(q.yaw[k]),
                                 MetersPerSecond::from_double(q.v[k]), Meters::from_double(q.target[k])};
      plant.step(ctl.step(q.y[k], q.yaw[k], q.v[k], q.target[k]).delta_f, params::kControl.cycle_time);
    }
    return q;
  }();
  return s;
}

void BM_steering_step_fixed(benchmark::State& st) {
  const Seq& q = sequence();
  steering::LateralController c(st.range(0) == 0 ? steering::kHlmA : steering::kHlmB);
  int k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(c.step(q.in[k]));
    k = (k + 1) & (kSeq - 1);
  }
}
BENCHMARK(BM_steering_step_fixed)->Arg(0)->Arg(1);

void BM_steering_step_double_reference(benchmark::State& st) {
  const Seq& q = sequence();
  reference::BelcmReference r(reference::belcm_ref_params(st.range(0) == 0 ? params::kHlmA : params::kHlmB));
  int k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(r.step(q.y[k], q.yaw[k], q.v[k], q.target[k]));
    k = (k + 1) & (kSeq - 1);
  }
}
BENCHMARK(BM_steering_step_double_reference)->Arg(0)->Arg(1);

}  // namespace
