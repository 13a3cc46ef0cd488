// The normalised BELCM's bounds over a randomised disturbance sweep: the firmware's lateral
// controller (with its lane path) on the simulator's plant (host_sim/loop/plant.hpp, compliant
// tyres) under random crosswind, bank, steering offset, steering-ratio error, mass, speed,
// measurement noise and lane changes. At every step every weight lies in its box, the law xi in
// its projection, W_Ath at 0, the trim within learn_trim_max, and the output within its limits.
// And what the learned part sees along the direction of travel: under a road bank (a side force at
// the CG, the car crabs) the steady lateral error falls to at most half of the frozen law's.
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "firmware/steering/lane_path.hpp"
#include "firmware/steering/steering.hpp"
#include "host_sim/loop/plant.hpp"
#include "tests/cmocka_cxx.hpp"
#include "tests/noise.hpp"

using namespace hlad;

namespace {

constexpr double kDt = params::kControl.cycle_time;

using Rng = hlad::test::Noise;

}  // namespace

static void test_normalised_rule_stays_bounded_over_a_randomised_disturbance_sweep(void** /*state*/) {
  constexpr int kRuns = 48;
  constexpr int kSteps = 9000;  // 90 s
  int learning_steps = 0, projected_steps = 0, trim_limited_steps = 0, steps = 0;
  double xi_max_seen[2] = {0.0, 0.0};
  for (int run = 0; run < kRuns; ++run) {
    Rng rng{0x9E3779B97F4A7C15ULL + 7919ULL * static_cast<uint64_t>(run)};
    const int m = run % 2;
    const params::Model& pm = m == 0 ? params::kHlmA : params::kHlmB;
    const steering::Params& p = m == 0 ? steering::kHlmA : steering::kHlmB;
    steering::LateralController c(p);
    steering::LanePath near;
    near.configure(steering::make_lane_path_params(pm));
    sim::Vehicle car;
    const double v = rng.in(5.0, 30.0);
    car.state = sim::VehicleState{v, 0.0, 0.0, -3.0};
    sim::PlantDisturbance& d = car.disturbance;
    d.compliant_tyres = true;
    d.mass = rng.in(1200.0, 2500.0);
    d.side_force = rng.in(-1500.0, 1500.0);
    d.side_force_arm = rng.in(-0.5, 0.8);
    d.bank = rng.in(-0.06, 0.06);
    d.steer_offset = rng.in(-0.01, 0.01);
    d.steer_scale = rng.in(0.7, 1.3);
    assert_true(sim::plant_disturbance_error(d) == nullptr);
    const double noise = rng.uniform() < 0.5 ? 1.0 : 0.0;
    const double t_change = rng.in(20.0, 60.0);
    for (int k = 0; k < kSteps; ++k) {
      const double t = k * kDt;
      const double goal = t >= t_change && t < t_change + 20.0 ? 1.0 : -3.0;
      const Meters y_n = near.step(Meters::from_double(goal));
      const steering::Inputs in{Meters::from_double(car.state.y + noise * 0.02 * rng.gauss()),
                                Radians::from_double(car.state.yaw + noise * 0.002 * rng.gauss()),
                                MetersPerSecond::from_double(car.state.vx), y_n};
      const steering::Outputs o = c.step(in);
      const steering::Weights& w = c.weights();
      for (int i = 0; i < steering::kChannels; ++i) {
        assert_true(w.g_A[i] >= p.g_A_min[i] && w.g_A[i] <= p.g_A_max[i]);
        assert_true(w.g_P[i] >= p.g_P_min[i] && w.g_P[i] <= p.g_P_max[i]);
        const int64_t xi = w.g_A[i] - w.g_P[i];
        assert_true(xi >= p.xi_min[i] && xi <= p.xi_max[i]);
        if (i < 2) {
          xi_max_seen[i] =
              std::fmax(xi_max_seen[i], static_cast<double>(xi) / static_cast<double>(p.g_A0[i]));
        }
      }
      assert_true(w.w_th == 0);
      assert_true(std::fabs(o.trim.to_double()) <= params::kSteering.learn_trim_max + 1e-7);
      assert_true(std::fabs(o.delta_f.to_double()) <= params::kSteering.delta_f_max + 1e-9);
      learning_steps += o.learning ? 1 : 0;
      projected_steps += o.projected ? 1 : 0;
      trim_limited_steps +=
          std::fabs(std::fabs(o.trim.to_double()) - params::kSteering.learn_trim_max) < 1e-7 ? 1 : 0;
      ++steps;
      const double cmd =
          (o.delta_f + near.feedforward(MetersPerSecond::from_double(car.state.vx))).to_double();
      for (int j = 0; j < 10; ++j) car.step_with_actuators(cmd, 0.0, sim::kPlant.dt);  // as the ECU
    }
    assert_true(std::isfinite(car.state.y));
  }
  std::printf(
      "sweep: %d runs x 90 s, learning in %.1f %% of the steps, a bound acted in %.2f %%, the trim at its "
      "limit "
      "in %.2f %%; largest xi_1, xi_2 reached %.2f, %.2f x initial (box %.1f)\n",
      kRuns, 100.0 * learning_steps / steps, 100.0 * projected_steps / steps,
      100.0 * trim_limited_steps / steps, xi_max_seen[0], xi_max_seen[1], params::kSteering.learn_box);
  assert_true(learning_steps > steps / 4);  // the sweep does exercise the learning
}

