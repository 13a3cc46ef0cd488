// The traffic metrics (docs/traffic.md, "Metrics") and the object-slot selection on hand-made
// traces whose answers are worked out by hand in the comments, not by the code.
#include <cmath>
#include <string>
#include <vector>

#include "host_sim/experiments/traffic_metrics.hpp"
#include "host_sim/experiments/traffic_report.hpp"
#include "host_sim/sumo/object_selection.hpp"
#include "tests/cmocka_cxx.hpp"

using namespace hlad::sim;

namespace {

TrafficVehicle car(const std::string& id, double x, double y, double v, double accel = 0.0) {
  TrafficVehicle c;
  c.id = id;
  c.state = VehicleState{v, 0.0, x, y};
  c.accel = accel;
  c.length = 4.5;
  c.width = 1.8;
  c.lane = y > -1.0 ? 1 : 0;
  return c;
}

TrafficStep step_at(int k, const TrafficVehicle& host, std::vector<TrafficVehicle> others = {}) {
  TrafficStep s;
  s.t = 0.1 * k;
  s.host = host;
  s.host.id = "host";
  s.others = std::move(others);
  return s;
}

void test_ttc_by_hand(void** /*state*/) {
  const TrafficVehicle host = car("host", 0.0, -3.0, 15.0);
  // Leader 20 m ahead at 10 m/s: bumper gap 20 - 4.5 = 15.5 m, closing 5 m/s: 3.1 s.
  HLAD_ASSERT_NEAR(*time_to_collision(host, car("a", 20.0, -3.0, 10.0)), 3.1, 1e-12);
  // A faster leader, a vehicle in the other lane (4 m beside): not closing, not in the path.
  assert_false(time_to_collision(host, car("b", 20.0, -3.0, 16.0)).has_value());
  assert_false(time_to_collision(host, car("c", 20.0, 1.0, 10.0)).has_value());
  // 1.7 m beside: the 1.8 m wide cars still share 0.1 m of lateral space.
  HLAD_ASSERT_NEAR(*time_to_collision(host, car("d", 20.0, -1.3, 10.0)), 3.1, 1e-12);
  // A follower 15 m behind at 20 m/s: gap 10.5 m, closing 5 m/s: 2.1 s. Overlapping: 0.
  HLAD_ASSERT_NEAR(*time_to_collision(host, car("e", -15.0, -3.0, 20.0)), 2.1, 1e-12);
  HLAD_ASSERT_NEAR(*time_to_collision(host, car("f", 3.0, -3.0, 15.0)), 0.0, 0.0);
}

// The host at 15 m/s closes on a leader at 10 m/s: x_h = 1.5 k, x_l = 20 + k (k the 0.1 s step),
// TTC = (20 + k - 1.5 k - 4.5) / 5 = 3.1 - 0.1 k, below 1.5 s for k = 17..30 (14 steps, 1.4 s),
// at least 0.1 s (k = 30); the bumper gap 15.5 - 0.5 k is 0.5 m at k = 30.
void test_ttc_drop_and_seconds_below(void** /*state*/) {
  TrafficTrace tr;
  for (int k = 0; k <= 30; ++k)
    tr.steps.push_back(step_at(k, car("host", 1.5 * k, -3.0, 15.0), {car("lead", 20.0 + k, -3.0, 10.0)}));
  const TrafficMetrics m = traffic_metrics(tr);
  HLAD_ASSERT_NEAR(*m.min_ttc_s, 0.1, 1e-9);
  HLAD_ASSERT_NEAR(m.ttc_below_s, 1.4, 1e-9);
  HLAD_ASSERT_NEAR(m.min_gap_m, 0.5, 1e-9);
  assert_int_equal(m.collisions, 0);
  HLAD_ASSERT_NEAR(m.mean_speed_mps, 15.0, 1e-12);
  std::printf(
      "closing on a leader: min TTC %.3f s (0.1), TTC < 1.5 s for %.2f s (1.4), min gap %.3f m (0.5)\n",
      *m.min_ttc_s, m.ttc_below_s, m.min_gap_m);
}

// A lane change at a constant 1 m/s from Y = -3 (t = 2 s) to Y = +1 (t = 6 s): it crosses the lane
// line Y = -1 at t = 4 s, lasts 4 s; d2Y/dt2 at the kinks is (0.1 - 0 + 0) / 0.1^2 = 10 m/s^2. The
// follower "f" in the target lane, 30 m behind, brakes at 2.5 m/s^2 at t = 3 s (inside the window
// 2 .. 6 + 3 s) and at 4 m/s^2 at t = 11.5 s (outside it): imposed 2.5 m/s^2.
void test_lane_change_duration_and_imposed_deceleration(void** /*state*/) {
  TrafficTrace tr;
  for (int k = 0; k <= 120; ++k) {
    const double t = 0.1 * k;
    const double y = t <= 2.0 ? -3.0 : (t >= 6.0 ? 1.0 : -3.0 + (t - 2.0));
    TrafficVehicle host = car("host", 15.0 * t, y, 15.0);
    host.lane = y >= -1.0 ? 1 : 0;
    const double a = k == 30 ? -2.5 : (k == 115 ? -4.0 : -1.0);
    tr.steps.push_back(step_at(k, host, {car("f", 15.0 * t - 30.0, 1.0, 15.0, a)}));
  }
  const TrafficMetrics m = traffic_metrics(tr);
  assert_int_equal(m.lane_changes.size(), 1);
  const LaneChange& lc = m.lane_changes[0];
  assert_int_equal(lc.from_lane, 0);
  assert_int_equal(lc.to_lane, 1);
  HLAD_ASSERT_NEAR(lc.t_start, 2.0, 1e-9);
  HLAD_ASSERT_NEAR(lc.t_cross, 4.0, 1e-9);
  assert_true(lc.t_end.has_value());
  HLAD_ASSERT_NEAR(*lc.duration(), 4.0, 1e-9);
  assert_string_equal(lc.new_follower.c_str(), "f");
  HLAD_ASSERT_NEAR(*lc.imposed_decel, 2.5, 1e-12);
  assert_int_equal(m.lc_completed, 1);
  assert_int_equal(m.lc_started, 1);
  assert_int_equal(m.lc_aborted, 0);
  HLAD_ASSERT_NEAR(*m.lc_duration_mean_s, 4.0, 1e-9);
  HLAD_ASSERT_NEAR(m.peak_ay_mps2, 10.0, 1e-6);
  assert_false(m.min_ttc_s.has_value());  // the follower keeps 25.5 m at the same speed
  std::printf(
      "lane change: start %.2f s, crossing %.2f s, end %.2f s, duration %.2f s (4), imposed %.2f m/s^2 "
      "(2.5), peak a_y %.2f m/s^2 (10)\n",
      lc.t_start, lc.t_cross, *lc.t_end, *lc.duration(), *lc.imposed_decel, m.peak_ay_mps2);
}

// Y out to -2.2 (0.8 m off the centre, past the 0.5 m excursion) and back, never across Y = -1.
void test_abort_is_counted_without_a_lane_change(void** /*state*/) {
  TrafficTrace tr;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.1 * k;
    const double off = t < 2.0 ? 0.0 : (t < 4.0 ? 0.4 * (t - 2.0) : std::max(0.0, 0.8 - 0.4 * (t - 4.0)));
    tr.steps.push_back(step_at(k, car("host", 15.0 * t, -3.0 + off, 15.0)));
  }
  const TrafficMetrics m = traffic_metrics(tr);
  assert_int_equal(m.lc_aborted, 1);
  assert_int_equal(m.lane_changes.size(), 0);
  assert_int_equal(m.lc_started, 1);
  assert_int_equal(m.lc_completed, 0);
}

