// The paper's experiments (docs/model.md, "Scenarios"; Sec. V): initial conditions of the constant-speed set
// (Table II, 9 cases) and the interaction set (Table V, 3 cases x Competitor-1/2/3), and the competitors' IDM
// drivers with their triggers.
#pragma once

#include <string>

#include "host_sim/loop/plant.hpp"
#include "host_sim/loop/road.hpp"

namespace hlad::sim {

// The paper's two sets, and the real roads (docs/model.md, "Road geometry"): the curve (case 1 at
// 16.67 m/s from inside the curve, case 2 at 25 m/s from the straight before it, each behind a
// slow leader in the right lane of a 250 m radius curve), three lanes (a change left past a slow
// leader at 16.67 m/s, then back right) and the highway (three lanes at 30 m/s, a slow truck ahead
// in the right lane, a faster car behind in the lane to its left), and N lanes (any count and
// width: case 1 a change left from the rightmost lane and back, case 2 changes right from the
// leftmost one, each behind a slow leader). The curve's cases 3 and 4 change from the inner
// (left) lane to the outer one on the arc, at 16.67 and 25 m/s.
enum class ScenarioSet { kConstantSpeed, kInteraction, kCurve, kThreeLane, kHighway, kLanes };

struct ScenarioId {
  ScenarioSet set = ScenarioSet::kConstantSpeed;
  int case_no = 1;     // 1..9 (constant-speed) or 1..3 (interaction)
  int competitor = 0;  // 1..3 in the interaction set, 0 in the constant-speed set
  std::string model = "HLM-A";
  // The real-road scenes' lanes (`--lanes`, `--lane-width`); 0: the scene's own. The paper's
  // sets keep their two lanes of [road].
  int lanes = 0;            // 1..8, at least the lanes the scene's vehicles use
  double lane_width = 0.0;  // m, within the lane info's check row (kSceneLaneWidthMin/Max)
};

const char* set_name(
    ScenarioSet s);  // "constant-speed" | "interaction" | "curve" | "three-lane" | "highway" | "lanes"
bool parse_set(const std::string& text, ScenarioSet* out);
int case_count(ScenarioSet s);  // 9 | 3 | 4 | 1 | 1 | 2
// "" when valid, else what is wrong (names the field).
std::string validate(const ScenarioId& id);
// The fewest lanes a scene's vehicles use (the curve 2, three-lane and highway 3, lanes 2).
int min_lanes(ScenarioSet s);
// A short file-system-safe name: cs_case5_HLM-B, ia_case3_c1_HLM-A (lanes_case1_5x3.5_HLM-A with
// lanes or a width of its own).
std::string run_name(const ScenarioId& id);

struct InitialConditions {
  VehicleState host;  // V1
  VehicleState v2;    // neighbour in the left lane
  VehicleState v3;    // slow leader in the right lane
};
InitialConditions initial_conditions(const ScenarioId& id);

inline constexpr double kRunDuration = 15.0;  // s | "Scenarios" [choice]
inline constexpr double kCurveDuration =
    30.0;  // s | choice: the curve entry, then a change on the arc and its settling
inline constexpr double kThreeLaneDuration = 30.0;  // s | choice: the change left, the pass, the return
inline constexpr double kHighwayDuration = 40.0;    // s | choice: the faster car passes, then the host
inline constexpr double kLanesDuration = 40.0;      // s | choice: case 2's changes right, one lane each
double run_duration(ScenarioSet s);                 // kRunDuration, or the scene's own above
// The scene's duration for its lanes: `lanes` from its leftmost lane needs a change per lane
// (kLanesPerChange each), at least kLanesDuration.
double run_duration(const ScenarioId& id);
inline constexpr double kLanesPerChange = 10.0;  // s | choice: a change (~6 s) and the pass after it

// Three lanes of [road]'s width (the real-road scenes): lane k's centre at right_lane_centre + k w.
inline constexpr int kThreeLanes = 3;
// The N-lane scene's own road: five lanes of 3.5 m (a motorway's), and the widths a scene takes:
// the lane info's check row (firmware/road/lanes.hpp), so the camera's lanes are the road's.
inline constexpr int kSceneLanes = 5;
inline constexpr double kSceneLaneWidth = 3.5;     // m | choice: the common motorway lane
inline constexpr double kSceneLaneWidthMin = 2.5;  // m | road::kLaneWidthMin
inline constexpr double kSceneLaneWidthMax = 5.0;  // m | road::kLaneWidthMax
inline constexpr double kHighwaySpeed = 30.0;      // m/s | issue: three lanes at 30 m/s
inline constexpr double kHighwayTruckV = 22.0;     // m/s | choice: 80 km/h, a lorry's limit
inline constexpr double kHighwayFastV = 34.0;      // m/s | choice: 122 km/h, faster than the host
inline constexpr double kTruckLength = 12.0;       // m | choice: a rigid lorry
// The real-road scenes with three lanes drive the keep-right rule ([decision] keep_right = 1):
// their ECU is the model's set with it on (the loopback ECU; a HIL ECU runs the file's set).
bool keeps_right(ScenarioSet s);  // three-lane, highway, lanes

// The curve scene's road: 100 m straight, a 60 m clothoid into a 250 m radius left arc of 1200 m,
// two lanes as [road]; the speed limit the case's speed (cases 1 and 3 16.67 m/s, 2 and 4 25 m/s).
inline constexpr double kCurveRadius = 250.0;             // m | issue: a 250 m radius curve
inline constexpr double kCurveArcStart = 160.0;           // m along the road
inline constexpr double kCurveSpeeds[2] = {16.67, 25.0};  // m/s | the paper's speed and 90 km/h
double curve_speed(int case_no);
// The scene's road: the paper's straight road for its sets (host_sim/loop/road.hpp); the lanes
// and width of the id when it has its own.
RoadSpec scenario_road(const ScenarioId& id);

// IDM driver (Treiber) of a competitor (docs/model.md, "Scenarios" [choice]).
enum class TriggerKind {
  kAcrossLaneLine,  // host centre across the lane line (Competitor-1, assertive)
  kIntoLaneChange,  // host 0.5 m into its lane change (Competitor-2)
  kLateralSpeed,    // host lateral speed above 0.2 m/s towards the competitor's lane (C-3, cautious)
};

struct IdmParams {
  double v0 = params::kRoad.v_max;  // m/s | "Scenarios": desired speed = the speed limit
  double T = 1.2;                   // s, time headway
  double a = 1.8;                   // m/s^2, maximum acceleration
  double b = 2.0;                   // m/s^2, comfortable deceleration
  double s0 = 2.0;                  // m, standstill gap
  double delta = 4.0;               // -, acceleration exponent (Treiber's standard value)
  TriggerKind trigger = TriggerKind::kIntoLaneChange;
};
IdmParams competitor_params(int competitor);  // 1..3

inline constexpr double kIdmMaxDecel = 9.0;      // m/s^2 | choice: the plant's tyre limit
inline constexpr double kIdmMinGap = 0.1;        // m | choice: keeps s*/s finite at contact
inline constexpr double kTriggerIntoLane = 0.5;  // m | "Scenarios" (Competitor-2)
inline constexpr double kTriggerLatSpeed = 0.2;  // m/s | "Scenarios" (Competitor-3)

// IDM acceleration; gap <= 0 or no leader: pass has_leader = false for the free-road term only.
double idm_accel(const IdmParams& p, double v, bool has_leader, double gap, double v_leader);

// A competitor: IDM on the free road until its trigger fires (latched), then it takes the host as
// its leader whenever the host is ahead of it. The lane line and the host's start lane are the
// road's (docs/model.md, "Frame, units and road"); the competitor is in the left lane.
class Competitor {
 public:
  explicit Competitor(const IdmParams& p) : p_(p) {}
  // Host state, its lateral speed (m/s) and geometry; own state. Returns a_x for this step.
  double update(const VehicleState& host, double host_lat_speed, double host_length, const VehicleState& self,
                double self_length);
  bool triggered() const { return triggered_; }
  double trigger_time() const { return trigger_time_; }
  void set_time(double t) { t_ = t; }

 private:
  IdmParams p_;
  bool triggered_ = false;
  double trigger_time_ = -1.0;
  double t_ = 0.0;
};

}  // namespace hlad::sim