// Lane keeping on the compliant-tyre plant under a road bank, 120 s, ideal sensors or with
// measurement noise (sigma 2 cm on Y, 2 mrad on the yaw, at every step): the mean of Y - Y_lane
// over the last 10 s and the steps in which a bound acted.
namespace {
struct BankKeep {
  double steady;
  int projected;
};
BankKeep keep_on_a_bank(const steering::Params& p, double v, double bank, double noise) {
  steering::LateralController c(p);
  Rng rng{0x2545F4914F6CDD1DULL};
  sim::Vehicle car;
  car.state = sim::VehicleState{v, 0.0, 0.0, -3.0};
  car.disturbance.compliant_tyres = true;
  car.disturbance.bank = bank;
  BankKeep r{0.0, 0};
  constexpr int kSteps = 12000;
  for (int k = 0; k < kSteps; ++k) {
    const steering::Outputs o =
        c.step(steering::Inputs{Meters::from_double(car.state.y + noise * 0.02 * rng.gauss()),
                                Radians::from_double(car.state.yaw + noise * 0.002 * rng.gauss()),
                                MetersPerSecond::from_double(car.state.vx), Meters::from_double(-3.0)});
    r.projected += o.projected ? 1 : 0;
    if (k >= kSteps - 1000) r.steady += (car.state.y + 3.0) / 1000.0;
    for (int j = 0; j < 10; ++j) car.step_with_actuators(o.delta_f.to_double(), 0.0, sim::kPlant.dt);
  }
  return r;
}
}  // namespace

// A side force at the CG makes the car crab: its yaw points the near point at the lane centre while
// it runs beside it, so no gain on the yaw-based e_N, theta_N halves this error (docs/belcm.md,
// "best a gain can do"); the learned part on the direction of travel does, both sides, both
// models, ideal and noisy sensors, without overcompensating and with no bound acting.
static void test_learning_halves_the_steady_error_on_a_road_bank(void** /*state*/) {
  for (int m = 0; m < 2; ++m) {
    const steering::Params& p = m == 0 ? steering::kHlmA : steering::kHlmB;
    for (double v : {12.0, 25.0}) {
      for (int run = 0; run < 4; ++run) {
        const double bank = (run & 1) != 0 ? -0.03 : 0.03;
        const double noise = (run & 2) != 0 ? 1.0 : 0.0;
        const BankKeep on = keep_on_a_bank(p, v, bank, noise);
        const BankKeep off = keep_on_a_bank(steering::frozen(p), v, bank, noise);
        std::printf(
            "%s v=%4.1f bank %+.2f%s: steady Y - Y_lane learning %+.4f m, frozen %+.4f m (ratio %.2f), "
            "bound acted in %d steps\n",
            m == 0 ? "HLM-A" : "HLM-B", v, bank, noise > 0.0 ? " noisy" : "", on.steady, off.steady,
            on.steady / off.steady, on.projected);
        assert_true(std::fabs(off.steady) > 0.05);  // the bank does make a steady error
        assert_true(on.steady * off.steady > 0.0);  // same side, no overcompensation
        assert_true(std::fabs(on.steady) <= 0.5 * std::fabs(off.steady));
        assert_true(on.projected == 0);
      }
    }
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_normalised_rule_stays_bounded_over_a_randomised_disturbance_sweep),
      cmocka_unit_test(test_learning_halves_the_steady_error_on_a_road_bank),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