// Contact at steps 10..12 (rectangles overlap), 20..21 (overlap, SUMO reports step 20) and a
// SUMO-only report at step 30 (rectangles 1 m apart): three contact episodes, two seen by the
// rectangles, two by SUMO.
void test_collisions_counted_once_per_contact(void** /*state*/) {
  TrafficTrace tr;
  for (int k = 0; k <= 40; ++k) {
    const bool touch = (k >= 10 && k <= 12) || (k >= 20 && k <= 21);
    const double x_other = touch ? 2.0 : (k == 30 ? 5.5 : 30.0);
    TrafficStep s = step_at(k, car("host", 0.0, -3.0, 10.0), {car("c", x_other, -3.0, 10.0)});
    if (k == 20 || k == 30) s.sumo_collisions.push_back("c");
    tr.steps.push_back(s);
  }
  const TrafficMetrics m = traffic_metrics(tr);
  assert_int_equal(m.collisions, 3);
  assert_int_equal(m.rect_collisions, 2);
  assert_int_equal(m.sumo_collisions, 2);
  HLAD_ASSERT_NEAR(m.min_gap_m, 0.0, 0.0);
}

// 10 m/s (below 0.8 x 16.67 = 13.3) behind a leader at 10 m/s 15 m ahead (bumper gap 10.5 m <=
// 2.5 s x 10 + 10 m): stuck while the left lane is empty (every step after the first, 3.0 s), not
// while a car drives alongside in it.
void test_stuck_behind_a_slow_leader(void** /*state*/) {
  TrafficTrace free_left, blocked;
  for (int k = 0; k <= 30; ++k) {
    const double x = 10.0 * 0.1 * k;
    const TrafficVehicle host = car("host", x, -3.0, 10.0);
    free_left.steps.push_back(step_at(k, host, {car("lead", x + 15.0, -3.0, 10.0)}));
    blocked.steps.push_back(step_at(k, host, {car("lead", x + 15.0, -3.0, 10.0), car("side", x, 1.0, 10.0)}));
  }
  HLAD_ASSERT_NEAR(traffic_metrics(free_left).stuck_s, 3.0, 1e-9);
  HLAD_ASSERT_NEAR(traffic_metrics(blocked).stuck_s, 0.0, 0.0);
}

