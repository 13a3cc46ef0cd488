// ns per call of the fixed-point functions and the model step, beside their double counterparts.
#include <benchmark/benchmark.h>

#include <cmath>

#include "firmware/fixed/fixmath.hpp"
#include "firmware/vehicle/vehicle_model.hpp"
#include "tests/reference/vehicle_reference.hpp"

using namespace hlad;

namespace {

// Arguments cycle through a small set so the branch predictor sees realistic variety.
constexpr int kArgs = 64;
template <typename T, typename F>
void fill(T (&a)[kArgs], F f) {
  for (int i = 0; i < kArgs; ++i) a[i] = f(i);
}

void BM_fixed_exp(benchmark::State& st) {
  Q16 x[kArgs];
  fill(x, [](int i) { return Q16::from_double(-8.0 + 0.25 * i); });
  int i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(fx::exp(x[i++ & (kArgs - 1)]));
}
void BM_double_exp(benchmark::State& st) {
  double x[kArgs];
  fill(x, [](int i) { return -8.0 + 0.25 * i; });
  int i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(std::exp(x[i++ & (kArgs - 1)]));
}
void BM_fixed_sqrt(benchmark::State& st) {
  Q16 x[kArgs];
  fill(x, [](int i) { return Q16::from_double(0.1 + 37.0 * i); });
  int i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(fx::sqrt(x[i++ & (kArgs - 1)]));
}
void BM_double_sqrt(benchmark::State& st) {
  double x[kArgs];
  fill(x, [](int i) { return 0.1 + 37.0 * i; });
  int i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(std::sqrt(x[i++ & (kArgs - 1)]));
}
void BM_fixed_atan2(benchmark::State& st) {
  Q16 y[kArgs];
  Q16 x[kArgs];
  fill(y, [](int i) { return Q16::from_double(std::sin(i * 0.1) * 10.0); });
  fill(x, [](int i) { return Q16::from_double(std::cos(i * 0.1) * 10.0); });
  int i = 0;
  for (auto _ : st) {
    const int k = i++ & (kArgs - 1);
    benchmark::DoNotOptimize(fx::atan2(y[k], x[k]));
  }
}
void BM_double_atan2(benchmark::State& st) {
  double y[kArgs];
  double x[kArgs];
  fill(y, [](int i) { return std::sin(i * 0.1) * 10.0; });
  fill(x, [](int i) { return std::cos(i * 0.1) * 10.0; });
  int i = 0;
  for (auto _ : st) {
    const int k = i++ & (kArgs - 1);
    benchmark::DoNotOptimize(std::atan2(y[k], x[k]));
  }
}
void BM_fixed_sincos(benchmark::State& st) {
  Radians a[kArgs];
  fill(a, [](int i) { return Radians::from_double(-3.0 + 0.1 * i); });
  int i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(fx::sincos(a[i++ & (kArgs - 1)]));
}
void BM_double_sincos(benchmark::State& st) {
  double a[kArgs];
  fill(a, [](int i) { return -3.0 + 0.1 * i; });
  int i = 0;
  for (auto _ : st) {
    const double v = a[i++ & (kArgs - 1)];
    benchmark::DoNotOptimize(std::sin(v));
    benchmark::DoNotOptimize(std::cos(v));
  }
}
void BM_fixed_tan(benchmark::State& st) {
  Radians a[kArgs];
  fill(a, [](int i) { return Radians::from_double(-1.2 + 0.04 * i); });
  int i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(fx::tan(a[i++ & (kArgs - 1)]));
}
void BM_double_tan(benchmark::State& st) {
  double a[kArgs];
  fill(a, [](int i) { return -1.2 + 0.04 * i; });
  int i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(std::tan(a[i++ & (kArgs - 1)]));
}
void BM_fixed_model_step(benchmark::State& st) {
  const vehicle::Model model;
  vehicle::State s{MetersPerSecond::from_double(12.0), Radians::zero(), Meters::from_double(-100.0),
                   Meters::from_double(-3.0)};
  const vehicle::Control u{MetersPerSecond2::from_double(0.5), Radians::from_double(0.02)};
  const Period dt = Period::from_double(0.01);
  for (auto _ : st) {
    s = model.step(s, u, dt);
    benchmark::DoNotOptimize(s);
  }
}
void BM_double_model_step_heun(benchmark::State& st) {
  const reference::VehicleRef ref;
  reference::VehicleRef::State x(12.0, 0.0, -100.0, -3.0);
  for (auto _ : st) {
    x = ref.heun(x, 0.5, 0.02, 0.01);
    benchmark::DoNotOptimize(x);
  }
}

}  // namespace

BENCHMARK(BM_fixed_exp);
BENCHMARK(BM_double_exp);
BENCHMARK(BM_fixed_sqrt);
BENCHMARK(BM_double_sqrt);
BENCHMARK(BM_fixed_atan2);
BENCHMARK(BM_double_atan2);
BENCHMARK(BM_fixed_sincos);
BENCHMARK(BM_double_sincos);
BENCHMARK(BM_fixed_tan);
BENCHMARK(BM_double_tan);
BENCHMARK(BM_fixed_model_step);
BENCHMARK(BM_double_model_step_heun);
