// The metrics (docs/model.md, "Metrics") on hand-made trajectories with answers worked out by hand (not by
// the code).
#include <cmath>
#include <vector>

#include "host_sim/loop/metrics.hpp"
#include "host_sim/loop/plant.hpp"
#include "host_sim/loop/scenario.hpp"
#include "tests/cmocka_cxx.hpp"

using namespace hlad::sim;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Hand-made lane change: Y = -3 until 2 s, a half-cosine to +1 over [2, 6] s, then +1 until 15 s:
// Y(t) = -1 - 2 cos(pi (t-2)/4). It crosses Y = -1 at t = 4 exactly (TTL = 4); SY = 1 (the last 2 s
// are flat); |Y - 1| <= 0.1 from cos(u) <= -0.95, u = pi - acos(0.95), t = 2 + 4u/pi (LCT).
std::vector<Sample> hand_lane_change(double vx_of_t_scale = 0.0) {
  std::vector<Sample> s;
  for (int k = 0; k <= 1500; ++k) {
    Sample r;
    r.t = k * 0.01;
    double y = -3.0;
    if (r.t >= 6.0)
      y = 1.0;
    else if (r.t > 2.0)
      y = -1.0 - 2.0 * std::cos(kPi * (r.t - 2.0) / 4.0);
    r.host = VehicleState{12.0 + vx_of_t_scale * r.t, 0.0, -100.0 + 12.0 * r.t, y};
    r.v2 = VehicleState{10.0, 0.0, -200.0, 1.0};
    r.v3 = VehicleState{5.0, 0.0, 0.0, -3.0};
    r.kappa_valid = true;
    r.host_kappa = 0.5;
    s.push_back(r);
  }
  return s;
}

void test_metrics_hand_made_lane_change_gives_known_ttl_lct_sy(void** /*state*/) {
  const Metrics m = compute_metrics(hand_lane_change());
  assert_true(m.ttl_s.has_value());
  assert_true(m.lct_s.has_value());
  assert_true(m.sy_m.has_value());
  const double lct = 2.0 + 4.0 * (kPi - std::acos(0.95)) / kPi;  // 5.7128 s
  HLAD_ASSERT_NEAR(*m.ttl_s, 4.0, 1e-9);                         // symmetric crossing: interpolation is exact
  HLAD_ASSERT_NEAR(*m.sy_m, 1.0, 1e-12);
  HLAD_ASSERT_NEAR(*m.lct_s, lct, 2e-4);  // linear interpolation between 10 ms samples
  std::printf("hand lane change: TTL %.4f s (4), LCT %.4f s (%.4f), SY %.4f m (1)\n", *m.ttl_s, *m.lct_s, lct,
              *m.sy_m);
}

void test_metrics_speed_statistics_and_kappa_average(void** /*state*/) {
  // v_x = 12 + 0.2 t on [0, 15]: max 15, mean 13.5 (a linear ramp sampled uniformly).
  const Metrics m = compute_metrics(hand_lane_change(0.2));
  HLAD_ASSERT_NEAR(m.vx_max_mps, 15.0, 1e-9);
  HLAD_ASSERT_NEAR(m.vx_avg_mps, 13.5, 1e-9);
  HLAD_ASSERT_NEAR(m.kappa_avg, 0.5, 1e-12);
}

void test_metrics_no_crossing_gives_dashes_and_counts_as_yield(void** /*state*/) {
  std::vector<Sample> s = hand_lane_change();
  for (auto& r : s) r.host.y = -3.0 + 0.5 * std::sin(r.t);  // weaves but never reaches -1
  const Metrics m = compute_metrics(s);
  assert_false(m.ttl_s.has_value());
  assert_false(m.lct_s.has_value());
  assert_false(m.sy_m.has_value());
  assert_true(m.yielded);
}

void test_metrics_lane_change_that_never_settles_has_no_lct(void** /*state*/) {
  std::vector<Sample> s = hand_lane_change();
  // A last sample 0.2 m off SY: |Y - SY| > 0.1 at the end, so no time "after which" it holds.
  s.back().host.y = 1.5;
  const Metrics m = compute_metrics(s);
  assert_true(m.ttl_s.has_value());
  assert_false(m.lct_s.has_value());
}