// The same host and leader, the left lane empty, the host moving over from t = 1.0 s at 2 m/s
// (Y = -3 + 2 (t - 1)): its lateral motion starts at 1.0 s, its centre crosses Y = -1 at the step
// of 2.1 s (Y = -0.8), and in the left lane nobody leads it. Stuck 0.1 .. 0.9 s (0.9 s); from the
// start of the lateral motion to the crossing the change is taking the room (not stuck: 1.1 s
// more before), after it the host is free.
void test_stuck_ends_when_the_lane_change_starts(void** /*state*/) {
  TrafficTrace tr;
  for (int k = 0; k <= 30; ++k) {
    const double t = 0.1 * k, x = 10.0 * t;
    const double y = t < 1.0 ? -3.0 : -3.0 + 2.0 * (t - 1.0);
    tr.steps.push_back(step_at(k, car("host", x, y, 10.0), {car("lead", x + 15.0, -3.0, 10.0)}));
  }
  const TrafficMetrics m = traffic_metrics(tr);
  assert_int_equal(m.lane_changes.size(), 1);
  HLAD_ASSERT_NEAR(m.lane_changes[0].t_start, 1.0, 1e-9);
  HLAD_ASSERT_NEAR(m.lane_changes[0].t_cross, 2.1, 1e-9);
  HLAD_ASSERT_NEAR(m.stuck_s, 0.9, 1e-9);
}

// Host in the right lane at x = 0, not moving laterally: the origin leader, then the left lane's
// leader and follower, then the rest by distance; 200 m ahead is out of a 150 m range.
void test_slot_order_by_role_then_distance(void** /*state*/) {
  const std::vector<SlotCandidate> others = {
      {-8.0, -3.0},   // 0: right-lane follower, 8 m
      {40.0, -3.0},   // 1: right-lane leader
      {200.0, -3.0},  // 2: out of range
      {-30.0, 1.0},   // 3: left-lane follower
      {25.0, 1.0},    // 4: left-lane leader
      {60.0, 1.0},    // 5: left lane, further ahead
  };
  const std::vector<int> order = order_objects(0.0, -3.0, 0.0, others, 150.0, 2);
  const std::vector<int> want = {1, 4, 3, 0, 5};
  assert_int_equal(order.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) assert_int_equal(order[i], want[i]);
  // In the left lane moving right (the target is the right lane): the left-lane leader first,
  // then the right lane's leader and follower, then the left-lane leader's own leader (5, ahead
  // of the 30 m follower 3).
  const std::vector<int> moving = order_objects(0.0, 0.8, -0.5, others, 150.0, 2);
  const std::vector<int> want_moving = {4, 1, 0, 5, 3};
  for (size_t i = 0; i < want_moving.size(); ++i) assert_int_equal(moving[i], want_moving[i]);
  // Nobody ahead in the own lane: the roles that exist, in order.
  const std::vector<int> no_leader = order_objects(0.0, -3.0, 0.0, {{-8.0, -3.0}, {25.0, 1.0}}, 150.0, 2);
  assert_int_equal(no_leader[0], 1);
  assert_int_equal(no_leader[1], 0);
}

