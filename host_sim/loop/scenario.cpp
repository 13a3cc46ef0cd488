// Scenario tables (docs/model.md, "Scenarios") and the competitors' IDM drivers.
#include "host_sim/loop/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "firmware/road/lanes.hpp"

namespace hlad::sim {
namespace {

// The common initial conditions of both sets.
constexpr double kHostX = -100.0, kHostV = 12.0;  // V1 at (-100, -3), 12 m/s
constexpr double kV3X = -65.0, kV3V = 5.0;        // V3 at (-65, -3), 5 m/s
// Table II: X_V2 in {-130,-120,-110} (outer) x v_V2 in {8,10,12} (inner).
constexpr double kCsV2X[3] = {-130.0, -120.0, -110.0};
constexpr double kCsV2V[3] = {8.0, 10.0, 12.0};
// Table V's cases: (X_V2, v_V2).
constexpr double kIaV2X[3] = {-125.0, -118.0, -110.0};
constexpr double kIaV2V[3] = {9.0, 10.5, 12.0};

static_assert(kSceneLaneWidthMin == road::kLaneWidthMin && kSceneLaneWidthMax == road::kLaneWidthMax,
              "a scene's lanes are the ones the lane info's check row accepts");

bool real_road(ScenarioSet s) {
  return s != ScenarioSet::kConstantSpeed && s != ScenarioSet::kInteraction;
}

}  // namespace

const char* set_name(ScenarioSet s) {
  switch (s) {
    case ScenarioSet::kConstantSpeed:
      return "constant-speed";
    case ScenarioSet::kInteraction:
      return "interaction";
    case ScenarioSet::kCurve:
      return "curve";
    case ScenarioSet::kThreeLane:
      return "three-lane";
    case ScenarioSet::kHighway:
      return "highway";
    case ScenarioSet::kLanes:
      break;
  }
  return "lanes";
}

double run_duration(ScenarioSet s) {
  switch (s) {
    case ScenarioSet::kCurve:
      return kCurveDuration;
    case ScenarioSet::kThreeLane:
      return kThreeLaneDuration;
    case ScenarioSet::kHighway:
      return kHighwayDuration;
    case ScenarioSet::kLanes:
      return kLanesDuration;
    default:
      return kRunDuration;
  }
}

double run_duration(const ScenarioId& id) {
  if (id.set != ScenarioSet::kLanes) return run_duration(id.set);
  return std::max(kLanesDuration, kLanesPerChange * (scenario_road(id).lane_count - 1));
}

bool keeps_right(ScenarioSet s) {
  return s == ScenarioSet::kThreeLane || s == ScenarioSet::kHighway || s == ScenarioSet::kLanes;
}

int min_lanes(ScenarioSet s) {
  return s == ScenarioSet::kThreeLane || s == ScenarioSet::kHighway ? kThreeLanes : 2;
}

double curve_speed(int case_no) {
  return kCurveSpeeds[case_no % 2 == 0 ? 1 : 0];
}

RoadSpec scenario_road(const ScenarioId& id) {
  RoadSpec r = paper_road();
  if (!real_road(id.set)) return r;
  if (id.set == ScenarioSet::kCurve) {
    const double k = 1.0 / kCurveRadius;
    r.segments = {RoadSegment{100.0, 0.0, 0.0}, RoadSegment{kCurveArcStart - 100.0, 0.0, k},
                  RoadSegment{1200.0, k, k}};
    r.speed_limit = curve_speed(id.case_no);
  } else if (id.set == ScenarioSet::kLanes) {  // straight
    r.lane_count = kSceneLanes;
    r.lane_width = kSceneLaneWidth;
  } else {  // straight, three lanes
    r.lane_count = kThreeLanes;
    r.speed_limit = id.set == ScenarioSet::kHighway ? kHighwaySpeed : params::kRoad.v_max;
  }
  if (id.lanes != 0) r.lane_count = id.lanes;
  if (id.lane_width != 0.0) r.lane_width = id.lane_width;
  return r;
}

bool parse_set(const std::string& text, ScenarioSet* out) {
  if (text == "constant-speed") {
    *out = ScenarioSet::kConstantSpeed;
    return true;
  }
  if (text == "interaction") {
    *out = ScenarioSet::kInteraction;
    return true;
  }
  if (text == "curve") {
    *out = ScenarioSet::kCurve;
    return true;
  }
  if (text == "three-lane") {
    *out = ScenarioSet::kThreeLane;
    return true;
  }
  if (text == "highway") {
    *out = ScenarioSet::kHighway;
    return true;
  }
  if (text == "lanes") {
    *out = ScenarioSet::kLanes;
    return true;
  }
  return false;
}

int case_count(ScenarioSet s) {
  return s == ScenarioSet::kConstantSpeed ? 9
         : s == ScenarioSet::kInteraction ? 3
         : s == ScenarioSet::kCurve       ? 4
         : s == ScenarioSet::kLanes       ? 2
                                          : 1;
}

std::string validate(const ScenarioId& id) {
  if (id.case_no < 1 || id.case_no > case_count(id.set)) {
    return "--case must be 1.." + std::to_string(case_count(id.set)) + " for " + set_name(id.set);
  }
  if (id.set == ScenarioSet::kInteraction && (id.competitor < 1 || id.competitor > 3)) {
    return "--competitor 1|2|3 is required for the interaction set";
  }
  if (id.set != ScenarioSet::kInteraction && id.competitor != 0) {
    return "--competitor applies to the interaction set only";
  }
  if (!real_road(id.set) && (id.lanes != 0 || id.lane_width != 0.0)) {
    return "--lanes and --lane-width apply to the real-road scenes only (the paper's road has two lanes of "
           "[road])";
  }
  if (id.lanes != 0 && (id.lanes < min_lanes(id.set) || id.lanes > road::kMaxLanes)) {
    return "--lanes must be " + std::to_string(min_lanes(id.set)) + ".." + std::to_string(road::kMaxLanes) +
           " for " + set_name(id.set);
  }
  if (id.lane_width != 0.0 && !(id.lane_width >= kSceneLaneWidthMin && id.lane_width <= kSceneLaneWidthMax)) {
    return "--lane-width must be in [2.5, 5] m (the lane info's check row)";
  }
  bool known = false;
  for (const auto* m : params::kModels) known = known || id.model == m->name;
  if (!known) return "--model must be HLM-A or HLM-B (got '" + id.model + "')";
  return "";
}

std::string run_name(const ScenarioId& id) {
  std::string n = id.set == ScenarioSet::kConstantSpeed ? "cs"
                  : id.set == ScenarioSet::kInteraction ? "ia"
                                                        : set_name(id.set);
  n += "_case" + std::to_string(id.case_no);
  if (id.set == ScenarioSet::kInteraction) n += "_c" + std::to_string(id.competitor);
  if (id.lanes != 0 || id.lane_width != 0.0) {
    const RoadSpec r = scenario_road(id);
    char lanes[32];
    std::snprintf(lanes, sizeof lanes, "_%dx%g", r.lane_count, r.lane_width);
    n += lanes;
  }
  return n + "_" + id.model;
}

InitialConditions initial_conditions(const ScenarioId& id) {
  InitialConditions ic;
  const RoadSpec road = scenario_road(id);
  const auto centre = [&road](int lane) { return road.right_lane_centre + lane * road.lane_width; };
  const double right = centre(0), left = centre(1);
  ic.host = VehicleState{kHostV, 0.0, kHostX, right};
  ic.v3 = VehicleState{kV3V, 0.0, kV3X, right};
  const int i = id.case_no - 1;
  if (id.set == ScenarioSet::kThreeLane) {
    // The host in the right lane at the speed limit, a slow leader 55.5 m ahead (bumper gap) holds
    // it back; the middle lane free; a car in the left lane behind, slower than the host.
    ic.host = VehicleState{params::kRoad.v_max, 0.0, 0.0, right};
    ic.v3 = VehicleState{10.0, 0.0, 60.0, right};
    ic.v2 = VehicleState{14.0, 0.0, -20.0, centre(2)};
    return ic;
  }
  if (id.set == ScenarioSet::kLanes) {
    // Case 1 in the rightmost lane, case 2 in the leftmost, each at the speed limit behind a slow
    // leader 55.5 m ahead (bumper gap); in the one lane next to it a slower car 20 m behind, which
    // the change must leave its safe gap.
    const int own = i == 0 ? 0 : road.lane_count - 1, next = i == 0 ? 1 : road.lane_count - 2;
    ic.host = VehicleState{params::kRoad.v_max, 0.0, 0.0, centre(own)};
    ic.v3 = VehicleState{10.0, 0.0, 60.0, centre(own)};
    ic.v2 = VehicleState{14.0, 0.0, -20.0, centre(next)};
    return ic;
  }
  if (id.set == ScenarioSet::kHighway) {
    // The host in the right lane at 30 m/s, a truck 100 m ahead at 22 m/s; in the middle lane a
    // faster car 30 m behind at 34 m/s: the host waits for it to pass before it changes left.
    ic.host = VehicleState{kHighwaySpeed, 0.0, 0.0, right};
    ic.v3 = VehicleState{kHighwayTruckV, 0.0, 100.0, right};
    ic.v2 = VehicleState{kHighwayFastV, 0.0, -30.0, left};
    return ic;
  }
  if (id.set == ScenarioSet::kCurve) {
    // Road frame: the host at the road's start; the leader slow enough to be a reason to change
    // (docs/model.md, "Decision rules") and placed so the change starts on the arc; V2 far behind.
    // Case 1 starts on the arc (the change at 16.67 m/s inside the curve), case 2 on the straight
    // (the entry at 25 m/s, lane keeping on the arc, then the change): its leader holds the host
    // back from (25 - 12) 8 + 12 * 4 = 152 m of bumper gap at the case's limit, reached about 4 s
    // after the host is 3 s into the arc. Cases 3 and 4 are 1 and 2 from the inner (left) lane:
    // the change goes right, towards the outside of the curve, V2 far behind in the outer lane.
    const bool fast = id.case_no % 2 == 0;
    const double v = curve_speed(id.case_no);
    const double own = id.case_no <= 2 ? right : left, other = id.case_no <= 2 ? left : right;
    ic.host = VehicleState{v, 0.0, fast ? 0.0 : 200.0, own};
    ic.v3 = fast ? VehicleState{12.0, 0.0, 330.0, own} : VehicleState{8.0, 0.0, 320.0, own};
    ic.v2 = VehicleState{v, 0.0, -400.0, other};
    return ic;
  }
  if (id.set == ScenarioSet::kConstantSpeed) {
    ic.v2 = VehicleState{kCsV2V[i % 3], 0.0, kCsV2X[i / 3], left};
  } else {
    ic.v2 = VehicleState{kIaV2V[i], 0.0, kIaV2X[i], left};
  }
  return ic;
}

IdmParams competitor_params(int competitor) {
  IdmParams p;
  switch (competitor) {
    case 1:  // assertive
      p.T = 0.8, p.a = 2.5, p.b = 2.0, p.s0 = 2.0, p.trigger = TriggerKind::kAcrossLaneLine;
      break;
    case 2:
      p.T = 1.2, p.a = 1.8, p.b = 2.0, p.s0 = 2.0, p.trigger = TriggerKind::kIntoLaneChange;
      break;
    default:  // 3, cautious
      p.T = 1.8, p.a = 1.2, p.b = 1.5, p.s0 = 2.5, p.trigger = TriggerKind::kLateralSpeed;
      break;
  }
  return p;
}

double idm_accel(const IdmParams& p, double v, bool has_leader, double gap, double v_leader) {
  double acc = p.a * (1.0 - std::pow(std::max(v, 0.0) / p.v0, p.delta));
  if (has_leader) {
    const double s_star = p.s0 + std::max(0.0, v * p.T + v * (v - v_leader) / (2.0 * std::sqrt(p.a * p.b)));
    const double s = std::max(gap, kIdmMinGap);
    acc -= p.a * (s_star / s) * (s_star / s);
  }
  return std::clamp(acc, -kIdmMaxDecel, p.a);
}

double Competitor::update(const VehicleState& host, double host_lat_speed, double host_length,
                          const VehicleState& self, double self_length) {
  if (!triggered_) {
    const double line = params::kRoad.lane_line;
    const double start = params::kRoad.right_lane_centre;
    bool fire = false;
    switch (p_.trigger) {
      case TriggerKind::kAcrossLaneLine:
        fire = host.y > line;
        break;
      case TriggerKind::kIntoLaneChange:
        fire = host.y > start + kTriggerIntoLane;
        break;
      case TriggerKind::kLateralSpeed:
        fire = host_lat_speed > kTriggerLatSpeed;
        break;
    }
    if (fire) {
      triggered_ = true;
      trigger_time_ = t_;
    }
  }
  const double gap = (host.x - self.x) - 0.5 * (host_length + self_length);
  const bool host_ahead = triggered_ && host.x > self.x;
  return idm_accel(p_, self.vx, host_ahead, gap, host.vx);
}

}  // namespace hlad::sim
