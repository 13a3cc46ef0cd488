// The bench's single-precision BELCM twin (tests/bench/arm/float_kernels.cpp, the float side of
// `make bench-arm`) against the independent double reference (tests/reference/belcm_reference.hpp)
// on the same inputs: closed-loop-like sequences recorded from the double plant under the double
// controller (straight lane keeping, lane changes, the 250 m curve with its entry clothoid, the
// learning gate shut and open), so that the bench's float figures are those of the same
// computation as the fixed step's. The fixed step against the same reference: test_steering.
//
// The bound, chosen from float's precision before measuring: 1e-4 rad on delta_f. Float's
// relative step is 6e-8; the far point's finite difference turns 1e-7 rad of angle rounding into
// 1e-5 rad/s, the crab's dY/dt 2e-7 m of position rounding into 2e-5 m/s, both low-passed and
// weighted by gains below 1, and the normalised learner integrates them over 2 s: a few 1e-6 rad
// expected, 1e-4 rad (0.006 deg) the limit.
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "firmware/steering/steering.hpp"
#include "tests/bench/arm/float_kernels.hpp"
#include "tests/cmocka_cxx.hpp"
#include "tests/noise.hpp"
#include "tests/reference/belcm_reference.hpp"

using namespace hlad;
using reference::BelcmReference;