// Three lanes, the host keeping the middle lane (Y = +1): its leader, then the two side lanes'
// leaders and followers nearest first (the farthest of the four is left to the rest); moving
// left, the left lane's leader and follower; in the right lane the left lane only, as on two.
void test_slot_order_on_three_lanes(void** /*state*/) {
  const std::vector<SlotCandidate> others = {
      {30.0, 1.0},   // 0: own-lane leader
      {-12.0, 5.0},  // 1: left-lane follower, 12 m
      {50.0, 5.0},   // 2: left-lane leader, 50 m
      {20.0, -3.0},  // 3: right-lane leader, 20 m
      {-6.0, -3.0},  // 4: right-lane follower, 6 m
      {-40.0, 1.0},  // 5: own-lane follower
  };
  const std::vector<int> keeping = order_objects(0.0, 1.0, 0.0, others, 150.0, 3);
  const std::vector<int> want_keeping = {0, 4, 1, 3, 2, 5};
  assert_int_equal(keeping.size(), want_keeping.size());
  for (size_t i = 0; i < want_keeping.size(); ++i) assert_int_equal(keeping[i], want_keeping[i]);
  const std::vector<int> left = order_objects(0.0, 1.0, 0.5, others, 150.0, 3);
  const std::vector<int> want_left = {0, 2, 1, 4, 3, 5};
  for (size_t i = 0; i < want_left.size(); ++i) assert_int_equal(left[i], want_left[i]);
  const std::vector<int> right_lane = order_objects(0.0, -3.0, 0.0, others, 150.0, 3);
  assert_int_equal(right_lane[0], 3);
  assert_int_equal(right_lane[1], 0);
  assert_int_equal(right_lane[2], 5);
}

// The origin-lane leader's own leader follows the target lane's roles (ahead of a nearer other);
// past the line, moving towards its new lane's centre, the host keeps the change's lanes: the
// lane it comes from is the origin (the car it passes there keeps the first slot), its own the
// target, as before the line; past its new centre the next lane is the target again.
void test_slot_order_keeps_the_change_lanes_past_the_line(void** /*state*/) {
  const std::vector<SlotCandidate> others = {
      {20.0, -3.0},  // 0: lane 0, ahead: the car being passed
      {30.0, 1.0},   // 1: lane 1 leader
      {-10.0, 1.0},  // 2: lane 1 follower
      {50.0, -3.0},  // 3: lane 0, ahead of 0: its leader
      {15.0, 5.0},   // 4: lane 2, ahead
      {-5.0, 5.0},   // 5: lane 2, behind
  };
  const std::vector<int> want = {0, 1, 2, 3, 5, 4};
  for (const double y : {-1.5, -0.5}) {  // before and past the line at Y = -1, moving left
    const std::vector<int> order = order_objects(0.0, y, 1.0, others, 150.0, 3);
    assert_int_equal(order.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) assert_int_equal(order[i], want[i]);
  }
  const std::vector<int> beyond = order_objects(0.0, 1.3, 1.0, others, 150.0, 3);  // past lane 1's centre
  const std::vector<int> want_beyond = {1, 4, 5, 2, 0, 3};
  for (size_t i = 0; i < want_beyond.size(); ++i) assert_int_equal(beyond[i], want_beyond[i]);
  // Two lanes, keeping lane 0: the leader's leader 50 m ahead before the 8 m follower behind.
  const std::vector<int> two =
      order_objects(0.0, -3.0, 0.0, {{-8.0, -3.0}, {20.0, -3.0}, {50.0, -3.0}}, 150.0, 2);
  const std::vector<int> want_two = {1, 2, 0};
  for (size_t i = 0; i < want_two.size(); ++i) assert_int_equal(two[i], want_two[i]);
}

// Type 7: h = (n - 1) p; {1..5}: p5 1.2, p50 3, p95 4.8.
void test_percentile_by_hand(void** /*state*/) {
  const std::vector<double> v = {5.0, 1.0, 4.0, 2.0, 3.0};
  HLAD_ASSERT_NEAR(percentile(v, 5.0), 1.2, 1e-12);
  HLAD_ASSERT_NEAR(percentile(v, 50.0), 3.0, 1e-12);
  HLAD_ASSERT_NEAR(percentile(v, 95.0), 4.8, 1e-12);
  assert_true(std::isnan(percentile({}, 5.0)));
  const SummaryKey k = summary_key("7,hlad,HLM-B,dense,sl2015,0,1.0");
  assert_int_equal(k.seed, 7);
  assert_string_equal(k.cell.c_str(), "hlad_HLM-B_dense_sl2015");
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_ttc_by_hand),
      cmocka_unit_test(test_ttc_drop_and_seconds_below),
      cmocka_unit_test(test_lane_change_duration_and_imposed_deceleration),
      cmocka_unit_test(test_abort_is_counted_without_a_lane_change),
      cmocka_unit_test(test_collisions_counted_once_per_contact),
      cmocka_unit_test(test_stuck_behind_a_slow_leader),
      cmocka_unit_test(test_stuck_ends_when_the_lane_change_starts),
      cmocka_unit_test(test_slot_order_by_role_then_distance),
      cmocka_unit_test(test_slot_order_on_three_lanes),
      cmocka_unit_test(test_slot_order_keeps_the_change_lanes_past_the_line),
      cmocka_unit_test(test_percentile_by_hand),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
