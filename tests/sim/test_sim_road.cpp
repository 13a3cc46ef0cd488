// The simulated road (host_sim/loop/road.hpp) against hand-derived geometry: the paper's straight
// road gives back the ground frame, an arc its circle, a clothoid its Fresnel series, and a road
// of all three is continuous and projects its own points back to where they were laid.
#include <cmath>

#include "host_sim/loop/road.hpp"
#include "tests/cmocka_cxx.hpp"

using namespace hlad;
using namespace hlad::sim;

namespace {

constexpr double kPi = 3.14159265358979323846;

void assert_near(double a, double b, double tol) {
  if (!(std::fabs(a - b) <= tol)) {
    fail_msg("%.12f != %.12f (tolerance %.3g)", a, b, tol);
  }
}

void test_the_paper_road_is_the_ground_frame(void** /*state*/) {
  Road road;  // the paper's road by default
  const double xs[] = {-120.0, 0.0, 37.3, 999.0, 1400.0};
  const double ys[] = {-3.0, -1.0001, -0.9999, 1.0, 2.9};
  for (double x : xs) {
    for (double y : ys) {
      const RoadFrame f = road.project(x, y);
      assert_near(f.s, x, 1e-9);
      assert_true(f.d == y);  // exactly: the ECU's lane info must not move by a bit
      assert_true(f.kappa == 0.0 && f.heading == 0.0);
      const LaneView v = road.view(x, y, 0.02);
      assert_int_equal(v.lane, y > params::kRoad.lane_line ? 1 : 0);
      assert_true(v.lane_centre ==
                  (v.lane == 1 ? params::kRoad.left_lane_centre : params::kRoad.right_lane_centre));
      assert_int_equal(v.lane_count, 2);
      assert_true(v.speed_limit == params::kRoad.v_max);
      assert_near(v.heading, 0.02, 1e-15);
    }
  }
  // Beyond the lanes: no lane in the road frame, the nearest one for the camera.
  assert_int_equal(road.project(10.0, -5.5).lane, -1);
  assert_int_equal(road.view(10.0, -5.5, 0.0).lane, 0);
  assert_int_equal(road.project(10.0, 3.5).lane, -1);
  assert_int_equal(road.view(10.0, 3.5, 0.0).lane, 1);
}

// A left arc of radius R from the origin heading +X: centre (0, R); the point at angle phi and
// radius R - d lies at s = R phi, d to the left.
void test_an_arc_is_its_circle(void** /*state*/) {
  const double R = 250.0;
  RoadSpec spec;
  spec.segments = {RoadSegment{R * kPi / 2, 1.0 / R, 1.0 / R}};
  spec.lane_count = 3;
  spec.right_lane_centre = 0.0;
  spec.lane_width = 3.5;
  Road road;
  assert_string_equal(road.configure(spec).c_str(), "");
  for (double phi = 0.05; phi < kPi / 2; phi += 0.2) {
    for (double d = -1.5; d <= 8.0; d += 1.9) {
      const double x = (R - d) * std::sin(phi), y = R - (R - d) * std::cos(phi);
      const RoadFrame f = road.project(x, y);
      assert_near(f.s, R * phi, 1e-7);
      assert_near(f.d, d, 1e-7);
      assert_near(f.heading, phi, 1e-9);
      assert_near(f.kappa, 1.0 / R, 1e-15);
      const int lane = static_cast<int>(std::floor((d + 1.75) / 3.5));
      assert_int_equal(f.lane, lane >= 0 && lane < 3 ? lane : -1);
      const LaneView v = road.view(x, y, phi + 0.01);
      assert_near(v.heading, 0.01, 1e-9);
      assert_near(v.kappa, 1.0 / (R - 3.5 * v.lane), 1e-12);  // the lane centre's own radius
      assert_near(v.offset, d - 3.5 * v.lane, 1e-7);
    }
  }
  // The end pose, then the straight continuation northwards.
  double x = 0, y = 0, h = 0, k = 0, dk = 0;
  road.pose_at(R * kPi / 2, &x, &y, &h, &k, &dk);
  assert_near(x, R, 1e-9);
  assert_near(y, R, 1e-9);
  road.pose_at(R * kPi / 2 + 50.0, &x, &y, &h, &k, &dk);
  assert_near(x, R, 1e-9);
  assert_near(y, R + 50.0, 1e-9);
  assert_true(k == 0.0);
}

// Fresnel by its power series: x(L) = sum (-1)^n a^2n L^(4n+1) / ((2n)! (4n+1)), y(L) likewise
// with odd powers, for the heading a t^2 (a = c / 2, curvature c t from 0).
void fresnel_series(double a, double L, double* x, double* y) {
  double sx = 0.0, sy = 0.0, fact = 1.0;  // fact = m!
  for (int m = 0; m < 30; ++m) {
    if (m > 0) fact *= m;
    const double term = std::pow(a, m) * std::pow(L, 2 * m + 1) / (fact * (2 * m + 1));
    const int sign = (m / 2) % 2 == 0 ? 1 : -1;
    if (m % 2 == 0) {
      sx += sign * term;
    } else {
      sy += sign * term;
    }
  }
  *x = sx;
  *y = sy;
}

void test_a_clothoid_is_its_fresnel_series(void** /*state*/) {
  const double L = 120.0, k1 = 1.0 / 250.0;
  RoadSpec spec;
  spec.segments = {RoadSegment{L, 0.0, k1}};
  Road road;
  assert_string_equal(road.configure(spec).c_str(), "");
  for (double u = 10.0; u <= L; u += 27.5) {
    double x = 0, y = 0, h = 0, k = 0, dk = 0;
    road.pose_at(u, &x, &y, &h, &k, &dk);
    double fx = 0, fy = 0;
    fresnel_series(0.5 * k1 / L, u, &fx, &fy);
    assert_near(x, fx, 1e-9);
    assert_near(y, fy, 1e-9);
    assert_near(h, 0.5 * k1 / L * u * u, 1e-14);
    assert_near(k, k1 * u / L, 1e-15);
    assert_near(dk, k1 / L, 1e-15);
  }
}

RoadSpec mixed_road() {
  RoadSpec spec;
  spec.x0 = 10.0;
  spec.y0 = -4.0;
  spec.heading0 = 0.3;
  spec.segments = {RoadSegment{80.0, 0.0, 0.0},
                   RoadSegment{60.0, 0.0, 1.0 / 250},
                   RoadSegment{150.0, 1.0 / 250, 1.0 / 250},
                   RoadSegment{60.0, 1.0 / 250, -1.0 / 400},
                   RoadSegment{100.0, -1.0 / 400, -1.0 / 400},
                   RoadSegment{50.0, -1.0 / 400, 0.0}};
  spec.lane_count = 4;
  spec.lane_width = 3.75;
  spec.right_lane_centre = 0.0;
  return spec;
}

void test_a_mixed_road_is_continuous_and_projects_back(void** /*state*/) {
  Road road;
  assert_string_equal(road.configure(mixed_road()).c_str(), "");
  assert_near(road.length(), 500.0, 1e-12);
  // Continuous in position and heading across every joint.
  const double joints[] = {80.0, 140.0, 290.0, 350.0, 450.0};
  for (double s : joints) {
    double xa, ya, ha, ka, dka, xb, yb, hb, kb, dkb;
    road.pose_at(s - 1e-6, &xa, &ya, &ha, &ka, &dka);
    road.pose_at(s + 1e-6, &xb, &yb, &hb, &kb, &dkb);
    assert_near(std::hypot(xb - xa, yb - ya), 2e-6, 1e-9);
    assert_near(hb, ha, 1e-8);
    assert_near(kb, ka, 1e-8);  // no curvature step: clothoids join straights to arcs
  }
  // Laid at (s, d), found at (s, d).
  for (double s = -30.0; s < 560.0; s += 13.7) {
    for (double d = -2.0; d <= 13.0; d += 2.5) {
      double x = 0, y = 0;
      road.to_ground(s, d, &x, &y);
      const RoadFrame f = road.project(x, y);
      assert_near(f.s, s, 1e-6);
      assert_near(f.d, d, 1e-6);
    }
  }
}

// The road's edges follow its lanes: half a lane beyond the outer centres (hand-derived: eight
// lanes of 3.0 m from lane 0 at -3 reach from -4.5 to 19.5; one lane of 5 m from -5.5 to -0.5),
// and a point just beyond an edge is off the lanes, one just inside it in the outer lane.
void test_the_edges_follow_the_count_and_width(void** /*state*/) {
  struct Case {
    int count;
    double width, right, left;
  };
  const Case cases[] = {
      {8, 3.0, -4.5, 19.5}, {1, 5.0, -5.5, -0.5}, {5, 3.5, -4.75, 12.75}, {2, 4.0, -5.0, 3.0}};
  for (const Case& c : cases) {
    RoadSpec spec = paper_road();
    spec.lane_count = c.count;
    spec.lane_width = c.width;
    Road road;
    assert_string_equal(road.configure(spec).c_str(), "");
    assert_near(road.right_edge(), c.right, 1e-12);
    assert_near(road.left_edge(), c.left, 1e-12);
    assert_int_equal(road.project(20.0, c.right - 0.01).lane, -1);
    assert_int_equal(road.project(20.0, c.right + 0.01).lane, 0);
    assert_int_equal(road.project(20.0, c.left - 0.01).lane, c.count - 1);
    assert_int_equal(road.project(20.0, c.left + 0.01).lane, -1);
    const LaneView v = road.view(20.0, c.left - 0.01, 0.0);
    assert_int_equal(v.lane_count, c.count);
    assert_true(v.lane_width == c.width);
    assert_near(v.lane_centre, -3.0 + (c.count - 1) * c.width, 1e-12);
  }
}

void test_an_unsound_road_is_refused(void** /*state*/) {
  Road road;
  RoadSpec bad = mixed_road();
  bad.lane_count = 0;
  assert_string_equal(road.configure(bad).c_str(), "lane count outside 1..8");
  bad.lane_count = 9;
  assert_string_equal(road.configure(bad).c_str(), "lane count outside 1..8");
  bad = mixed_road();
  bad.lane_width = NAN;
  assert_string_equal(road.configure(bad).c_str(), "lane width outside [2, 6] m");
  bad = mixed_road();
  bad.segments.clear();
  assert_string_equal(road.configure(bad).c_str(), "a road needs at least one segment");
  bad = mixed_road();
  bad.segments[1].length = -1.0;
  assert_string_equal(road.configure(bad).c_str(), "a segment length outside (0, 100 km]");
  bad = mixed_road();
  bad.segments[2].kappa_end = 0.5;
  assert_string_equal(road.configure(bad).c_str(), "a curvature beyond 0.2 1/m (a 5 m radius)");
  bad = mixed_road();
  bad.speed_limit = 0.0;
  assert_string_equal(road.configure(bad).c_str(), "speed limit outside (0, v_phys_max]");
  // Refused: the road stays the paper's.
  assert_true(road.project(50.0, 1.0).d == 1.0);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_the_paper_road_is_the_ground_frame),
      cmocka_unit_test(test_an_arc_is_its_circle),
      cmocka_unit_test(test_a_clothoid_is_its_fresnel_series),
      cmocka_unit_test(test_a_mixed_road_is_continuous_and_projects_back),
      cmocka_unit_test(test_the_edges_follow_the_count_and_width),
      cmocka_unit_test(test_an_unsound_road_is_refused),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