void test_metrics_decision_times_are_the_changes_of_the_decision(void** /*state*/) {
  std::vector<Sample> s = hand_lane_change();
  for (auto& r : s) r.host_decision = (r.t >= 1.5 && r.t < 6.0) ? -1 : 0;
  const Metrics m = compute_metrics(s);
  assert_int_equal(m.decision_times_s.size(), 2);
  HLAD_ASSERT_NEAR(m.decision_times_s[0], 1.5, 1e-9);
  HLAD_ASSERT_NEAR(m.decision_times_s[1], 6.0, 1e-9);
}

void test_rect_distance_side_by_side_behind_and_rotated(void** /*state*/) {
  // Side by side, centres 4 m apart in Y, width 1.8: gap 4 - 1.8 = 2.2.
  HLAD_ASSERT_NEAR(rect_distance({0, 0, 0, 4.5, 1.8}, {0, 4, 0, 4.5, 1.8}), 2.2, 1e-12);
  // In line, 10 m apart, length 4.5: gap 10 - 4.5 = 5.5.
  HLAD_ASSERT_NEAR(rect_distance({0, 0, 0, 4.5, 1.8}, {10, 0, 0, 4.5, 1.8}), 5.5, 1e-12);
  // Diagonal: corners (2.25, 0.9) and (10 - 2.25, 5 - 0.9): hypot(5.5, 3.2).
  HLAD_ASSERT_NEAR(rect_distance({0, 0, 0, 4.5, 1.8}, {10, 5, 0, 4.5, 1.8}), std::hypot(5.5, 3.2), 1e-12);
  // A 2x2 square turned by 45 deg at (3, 0): its corner at 3 - sqrt(2) faces the other's side x = 1.
  HLAD_ASSERT_NEAR(rect_distance({0, 0, 0, 2, 2}, {3, 0, kPi / 4, 2, 2}), 2.0 - std::sqrt(2.0), 1e-12);
  // Overlap: 0.
  HLAD_ASSERT_NEAR(rect_distance({0, 0, 0, 4.5, 1.8}, {3, 1, 0.3, 4.5, 1.8}), 0.0, 0.0);
  // Axis-aligned would say these overlap in X; the yawed car's corner clears: oriented matters.
  const double d = rect_distance({0, 0, 0, 4.5, 1.8}, {0, 2.5, 0.2, 4.5, 1.8});
  assert_true(d < 2.5 - 1.8);  // the yawed car's rear corner dips towards the other
}