namespace {

constexpr double kDt = params::kControl.cycle_time;
constexpr double kBound = 1e-4;  // rad, |delta_f float - delta_f double|
constexpr double kLaneWidth = 4.0;

const params::Model& model_of(int m) {
  return m == 0 ? params::kHlmA : params::kHlmB;
}

using Rng = hlad::test::Noise;

// A scene: the lane's curvature along the road (1/km, left +) and its rate (integral 1/km^2, as
// the bus carries it), the near point's lane centre over time.
struct Scene {
  const char* name;
  double v0;
  bool curve;        // 100 m straight, a 60 m clothoid (67 1/km^2) into a 250 m left arc
  double change_at;  // s: Y_N from -3 to 1 (the lane to the left); < 0: no change
  double back_at;    // s: back to -3; < 0: stays
  double offset;     // rad: the plant's steering misalignment (something to learn)
  bool open_gate;    // learn_hold 0: the learner runs from the first step, through the changes
};

void curve_at(const Scene& sc, double s_along, double* kappa_per_km, double* rate_per_km2) {
  *kappa_per_km = 0.0;
  *rate_per_km2 = 0.0;
  if (!sc.curve || s_along < 100.0) return;
  if (s_along < 160.0) {
    *rate_per_km2 = 67.0;
    *kappa_per_km = 67.0 * (s_along - 100.0) / 1000.0;
    return;
  }
  *kappa_per_km = 67.0 * 60.0 / 1000.0;  // 4.02 1/km, R 249 m
}

// Road-frame kinematic single-track plant: y the lateral offset, psi the body's yaw to the lane.
struct RoadPlant {
  double v = 0.0, psi = 0.0, y = 0.0, s = 0.0, offset = 0.0;
  void step(double delta, double kappa, double h) {
    const double b_f = params::kVehicle.b_f, b_r = params::kVehicle.b_r;
    const double tb = b_r / (b_f + b_r) * std::tan(delta + offset);
    const double beta = std::atan(tb);
    const int n = 10;
    for (int i = 0; i < n; ++i) {
      const double ds = v * std::cos(psi + beta) / std::cos(beta);
      const double dpsi = v * tb / b_r - kappa * ds;
      const double dy = v * std::sin(psi + beta) / std::cos(beta);
      psi += dpsi * h / n;
      y += dy * h / n;
      s += ds * h / n;
    }
  }
};

struct Worst {
  double delta_f = 0.0;
  int steps = 0, learning_steps = 0;
};

// Runs the scene for `seconds`: the double controller closes the loop; the float twin and a second
// double reference see the same (float-rounded) inputs.
Worst run(int m, const Scene& sc, double seconds) {
  params::Steering st = params::kSteering;
  if (sc.open_gate) st.learn_hold = 0.0;
  steering::Params q = steering::make_params(model_of(m), st);
  bench_float::Belcm twin;
  twin.configure(bench_float::make_belcm_params(q));
  const reference::BelcmRefParams rp = reference::belcm_ref_params(model_of(m), st);
  BelcmReference loop(rp), ref(rp);
  RoadPlant plant;
  plant.v = sc.v0;
  plant.y = -3.0;
  plant.offset = sc.offset;
  Rng rng;
  Worst w;
  const int steps = static_cast<int>(seconds / kDt);
  for (int k = 0; k < steps; ++k) {
    const double t = k * kDt;
    double kappa_km = 0.0, rate_km2 = 0.0;
    curve_at(sc, plant.s, &kappa_km, &rate_km2);
    const bool left = sc.change_at >= 0.0 && t >= sc.change_at && (sc.back_at < 0.0 || t < sc.back_at);
    const double target = left ? 1.0 : -3.0;
    // The inner edge of the near point's lane (left on a left curve), from the CG.
    const double edge = kappa_km > 0.0 ? target + kLaneWidth / 2.0 - plant.y : 0.0;
    bench_float::BelcmIn in;
    in.y = static_cast<float>(plant.y + 0.02 * rng.gauss());
    in.yaw = static_cast<float>(plant.psi + 0.002 * rng.gauss());
    in.v_x = static_cast<float>(plant.v + 0.05 * rng.gauss());
    in.y_target = static_cast<float>(target);
    in.kappa_per_km = static_cast<float>(kappa_km);
    in.inner_edge = static_cast<float>(edge);
    in.kappa_rate_per_km2 = static_cast<float>(rate_km2);
    reference::RoadCurveRef road;
    road.kappa = static_cast<double>(in.kappa_per_km) / 1000.0;
    road.kappa_rate = static_cast<double>(in.kappa_rate_per_km2) / 1e6;
    road.inner_edge = static_cast<double>(in.inner_edge);
    const double y = in.y, yaw = in.yaw, v = in.v_x, yt = in.y_target;
    const reference::BelcmRefOutputs e = ref.step(y, yaw, v, yt, road);
    const float f = twin.step(in);
    const double d = std::fabs(static_cast<double>(f) - e.delta_f);
    if (d > w.delta_f) w.delta_f = d;
    w.learning_steps += e.learning ? 1 : 0;
    ++w.steps;
    plant.step(loop.step(y, yaw, v, yt, road).delta_f, kappa_km / 1000.0, kDt);
  }
  return w;
}

const Scene kScenes[] = {
    {"straight, lane keeping, 0.2 deg offset", 16.67, false, -1.0, -1.0, 0.0035, false},
    {"straight, a change left and back, 0.2 deg offset", 16.67, false, 2.0, 16.0, 0.0035, false},
    {"straight, changes with the gate open (learning throughout)", 25.0, false, 2.0, 12.0, 0.0035, true},
    {"the 250 m curve and its clothoid, lane keeping", 16.67, true, -1.0, -1.0, 0.0035, false},
    {"the 250 m curve, a change to the inside and back, gate open", 16.67, true, 9.0, 18.0, 0.0035, true},
    {"the 250 m curve at 25 m/s, a change to the inside", 25.0, true, 5.0, -1.0, 0.0, false},
};

}  // namespace

static void test_the_float_twin_follows_the_double_reference(void** /*state*/) {
  for (int m = 0; m < 2; ++m) {
    for (const Scene& sc : kScenes) {
      const Worst w = run(m, sc, 30.0);
      std::printf("HLM-%c %-62s worst |d delta_f| %.2e rad (%d steps, %d learning)\n", m == 0 ? 'A' : 'B',
                  sc.name, w.delta_f, w.steps, w.learning_steps);
      assert_true(w.learning_steps > 0);
      HLAD_ASSERT_NEAR(w.delta_f, 0.0, kBound);
    }
  }
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_the_float_twin_follows_the_double_reference),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
