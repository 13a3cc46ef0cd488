// Metrics of a run (docs/model.md, "Metrics"; paper Sec. V, Tables III and V, Eq. 40-41) on the host's
// trajectory sampled at 100 Hz, t = 0 at scenario start.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "host_sim/loop/plant.hpp"

namespace hlad::sim {

// One row of trajectory.csv (the fixed leading columns of host_sim/README.md, then extras).
struct Sample {
  double t = 0.0;
  VehicleState host;
  double host_delta_f = 0.0;  // rad, road-wheel angle acting on the host (actuator output)
  double host_ax_cmd = 0.0;   // m/s^2, the ECU's ACCEL_REQ (0 while inactive)
  double host_kappa = 0.0;    // -, the ECU's KAPPA_EGO (its filtered own aggressiveness)
  int host_mode = 0;          // ECU_Status MODE: 0 init, 1 active, 2 degraded, 3 fault
  int host_decision = 0;      // ECU_Status DECISION: -1 left, 0 keep, +1 right
  VehicleState v2, v3;
  // Extras (after the fixed columns).
  double host_ax = 0.0;         // m/s^2, powertrain output acting on the host
  double host_delta_cmd = 0.0;  // rad, the ECU's STEER_ANGLE_REQ
  double host_yaw_rate = 0.0;   // rad/s
  int host_lc_state = 0;        // ECU_Status LC_STATE: 0 keep, 1 changing, 2 aborting
  double host_target_y = 0.0;   // m, ECU_Status TARGET_Y
  bool kappa_valid = false;     // a status frame has been received
  double v2_ax = 0.0;           // m/s^2
  int v2_triggered = 0;         // the competitor's trigger has fired (interaction set)
  bool host_hazard = false;     // ECU_Status HAZARD_REQ (a minimal-risk manoeuvre runs)
};

// The metrics' windows and thresholds (docs/model.md, "Metrics").
inline constexpr double kSyWindow = 2.0;     // s | SY = mean Y over the last 2 s
inline constexpr double kLctBand = 0.1;      // m | LCT band around SY
inline constexpr double kLcssEps = 0.5;      // m | LCSS match threshold
inline constexpr double kLcssRateHz = 10.0;  // Hz | LCSS resampling

// Who hit whom at the first contact with a vehicle (docs/model.md, "Metrics"): another vehicle
// into the host's rear (its centre behind the host's rear bumper and closing on the host), or
// else the host's front or side into it (every other contact counts against the host).
enum class CollisionClass : uint8_t { kNone = 0, kHostFrontSide, kRearIntoHost };
const char* collision_class_name(CollisionClass c);  // "none", "host front/side", "rear into host"
struct Collision {
  CollisionClass cls = CollisionClass::kNone;
  double t = 0.0;        // s, the first contact
  int other = 0;         // 2 = V2, 3 = V3
  double host_vx = 0.0;  // m/s, at the contact
  double other_vx = 0.0;
  double host_ax = 0.0;      // m/s^2, the host's deceleration acting then (powertrain output)
  double host_ax_cmd = 0.0;  // m/s^2, what the ECU commanded then
  int host_mode = 0;         // ECU_Status MODE then
};
struct Rect;
CollisionClass classify_contact(const Rect& host, double host_vx, const Rect& other, double other_vx);

struct Metrics {
  std::optional<double> ttl_s;  // first crossing of the lane line (linear interpolation)
  std::optional<double> lct_s;  // first time after which |Y - SY| <= 0.1 m to the end
  std::optional<double> sy_m;   // mean Y over the last 2 s
  double vx_max_mps = 0.0;
  double vx_avg_mps = 0.0;
  double kappa_avg = 0.0;                // mean over the samples with a received status frame
  double min_gap_m = 0.0;                // smallest distance host rectangle - any other rectangle (0: touch)
  std::vector<Collision> collisions;     // the first contact with each vehicle, in time order
  bool yielded = false;                  // host crossed behind V2, or never crossed
  std::vector<double> decision_times_s;  // t of every change of host_decision
  double duration_s = 0.0;
};

// Metrics of a host trajectory; "--" (nullopt) for TTL/LCT/SY when the host never crossed.
Metrics compute_metrics(const std::vector<Sample>& samples);

// TTL alone on (t, y): first crossing of y = line in either direction, linearly interpolated.
std::optional<double> time_to_line(const std::vector<double>& t, const std::vector<double>& y, double line);
// SY and LCT on (t, y).
double steady_y(const std::vector<double>& t, const std::vector<double>& y, double window);
std::optional<double> lane_change_time(const std::vector<double>& t, const std::vector<double>& y, double sy,
                                       double band);

// Oriented rectangles (centre, yaw, length along the heading, width): the Euclidean distance
// between them, 0 when they touch or overlap.
struct Rect {
  double x, y, yaw, length, width;
};
double rect_distance(const Rect& a, const Rect& b);

// LCSS of two point sequences (Eq. 40) and TS (Eq. 41), Euclidean distance, threshold eps.
struct Point {
  double x, y;
};
int lcss(const std::vector<Point>& a, const std::vector<Point>& b, double eps);
double trajectory_similarity(const std::vector<Point>& a, const std::vector<Point>& b, double eps);
// Resample (t, x, y) at rate_hz from t[0] by linear interpolation (points up to t.back()).
std::vector<Point> resample(const std::vector<double>& t, const std::vector<double>& x,
                            const std::vector<double>& y, double rate_hz);

}  // namespace hlad::sim