void test_lcss_matches_a_hand_worked_example(void** /*state*/) {
  // A on the X axis; B: b1 0.2 from a1, b2 0.1 from a3, b3 0.9 from a4 (no match), b4 0.3 from a4.
  // By hand: the common subsequence a1-b1, a3-b2, a4-b4 has length 3 (a2 matches nothing in B,
  // b3 nothing in A), so LCSS = 3 and TS = 3 / min(4, 4) = 0.75.
  const std::vector<Point> a = {{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  const std::vector<Point> b = {{0, 0.2}, {2, 0.1}, {3, 0.9}, {3, 0.3}};
  assert_int_equal(lcss(a, b, 0.5), 3);
  HLAD_ASSERT_NEAR(trajectory_similarity(a, b, 0.5), 0.75, 1e-12);
  // Order matters: reversed B matches only one point in order (a4-b'1 ... ) -> by hand 2:
  // B' = {(3,0.3),(3,0.9),(2,0.1),(0,0.2)}: a4-b'1 then nothing after a4; a3-b'3 then a?-b'4 needs
  // an a after a3 within 0.5 of (0,0.2): none; a1-b'4 alone; best is 1.
  const std::vector<Point> rb = {b[3], b[2], b[1], b[0]};
  assert_int_equal(lcss(a, rb, 0.5), 1);
  // Threshold: with eps = 0.05 nothing matches; with eps = 1 every a_i meets some b in order.
  assert_int_equal(lcss(a, b, 0.05), 0);
  assert_int_equal(lcss(a, b, 1.0), 3);  // b has 4 points but a2 (1,0) is 1.02 from b2: still 3
  // Empty sequence: 0 (Eq. 40's base case) and TS 0.
  assert_int_equal(lcss({}, b, 0.5), 0);
  HLAD_ASSERT_NEAR(trajectory_similarity(a, {}, 0.5), 0.0, 0.0);
  // Identical trajectories: TS = 1.
  HLAD_ASSERT_NEAR(trajectory_similarity(a, a, 0.5), 1.0, 0.0);
}

void test_resample_to_10_hz_interpolates_linearly(void** /*state*/) {
  std::vector<double> t, x, y;
  for (int k = 0; k <= 100; ++k) t.push_back(k * 0.01), x.push_back(2.0 * k * 0.01), y.push_back(1.0);
  const auto p = resample(t, x, y, 10.0);
  assert_int_equal(p.size(), 11);  // 0.0, 0.1, ..., 1.0
  HLAD_ASSERT_NEAR(p[5].x, 1.0, 1e-9);
  HLAD_ASSERT_NEAR(p[10].x, 2.0, 1e-9);
}

void test_idm_free_road_and_following_match_hand_values(void** /*state*/) {
  IdmParams p = competitor_params(2);  // a = 1.8, b = 2, T = 1.2, s0 = 2, v0 = 16.67
  // Free road at v = 0: a.
  HLAD_ASSERT_NEAR(idm_accel(p, 0.0, false, 0.0, 0.0), 1.8, 1e-12);
  // v = 10 behind a leader at 10, gap 30: s* = 2 + 12 = 14; a(1 - (10/16.67)^4 - (14/30)^2).
  const double expect = 1.8 * (1.0 - std::pow(10.0 / 16.67, 4) - (14.0 / 30.0) * (14.0 / 30.0));
  HLAD_ASSERT_NEAR(idm_accel(p, 10.0, true, 30.0, 10.0), expect, 1e-12);
  // Contact: braking bounded by the tyre limit.
  HLAD_ASSERT_NEAR(idm_accel(p, 10.0, true, 0.0, 0.0), -kIdmMaxDecel, 0.0);
}

void test_scenario_tables_match_spec_section_6(void** /*state*/) {
  ScenarioId id;
  id.set = ScenarioSet::kConstantSpeed;
  id.case_no = 6;  // X = -120, v = 12
  InitialConditions ic = initial_conditions(id);
  HLAD_ASSERT_NEAR(ic.v2.x, -120.0, 0.0);
  HLAD_ASSERT_NEAR(ic.v2.vx, 12.0, 0.0);
  HLAD_ASSERT_NEAR(ic.v2.y, 1.0, 0.0);
  HLAD_ASSERT_NEAR(ic.host.x, -100.0, 0.0);
  HLAD_ASSERT_NEAR(ic.host.y, -3.0, 0.0);
  HLAD_ASSERT_NEAR(ic.v3.x, -65.0, 0.0);
  HLAD_ASSERT_NEAR(ic.v3.vx, 5.0, 0.0);
  id.case_no = 7;  // X = -110, v = 8
  ic = initial_conditions(id);
  HLAD_ASSERT_NEAR(ic.v2.x, -110.0, 0.0);
  HLAD_ASSERT_NEAR(ic.v2.vx, 8.0, 0.0);
  id.set = ScenarioSet::kInteraction;
  id.case_no = 2;
  id.competitor = 1;
  ic = initial_conditions(id);
  HLAD_ASSERT_NEAR(ic.v2.x, -118.0, 0.0);
  HLAD_ASSERT_NEAR(ic.v2.vx, 10.5, 0.0);
  assert_true(validate(id).empty());
  id.competitor = 0;
  assert_false(validate(id).empty());
  id.competitor = 1;
  id.case_no = 4;
  assert_false(validate(id).empty());
}

void test_plant_rk4_straight_and_circle_match_closed_form(void** /*state*/) {
  VehicleGeometry g;
  // Straight at 10 m/s with a = 1 for 1 s: x = 10 + 0.5.
  VehicleState s{10.0, 0.0, 0.0, 0.0};
  for (int i = 0; i < 1000; ++i) s = rk4_step(s, 1.0, 0.0, 0.001, g);
  HLAD_ASSERT_NEAR(s.x, 10.5, 1e-9);
  HLAD_ASSERT_NEAR(s.vx, 11.0, 1e-12);
  // Constant steer: the CG moves on a circle of radius R = b_r / sin(beta) about a fixed centre.
  const double delta = 0.05;
  const double beta = std::atan(g.b_r / (g.b_f + g.b_r) * std::tan(delta));
  const double R = g.b_r / std::sin(beta);
  s = VehicleState{10.0, 0.0, 0.0, 0.0};
  // Centre at R to the left of the velocity direction (heading beta at the start).
  const double cx = -R * std::sin(beta), cy = R * std::cos(beta);
  for (int i = 0; i < 5000; ++i) s = rk4_step(s, 0.0, delta, 0.001, g);
  HLAD_ASSERT_NEAR(std::hypot(s.x - cx, s.y - cy), R, 1e-6);
  HLAD_ASSERT_NEAR(s.yaw, 10.0 * std::tan(beta) / g.b_r * 5.0, 1e-9);
}

// The disturbance path of the plant (plant.hpp) against the linear single-track model's steady
// state, solved here from its two balance equations (lateral force, yaw moment) by Cramer's rule:
// F_f = C_f (tan delta - (v_y + b_f r)/u), F_r = C_r (-(v_y - b_r r)/u),
// m u r = F_f + F_r + F_ext, 0 = b_f F_f - b_r F_r + F_side arm.
void test_plant_compliant_tyres_match_the_linear_single_track_steady_state(void** /*state*/) {
  VehicleGeometry g;
  for (double u : {5.0, 16.67, 30.0}) {
    for (double f_side : {0.0, 700.0, -400.0}) {
      for (double bank : {0.0, 0.04}) {
        PlantDisturbance d;
        d.compliant_tyres = true;
        d.mass = 1800.0;
        d.c_f = 70000.0;
        d.c_r = 90000.0;
        d.side_force = f_side;
        d.side_force_arm = 0.4;
        d.bank = bank;
        assert_true(plant_disturbance_error(d) == nullptr);
        const double delta = 0.01;
        const double f_ext = f_side - d.mass * kGravity * std::sin(bank);
        // Unknowns (v_y, r): a11 v_y + a12 r = b1 (lateral), a21 v_y + a22 r = b2 (yaw).
        const double cf = d.c_f, cr = d.c_r, bf = g.b_f, br = g.b_r, t = std::tan(delta);
        const double a11 = -(cf + cr) / u, a12 = -(cf * bf - cr * br) / u - d.mass * u;
        const double b1 = -cf * t - f_ext;
        const double a21 = -(bf * cf - br * cr) / u, a22 = -(bf * bf * cf + br * br * cr) / u;
        const double b2 = -bf * cf * t - f_side * d.side_force_arm;
        const double det = a11 * a22 - a12 * a21;
        const double v_y = (b1 * a22 - a12 * b2) / det, r = (a11 * b2 - b1 * a21) / det;
        const VehicleState s{u, 0.3, 0.0, 0.0};
        const VehicleState dd = single_track_derivative(s, 0.0, delta, g, d);
        HLAD_ASSERT_NEAR(dd.yaw, r, 1e-12);
        // Ground-frame velocity of the CG at yaw 0.3 rad.
        HLAD_ASSERT_NEAR(dd.x, u * std::cos(0.3) - v_y * std::sin(0.3), 1e-9);
        HLAD_ASSERT_NEAR(dd.y, u * std::sin(0.3) + v_y * std::cos(0.3), 1e-9);
      }
    }
  }
  // Understeer: the yaw-rate gain r / tan(delta) = u / (L + K u^2), K = m (b_r/C_f - b_f/C_r) / L.
  PlantDisturbance d;
  d.compliant_tyres = true;
  const double len = g.b_f + g.b_r, k = d.mass * (g.b_r / d.c_f - g.b_f / d.c_r) / len;
  const VehicleState dd = single_track_derivative(VehicleState{25.0, 0.0, 0.0, 0.0}, 0.0, 0.02, g, d);
  HLAD_ASSERT_NEAR(dd.yaw / std::tan(0.02), 25.0 / (len + k * 625.0), 1e-12);
}

// No disturbance is the kinematic model itself; stiff tyres without force converge to it; bad
// disturbance values are named, not simulated.
void test_plant_disturbance_none_is_the_kinematic_model(void** /*state*/) {
  VehicleGeometry g;
  const PlantDisturbance none;
  assert_true(none.none());
  const VehicleState s{14.0, 0.1, 3.0, -2.0};
  const VehicleState a = rk4_step(s, 0.5, 0.03, 0.001, g), b = rk4_step(s, 0.5, 0.03, 0.001, g, none);
  assert_true(a.vx == b.vx && a.yaw == b.yaw && a.x == b.x && a.y == b.y);
  Vehicle plain, with;
  plain.state = with.state = s;
  with.disturbance = none;
  for (int i = 0; i < 2000; ++i) {
    plain.step_with_actuators(0.02, 0.3, 0.001);
    with.step_with_actuators(0.02, 0.3, 0.001);
  }
  assert_true(plain.state.y == with.state.y && plain.state.yaw == with.state.yaw);
  PlantDisturbance stiff;
  stiff.compliant_tyres = true;
  stiff.c_f = stiff.c_r = 1e14;  // the difference shrinks as 1/C: 2e-8 m/s at 1e12
  const VehicleState k1 = single_track_derivative(s, 0.0, 0.03, g);
  const VehicleState k2 = single_track_derivative(s, 0.0, 0.03, g, stiff);
  HLAD_ASSERT_NEAR(k2.yaw, k1.yaw, 1e-9);
  HLAD_ASSERT_NEAR(k2.y, k1.y, 1e-9);
  // The offset and the scale act on the actuator's angle.
  Vehicle off;
  off.state = VehicleState{10.0, 0.0, 0.0, 0.0};
  off.disturbance.steer_offset = 0.01;
  off.disturbance.steer_scale = 1.2;
  for (int i = 0; i < 200; ++i) off.step_with_actuators(0.05, 0.0, 0.001);
  HLAD_ASSERT_NEAR(off.delta_applied, 1.2 * off.steer.angle() + 0.01, 1e-15);
  PlantDisturbance bad;
  bad.side_force = 100.0;  // no lateral force path without compliant tyres
  assert_true(plant_disturbance_error(bad) != nullptr);
  bad = PlantDisturbance{};
  bad.steer_scale = 0.0;
  assert_true(plant_disturbance_error(bad) != nullptr);
  bad = PlantDisturbance{};
  bad.compliant_tyres = true;
  bad.mass = std::nan("");
  assert_true(plant_disturbance_error(bad) != nullptr);
}

void test_actuators_rate_limit_and_lag(void** /*state*/) {
  SteeringActuator st;
  // A 0.2 rad step: the rate limit (0.5 rad/s) holds for the first part: after 0.1 s, 0.05 rad.
  for (int i = 0; i < 100; ++i) st.step(0.2, 0.001);
  HLAD_ASSERT_NEAR(st.angle(), 0.05, 1e-9);
  for (int i = 0; i < 5000; ++i) st.step(0.2, 0.001);
  HLAD_ASSERT_NEAR(st.angle(), 0.2, 1e-6);
  Powertrain pt;
  // First-order lag: after one time constant, 1 - e^-1 of the step.
  const int n = static_cast<int>(kPlant.ax_tau / 0.001 + 0.5);
  for (int i = 0; i < n; ++i) pt.step(2.0, 0.001);
  HLAD_ASSERT_NEAR(pt.accel(), 2.0 * (1.0 - std::exp(-1.0)), 1e-9);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_metrics_hand_made_lane_change_gives_known_ttl_lct_sy),
      cmocka_unit_test(test_metrics_speed_statistics_and_kappa_average),
      cmocka_unit_test(test_metrics_no_crossing_gives_dashes_and_counts_as_yield),
      cmocka_unit_test(test_metrics_lane_change_that_never_settles_has_no_lct),
      cmocka_unit_test(test_metrics_decision_times_are_the_changes_of_the_decision),
      cmocka_unit_test(test_rect_distance_side_by_side_behind_and_rotated),
      cmocka_unit_test(test_lcss_matches_a_hand_worked_example),
      cmocka_unit_test(test_resample_to_10_hz_interpolates_linearly),
      cmocka_unit_test(test_idm_free_road_and_following_match_hand_values),
      cmocka_unit_test(test_scenario_tables_match_spec_section_6),
      cmocka_unit_test(test_plant_rk4_straight_and_circle_match_closed_form),
      cmocka_unit_test(test_plant_compliant_tyres_match_the_linear_single_track_steady_state),
      cmocka_unit_test(test_plant_disturbance_none_is_the_kinematic_model),
      cmocka_unit_test(test_actuators_rate_limit_and_lag),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
