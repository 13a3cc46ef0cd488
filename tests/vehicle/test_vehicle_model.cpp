// The fixed-point single-track model against the independent double reference (Eigen).
#include <cmath>

#include "firmware/vehicle/vehicle_model.hpp"
#include "tests/cmocka_cxx.hpp"
#include "tests/reference/vehicle_reference.hpp"

using namespace hlad;
using hlad::reference::VehicleRef;

namespace {

// A lane-change-like sine on the steering and acceleration steps, 15 s at 10 ms.
struct Profile {
  double a_x(double t) const { return t < 3.0 ? 1.0 : (t < 8.0 ? 0.0 : (t < 11.0 ? -1.5 : 0.5)); }
  double delta_f(double t) const {
    return (t >= 2.0 && t < 7.0) ? 0.03 * std::sin(2.0 * M_PI * (t - 2.0) / 5.0) : 0.0;
  }
};

VehicleRef reference_from_params() {
  VehicleRef r;
  r.b_f = params::kVehicle.b_f;
  r.b_r = params::kVehicle.b_r;
  r.v_max = params::kVehicle.v_phys_max;
  return r;
}

}  // namespace

static void test_fixed_heun_tracks_double_heun_within_5cm_over_15s(void** /*state*/) {
  const vehicle::Model model;
  const VehicleRef ref = reference_from_params();
  const Profile p;
  const double dt = params::kControl.cycle_time;
  vehicle::State s{MetersPerSecond::from_double(12.0), Radians::zero(), Meters::from_double(-100.0),
                   Meters::from_double(-3.0)};
  VehicleRef::State x(12.0, 0.0, -100.0, -3.0);
  VehicleRef::State x_rk4 = x;
  double worst = 0.0;
  for (int i = 0; i < 1500; ++i) {
    const double t = i * dt;
    const vehicle::Control u{MetersPerSecond2::from_double(p.a_x(t)), Radians::from_double(p.delta_f(t))};
    s = model.step(s, u, Period::from_double(dt));
    // The reference sees the control as the firmware does (after quantisation).
    x = ref.heun(x, u.a_x.to_double(), u.delta_f.to_double(), dt);
    x_rk4 = ref.rk4(x_rk4, u.a_x.to_double(), u.delta_f.to_double(), dt);
    worst = std::max(worst, std::hypot(s.x.to_double() - x(2), s.y.to_double() - x(3)));
  }
  const double final_err = std::hypot(s.x.to_double() - x(2), s.y.to_double() - x(3));
  const double heun_vs_rk4 = std::hypot(x(2) - x_rk4(2), x(3) - x_rk4(3));
  std::printf(
      "fixed Heun vs double Heun: %.2e m at 15 s (worst %.2e m), yaw %.2e rad, v %.2e m/s; "
      "double Heun vs RK4: %.2e m\n",
      final_err, worst, std::fabs(s.yaw.to_double() - x(1)), std::fabs(s.v_x.to_double() - x(0)),
      heun_vs_rk4);
  assert_true(worst <= 0.05);  // 5 cm after 15 s of integration
  assert_true(std::fabs(s.yaw.to_double() - x(1)) <= 1e-4);
  assert_true(heun_vs_rk4 <= 0.01);             // the 10 ms Heun step itself is accurate against RK4
  assert_true(std::fabs(x(3) - (-3.0)) > 0.5);  // the profile really moved the car sideways
}

static void test_speed_is_clamped_to_zero_and_to_the_physical_maximum(void** /*state*/) {
  const vehicle::Model model;
  vehicle::State s{MetersPerSecond::from_double(0.5), Radians::zero(), Meters::zero(), Meters::zero()};
  const vehicle::Control brake{MetersPerSecond2::from_double(-4.0), Radians::zero()};
  for (int i = 0; i < 100; ++i) s = model.step(s, brake, Period::from_double(0.01));
  assert_true(s.v_x == MetersPerSecond::zero());
  // Standing still: position does not creep backwards (clamped speed in the trapezoid).
  assert_true(s.x >= Meters::zero() && s.x <= Meters::from_double(0.1));
  vehicle::State fast{MetersPerSecond::from_double(39.9), Radians::zero(), Meters::zero(), Meters::zero()};
  const vehicle::Control accel{MetersPerSecond2::from_double(5.0), Radians::zero()};
  for (int i = 0; i < 100; ++i) fast = model.step(fast, accel, Period::from_double(0.01));
  HLAD_ASSERT_NEAR(fast.v_x.to_double(), params::kVehicle.v_phys_max, 1e-4);
}

