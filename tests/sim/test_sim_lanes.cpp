// Three lanes in closed loop (docs/model.md, "Road geometry", "Decision rules"): `three-lane` (a
// change left past a slow leader at 16.67 m/s, then the keep-right return) and `highway` (30 m/s,
// a truck ahead, a faster car behind in the middle lane: the host waits for it, passes the truck on
// the left, returns right), both models. The changes complete in their target lanes, the returns
// start only with room by the safe-gap rule (checked here in double against the vehicle left
// behind), no lane off the road is ever targeted, and without keep_right the host stays left.
// `lanes` on five lanes of 3.5 m and on eight of 3.0 m (the road's count and width on the bus):
// from the rightmost lane a change left and back, from the leftmost changes right, one lane each,
// every TARGET_Y a lane of the road and the car's body between its edges.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "host_sim/loop/ecu_link.hpp"
#include "host_sim/loop/simulation.hpp"
#include "tests/cmocka_cxx.hpp"
#include "tests/reference/decision_reference.hpp"

using namespace hlad;
using namespace hlad::sim;

namespace {

constexpr double kSettleTol = 0.1;  // m from the last lane's centre at the end
constexpr double kCarLength = params::kVehicle.length;

RunResult run_lanes(ScenarioSet set, const char* model, bool keep_right, int case_no = 1, int lanes = 0,
                    double lane_width = 0.0) {
  RunOptions opt;
  opt.id.set = set;
  opt.id.case_no = case_no;
  opt.id.model = model;
  opt.id.lanes = lanes;
  opt.id.lane_width = lane_width;
  assert_string_equal(validate(opt.id).c_str(), "");
  opt.duration_s = run_duration(opt.id);
  std::unique_ptr<EcuLink> link = keep_right ? make_scene_link(set, model) : make_embedded_link();
  assert_non_null(link.get());
  RunResult r = run_scenario(opt, *link);
  assert_true(r.error.empty());
  return r;
}

// The lanes the host's CG went through, in order, and when each change (ECU decision) started.
struct LaneStory {
  std::vector<int> lanes;
  std::vector<size_t> starts;  // sample index of each change's start
  std::vector<int> sides;      // its direction (-1 left, +1 right)
  int lane_min = 99, lane_max = -99;
  double a_lat_max = 0.0;
  int mode_max = 0;
};
LaneStory story_of(const RunResult& r) {
  LaneStory s;
  int last_decision = 0;
  for (size_t i = 0; i < r.samples.size(); ++i) {
    const Sample& x = r.samples[i];
    const int lane = r.lane[i].lane;
    if (s.lanes.empty() || s.lanes.back() != lane) s.lanes.push_back(lane);
    s.lane_min = std::min(s.lane_min, lane);
    s.lane_max = std::max(s.lane_max, lane);
    if (x.host_decision != 0 && last_decision == 0) {
      s.starts.push_back(i);
      s.sides.push_back(x.host_decision);
    }
    last_decision = x.host_decision;
    s.a_lat_max = std::max(s.a_lat_max, std::fabs(x.host.vx * x.host_yaw_rate));
    if (x.t > 1.0) s.mode_max = std::max(s.mode_max, x.host_mode);  // after the start-up
  }
  return s;
}

// The first sample from `from` on where the host's rectangle (with its yaw) reaches past the line
// between lane 0 and lane 1 (of `lane_width`) towards `side`: where the safe-gap rule applies.
size_t entry_of(const RunResult& r, size_t from, int side, double lane_width) {
  const double line = params::kRoad.right_lane_centre + lane_width / 2.0;
  for (size_t i = from; i < r.samples.size(); ++i) {
    const VehicleState& h = r.samples[i].host;
    const double reach = params::kVehicle.width / 2.0 + kCarLength / 2.0 * std::fabs(h.yaw);
    if (side < 0 ? h.y + reach > line : h.y - reach < line) return i;
  }
  return r.samples.size() - 1;
}

// The safe-gap rule in double (tests/reference) between the host and `other` in one lane: the
// bumper gap less what the rule needs (>= 0: room). kPredictionTol covers the difference between
// the game's 3 s prediction and the closed loop's path.
constexpr double kPredictionTol = 0.5;  // m
double gap_margin(const VehicleState& host, const VehicleState& other, double other_length) {
  const ref::decision::P p{params::kHlmA};
  const double bumper = std::fabs(other.x - host.x) - (kCarLength + other_length) / 2.0;
  const bool host_behind = host.x < other.x;
  const double need = host_behind ? ref::decision::safe_gap(p, host.vx, other.vx)
                                  : ref::decision::safe_gap(p, other.vx, host.vx);
  return bumper - need;
}
void check_room(const RunResult& r, size_t start, int side, bool other_is_v2, double other_length,
                double lane_width = params::kRoad.lane_width) {
  const Sample& x = r.samples[entry_of(r, start, side, lane_width)];
  const VehicleState& other = other_is_v2 ? x.v2 : x.v3;
  const double m = gap_margin(x.host, other, other_length);
  std::printf("  into the %s lane at %.2f s: V%d dx %.2f m, safe-gap margin %.2f m\n",
              side < 0 ? "left" : "right", x.t, other_is_v2 ? 2 : 3, other.x - x.host.x, m);
  assert_true(m >= -kPredictionTol);
}

void print_story(const char* what, const char* model, const RunResult& r, const LaneStory& s) {
  std::printf("%s %s: lanes", what, model);
  for (int l : s.lanes) std::printf(" %d", l);
  std::printf("; changes");
  for (size_t k = 0; k < s.starts.size(); ++k) {
    const Sample& x = r.samples[s.starts[k]];
    std::printf(" %s at %.2f s (x %.1f, v %.2f m/s, V2 dx %.1f, V3 dx %.1f)",
                s.sides[k] < 0 ? "left" : "right", x.t, x.host.x, x.host.vx, x.v2.x - x.host.x,
                x.v3.x - x.host.x);
  }
  std::printf("; end offset %.3f m, min gap %.2f m, peak |a_lat| %.2f m/s^2, vx avg %.2f, max mode %d\n",
              r.lane.back().offset, r.metrics.min_gap_m, s.a_lat_max, r.metrics.vx_avg_mps, s.mode_max);
}

// Common: left, then right back to lane 0, settled, on the road, no contact, active throughout.
void check_left_then_back(const RunResult& r, const LaneStory& s) {
  assert_true(s.lanes == std::vector<int>({0, 1, 0}));
  assert_int_equal(s.sides.size(), 2);
  assert_int_equal(s.sides[0], -1);
  assert_int_equal(s.sides[1], 1);
  assert_true(s.lane_min >= 0 && s.lane_max <= kThreeLanes - 1);
  assert_true(std::fabs(r.lane.back().offset) <= kSettleTol);
  assert_true(r.metrics.min_gap_m > 0.0);
  assert_true(s.a_lat_max <= params::kSupervisor.a_lat_max);
  assert_int_equal(s.mode_max, 1);
}

void test_three_lanes_change_left_then_keep_right(void**) {
  for (const char* model : {"HLM-A", "HLM-B"}) {
    const RunResult r = run_lanes(ScenarioSet::kThreeLane, model, true);
    const LaneStory s = story_of(r);
    print_story("three-lane, keep_right", model, r, s);
    check_left_then_back(r, s);
    // The return enters the right lane with room: V3, passed, keeps its safe gap to the host.
    assert_true(r.samples[s.starts[1]].v3.x < r.samples[s.starts[1]].host.x);
    check_room(r, s.starts[1], 1, false, kCarLength);
    assert_true(std::fabs(r.samples.back().host.vx - params::kRoad.v_max) < 0.3);
  }
}

void test_three_lanes_without_keep_right_stay_left(void**) {
  for (const char* model : {"HLM-A", "HLM-B"}) {
    const RunResult r = run_lanes(ScenarioSet::kThreeLane, model, false);
    const LaneStory s = story_of(r);
    print_story("three-lane, the file's set (keep_right 0)", model, r, s);
    assert_true(s.lanes == std::vector<int>({0, 1}));
    assert_int_equal(s.sides.size(), 1);
    assert_true(std::fabs(r.lane.back().offset) <= kSettleTol);
    assert_true(r.metrics.min_gap_m > 0.0);
  }
}

void test_highway_waits_for_the_faster_car_passes_the_truck_and_returns(void**) {
  for (const char* model : {"HLM-A", "HLM-B"}) {
    const RunResult r = run_lanes(ScenarioSet::kHighway, model, true);
    const LaneStory s = story_of(r);
    print_story("highway", model, r, s);
    check_left_then_back(r, s);
    // Left only once the faster car is ahead with its safe gap; back right past the truck with it.
    assert_true(r.samples[s.starts[0]].v2.x > r.samples[s.starts[0]].host.x);
    check_room(r, s.starts[0], -1, true, kCarLength);
    assert_true(r.samples[s.starts[1]].v3.x < r.samples[s.starts[1]].host.x);
    check_room(r, s.starts[1], 1, false, kTruckLength);
    // The speed limit of 30 m/s is the decision's too: the host is back at it after the pass.
    assert_true(std::fabs(r.samples.back().host.vx - kHighwaySpeed) < 0.3);
  }
}

// On N lanes: every change moves one lane in its direction and ends there; TARGET_Y is always the
// centre of a lane of the road, the body (its corners with the yaw) stays between the road's
// edges; no contact, active throughout, within the supervisor's lateral acceleration.
void check_on_the_road(const RunResult& r, const LaneStory& s, const RoadSpec& road) {
  Road geometry;
  assert_string_equal(geometry.configure(road).c_str(), "");
  double outside = -1e9, target_off = 0.0;
  for (size_t i = 0; i < r.samples.size(); ++i) {
    const Sample& x = r.samples[i];
    const double reach = params::kVehicle.width / 2.0 + kCarLength / 2.0 * std::fabs(x.host.yaw);
    outside = std::max(
        {outside, x.host.y + reach - geometry.left_edge(), geometry.right_edge() - (x.host.y - reach)});
    if (!x.kappa_valid || x.host_mode != 1) continue;
    double nearest = 1e9;
    for (int k = 0; k < road.lane_count; ++k) {
      nearest = std::min(nearest, std::fabs(x.host_target_y - geometry.lane_centre(k)));
    }
    target_off = std::max(target_off, nearest);
  }
  std::printf(
      "  body beyond the road's edges by at most %.2f m (< 0: inside), TARGET_Y off a lane centre by %.3f "
      "m\n",
      outside, target_off);
  assert_true(outside < 0.0);
  assert_true(target_off <= 0.02);  // TARGET_Y's resolution
  assert_true(s.lane_min >= 0 && s.lane_max <= road.lane_count - 1);
  for (size_t k = 1; k < s.lanes.size(); ++k) assert_int_equal(std::abs(s.lanes[k] - s.lanes[k - 1]), 1);
  assert_int_equal(s.lanes.size(), s.starts.size() + 1);  // every change started ends in its lane
  for (size_t k = 0; k < s.starts.size(); ++k) assert_int_equal(s.lanes[k + 1] - s.lanes[k], -s.sides[k]);
  assert_true(std::fabs(r.lane.back().offset) <= kSettleTol);
  assert_true(r.metrics.min_gap_m > 0.0);
  assert_true(s.a_lat_max <= params::kSupervisor.a_lat_max);
  assert_int_equal(s.mode_max, 1);
}

void check_n_lanes(int lanes, double width) {
  for (const char* model : {"HLM-A", "HLM-B"}) {
    for (int case_no = 1; case_no <= 2; ++case_no) {
      ScenarioId id;
      id.set = ScenarioSet::kLanes;
      id.case_no = case_no;
      id.lanes = lanes;
      id.lane_width = width;
      const RoadSpec road = scenario_road(id);
      assert_int_equal(road.lane_count, lanes);
      assert_true(road.lane_width == width);
      const RunResult r = run_lanes(ScenarioSet::kLanes, model, true, case_no, lanes, width);
      const LaneStory s = story_of(r);
      char what[64];
      std::snprintf(what, sizeof what, "lanes case %d, %d x %.2f m", case_no, lanes, width);
      print_story(what, model, r, s);
      check_on_the_road(r, s, road);
      // The camera's count and width are the road's.
      assert_int_equal(r.lane.front().lane_count, lanes);
      assert_true(r.lane.front().lane_width == width);
      if (case_no == 1) {  // from the rightmost lane: left past the leader, then the keep-right return
        assert_true(s.lanes == std::vector<int>({0, 1, 0}));
        check_room(r, s.starts[1], 1, false, kCarLength, width);
      } else {  // from the leftmost lane: right (there is no left), one lane at a time
        assert_int_equal(s.lanes.front(), lanes - 1);
        assert_true(s.starts.size() >= 1);
        for (int side : s.sides) assert_int_equal(side, 1);
      }
    }
  }
}

// A scene with lanes of its own is named by them, and refuses lanes its vehicles cannot use.
void test_a_scene_of_its_own_lanes_is_named_and_checked(void**) {
  ScenarioId id;
  id.set = ScenarioSet::kLanes;
  id.case_no = 2;
  id.model = "HLM-B";
  assert_string_equal(run_name(id).c_str(), "lanes_case2_HLM-B");
  id.lanes = 6;
  id.lane_width = 3.75;
  assert_string_equal(run_name(id).c_str(), "lanes_case2_6x3.75_HLM-B");
  assert_string_equal(validate(id).c_str(), "");
  id.lanes = 1;
  assert_string_equal(validate(id).c_str(), "--lanes must be 2..8 for lanes");
  id.lanes = 9;
  assert_string_equal(validate(id).c_str(), "--lanes must be 2..8 for lanes");
  id.lanes = 0;
  id.lane_width = 2.4;
  assert_string_equal(validate(id).c_str(), "--lane-width must be in [2.5, 5] m (the lane info's check row)");
  id.set = ScenarioSet::kHighway;
  id.case_no = 1;
  id.lane_width = 0.0;
  id.lanes = 2;
  assert_string_equal(validate(id).c_str(), "--lanes must be 3..8 for highway");
}

void test_five_lanes_of_3_5_m_change_left_and_right(void**) {
  check_n_lanes(5, 3.5);
}

void test_eight_lanes_of_3_0_m_change_left_and_right(void**) {
  check_n_lanes(8, 3.0);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_three_lanes_change_left_then_keep_right),
      cmocka_unit_test(test_three_lanes_without_keep_right_stay_left),
      cmocka_unit_test(test_highway_waits_for_the_faster_car_passes_the_truck_and_returns),
      cmocka_unit_test(test_a_scene_of_its_own_lanes_is_named_and_checked),
      cmocka_unit_test(test_five_lanes_of_3_5_m_change_left_and_right),
      cmocka_unit_test(test_eight_lanes_of_3_0_m_change_left_and_right),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
