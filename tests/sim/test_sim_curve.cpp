// The curved road in closed loop (docs/model.md, "Road geometry"): lane keeping through the entry
// of a 250 m radius curve at 25 m/s, and a lane change inside it at 16.67 and 25 m/s, both models:
// towards the inside of the curve (cases 1, 2: from the right lane of a left curve) and towards
// its outside (cases 3, 4: from the left lane to the right one), where a change must not carry the
// car beyond the outer lane.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "host_sim/loop/ecu_link.hpp"
#include "host_sim/loop/simulation.hpp"
#include "tests/cmocka_cxx.hpp"

using namespace hlad;
using namespace hlad::sim;

namespace {

constexpr double kKeepTol = 0.2;          // m | the acceptance bound after the entry transient
constexpr double kEntryTransientS = 3.0;  // s after the arc's start: the transient's end
constexpr double kSettleTol = 0.1;        // m from the target lane's centre at the end
constexpr double kOvershootTol = 0.2;     // m past the target lane's centre: the lane-keeping bound

// The scene's road; mirrored: the same road curving right (every curvature negated).
RoadSpec curve_road(int case_no, bool mirrored) {
  ScenarioId id;
  id.set = ScenarioSet::kCurve;
  id.case_no = case_no;
  RoadSpec spec = scenario_road(id);
  for (RoadSegment& seg : spec.segments) {
    if (mirrored) seg = RoadSegment{seg.length, -seg.kappa_start, -seg.kappa_end};
  }
  return spec;
}

RunResult run_curve(int case_no, const char* model, const RoadSpec& road) {
  RunOptions opt;
  opt.id.set = ScenarioSet::kCurve;
  opt.id.case_no = case_no;
  opt.id.model = model;
  opt.duration_s = run_duration(ScenarioSet::kCurve);
  opt.road = &road;
  std::unique_ptr<EcuLink> link = make_embedded_link();
  RunResult r = run_scenario(opt, *link);
  assert_true(r.error.empty());
  assert_int_equal(r.samples.size(), r.lane.size());
  return r;
}

// mirrored: on the right curve cases 1 and 2 change towards its outside, 3 and 4 towards its inside.
void check_curve_case(int case_no, const char* model, bool mirrored = false) {
  const RoadSpec spec = curve_road(case_no, mirrored);
  const RunResult r = run_curve(case_no, model, spec);
  const double v_case = curve_speed(case_no);
  const int start_lane = case_no <= 2 ? 0 : 1, target_lane = 1 - start_lane;
  // The road's edges: the body's corners with the yaw never beyond them.
  Road road;
  assert_string_equal(road.configure(spec).c_str(), "");
  double outer_margin = 1e9, overshoot = 0.0;
  double keep_max = 0.0, entry_max = 0.0, a_lat_max = 0.0, t_arc = -1.0, t_change = -1.0;
  int keep_samples = 0;  // lane keeping on the arc after the entry transient
  for (size_t i = 0; i < r.samples.size(); ++i) {
    const Sample& s = r.samples[i];
    const LaneView& l = r.lane[i];
    a_lat_max = std::max(a_lat_max,
                         std::fabs(s.host.vx * s.host_yaw_rate));  // the body's: the curve's share included
    if (t_arc < 0.0 && s.host.x >= kCurveArcStart) t_arc = s.t;
    if (t_change < 0.0 && s.host_decision != 0) t_change = s.t;
    const double reach = params::kVehicle.width / 2.0 + params::kVehicle.length / 2.0 * std::fabs(s.host.yaw);
    outer_margin =
        std::min({outer_margin, s.host.y - reach - road.right_edge(), road.left_edge() - s.host.y - reach});
    if (t_change >= 0.0 && l.lane == target_lane) {  // past the target lane's centre, away from the start
      overshoot =
          std::max(overshoot, (target_lane - start_lane) * (s.host.y - road.lane_centre(target_lane)));
    }
    if (t_change >= 0.0 || l.lane != start_lane) continue;
    if (t_arc >= 0.0 && s.t >= t_arc + kEntryTransientS) {
      keep_max = std::max(keep_max, std::fabs(l.offset));
      ++keep_samples;
    } else if (s.host.x >= 100.0) {
      entry_max = std::max(entry_max, std::fabs(l.offset));
    }
  }
  const LaneView& end = r.lane.back();
  std::printf(
      "curve case %d%s %s (%.2f m/s): entry peak %.3f m, keeping after it %.3f m (%.2f s), change at %.2f s "
      "(s = %.1f m), end lane %d offset %.3f m, overshoot %.3f m, edge margin %.2f m, peak |a_lat| "
      "%.2f m/s^2, vx avg %.2f m/s\n",
      case_no, mirrored ? " (right curve)" : "", model, v_case, entry_max, keep_max, keep_samples / 100.0,
      t_change, t_change >= 0 ? r.samples[static_cast<size_t>(t_change * 100 + 0.5)].host.x : -1.0, end.lane,
      end.offset, overshoot, outer_margin, a_lat_max, r.metrics.vx_avg_mps);
  assert_true(keep_max <= kKeepTol);
  // Cases 2 and 4 enter the arc in lane keeping: the bound is measured over at least 2 s of it.
  if (case_no % 2 == 0) assert_true(keep_samples >= 200);
  assert_true(t_change >= 0.0);
  assert_true(r.samples[static_cast<size_t>(t_change * 100 + 0.5)].host.x >
              kCurveArcStart);  // inside the curve
  assert_int_equal(end.lane, target_lane);
  assert_true(std::fabs(end.offset) <= kSettleTol);
  assert_true(outer_margin > 0.0);  // the car stays on the road
  assert_true(overshoot <= kOvershootTol);
  assert_true(a_lat_max <= params::kSupervisor.a_lat_max);
  assert_true(r.metrics.min_gap_m > 0.0);
}

void test_curve_at_16_67_m_s_changes_inside_the_curve(void**) {
  check_curve_case(1, "HLM-A");
  check_curve_case(1, "HLM-B");
}

void test_curve_at_25_m_s_keeps_the_lane_and_changes_inside_the_curve(void**) {
  check_curve_case(2, "HLM-A");
  check_curve_case(2, "HLM-B");
}

void test_curve_at_16_67_m_s_changes_towards_the_outside(void**) {
  check_curve_case(3, "HLM-A");
  check_curve_case(3, "HLM-B");
}

void test_curve_at_25_m_s_changes_towards_the_outside(void**) {
  check_curve_case(4, "HLM-A");
  check_curve_case(4, "HLM-B");
}

void test_a_right_curve_changes_towards_its_outside_and_inside(void**) {
  for (int case_no = 1; case_no <= 4; ++case_no) {
    check_curve_case(case_no, "HLM-A", true);
    check_curve_case(case_no, "HLM-B", true);
  }
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_curve_at_16_67_m_s_changes_inside_the_curve),
      cmocka_unit_test(test_curve_at_25_m_s_keeps_the_lane_and_changes_inside_the_curve),
      cmocka_unit_test(test_curve_at_16_67_m_s_changes_towards_the_outside),
      cmocka_unit_test(test_curve_at_25_m_s_changes_towards_the_outside),
      cmocka_unit_test(test_a_right_curve_changes_towards_its_outside_and_inside),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