static void test_yaw_rate_matches_eq2_and_steady_turn_radius(void** /*state*/) {
  const vehicle::Model model;
  const VehicleRef ref = reference_from_params();
  const vehicle::State s{MetersPerSecond::from_double(10.0), Radians::zero(), Meters::zero(), Meters::zero()};
  const vehicle::Control u{MetersPerSecond2::zero(), Radians::from_double(0.1)};
  const double exact = ref.derivative(VehicleRef::State(10.0, 0.0, 0.0, 0.0), 0.0, u.delta_f.to_double())(1);
  HLAD_ASSERT_NEAR(model.yaw_rate(s, u).to_double(), exact, 1e-6);
  // Hand check: tan(beta) = 1.6/2.8 * tan(0.1) = 0.057335, r = 10 * 0.057335 / 1.6 = 0.35834 rad/s.
  HLAD_ASSERT_NEAR(model.yaw_rate(s, u).to_double(), 0.35834, 1e-4);
}

static void test_predict_equals_repeated_steps_and_is_bounded(void** /*state*/) {
  const vehicle::Model model;
  const vehicle::State s{MetersPerSecond::from_double(12.0), Radians::from_double(0.01), Meters::zero(),
                         Meters::from_double(-3.0)};
  const vehicle::Control u{MetersPerSecond2::from_double(-1.0), Radians::from_double(0.02)};
  vehicle::State out[vehicle::kMaxPredictionSteps];
  const int n = model.predict(s, u, Period::from_double(0.5), 6, out);
  assert_int_equal(n, 6);
  vehicle::State manual = s;
  for (int i = 0; i < 6; ++i) manual = model.step(manual, u, Period::from_double(0.5));
  assert_true(out[5].x == manual.x && out[5].y == manual.y && out[5].v_x == manual.v_x);
  assert_int_equal(model.predict(s, u, Period::from_double(0.5), 1000, out), vehicle::kMaxPredictionSteps);
  assert_int_equal(model.predict(s, u, Period::from_double(0.5), -3, out), 0);
}

// The straight run is step() at delta_f = 0 bit for bit: speeds from standstill to the clamp, braking
// to zero and accelerating into v_max, yaws in all four quadrants, the game's 0.5 s and the cycle's
// 10 ms steps, and its step count bounded like predict's.
static void test_predict_straight_equals_repeated_straight_steps(void** /*state*/) {
  const vehicle::Model model;
  const double speeds[] = {
      0.0, 0.3, 8.0, 13.7, params::kVehicle.v_phys_max - 0.2, params::kVehicle.v_phys_max};
  const double accels[] = {-4.0, -0.5, 0.0, 0.25, 2.0};
  const double yaws[] = {0.0, 0.031, -0.2, 1.9, -2.7, 3.1};
  const double dts[] = {0.5, 0.01};
  int compared = 0;
  for (const double v : speeds) {
    for (const double a : accels) {
      for (const double yaw : yaws) {
        for (const double dt_s : dts) {
          const vehicle::State s{MetersPerSecond::from_double(v), Radians::from_double(yaw),
                                 Meters::from_double(-101.3), Meters::from_double(2.4)};
          const Period dt = Period::from_double(dt_s);
          const fx::SinCos sc = fx::sincos(s.yaw);
          const vehicle::Control u{MetersPerSecond2::from_double(a), Radians::zero()};
          vehicle::State out[vehicle::kMaxPredictionSteps];
          assert_int_equal(model.predict_straight(s, u.a_x, dt, sc, 12, out), 12);
          vehicle::State manual = s;
          for (int i = 0; i < 12; ++i) {
            manual = model.step(manual, u, dt, sc);
            assert_true(out[i].x == manual.x && out[i].y == manual.y && out[i].v_x == manual.v_x &&
                        out[i].yaw == manual.yaw);
            ++compared;
          }
        }
      }
    }
  }
  print_message("straight run = repeated steps: %d states\n", compared);
  vehicle::State out[vehicle::kMaxPredictionSteps];
  const vehicle::State s{MetersPerSecond::from_double(10.0), Radians::zero(), Meters::zero(), Meters::zero()};
  const fx::SinCos sc = fx::sincos(s.yaw);
  assert_int_equal(
      model.predict_straight(s, MetersPerSecond2::zero(), Period::from_double(0.5), sc, 1000, out),
      vehicle::kMaxPredictionSteps);
  assert_int_equal(model.predict_straight(s, MetersPerSecond2::zero(), Period::from_double(0.5), sc, -3, out),
                   0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_fixed_heun_tracks_double_heun_within_5cm_over_15s),
      cmocka_unit_test(test_speed_is_clamped_to_zero_and_to_the_physical_maximum),
      cmocka_unit_test(test_yaw_rate_matches_eq2_and_steady_turn_radius),
      cmocka_unit_test(test_predict_equals_repeated_steps_and_is_bounded),
      cmocka_unit_test(test_predict_straight_equals_repeated_straight_steps),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
