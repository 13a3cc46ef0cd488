// The metrics of one traffic episode (docs/traffic.md, "Metrics") from its trace at the SUMO
// step: the same code for hlad's host and for SUMO's own drivers. Each threshold is data with
// its reason.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "host_sim/sumo/traffic_trace.hpp"

namespace hlad::sim {

inline constexpr double kTtcLow = 1.5;  // s | the study's "seconds with TTC < 1.5 s" column
inline constexpr double kLcMotionSpeed =
    0.1;  // m/s | lateral motion: |dY| per step over the step at least this (lane keeping drifts slower, a
          // lane change moves ~1 m/s)
inline constexpr double kLcSettleBand = 0.25;  // m | settled: within this of the target lane's centre
inline constexpr double kAbortExcursion =
    0.5;  // m | a lane change begun: this far off the lane centre (Competitor-2's trigger)
inline constexpr double kFollowerWindow =
    3.0;  // s | the new follower watched until this long after the change ended
inline constexpr double kStuckSpeedShare = 0.8;  // - | "below 80 % of the speed limit"
inline constexpr double kStuckHeadway = 2.5;     // s | following: bumper gap <= 2.5 s x v + kStuckGap0
inline constexpr double kStuckGap0 = 10.0;       // m
inline constexpr double kRoomLeadHeadway =
    1.5;  // s | adjacent lane has room: lead gap >= 1.5 s x v_host + kRoomGap0
inline constexpr double kRoomLagHeadway = 1.0;  // s | and lag gap >= 1.0 s x v_lag + kRoomGap0
inline constexpr double kRoomGap0 = 5.0;        // m
inline constexpr double kRoomFaster = 1.0;  // m/s | and the adjacent leader faster than the host's by this

// One host lane change: a crossing of a lane line by the host's centre.
struct LaneChange {
  int from_lane = 0, to_lane = 0;
  double t_start = 0.0;         // s, the lateral motion that leads to the crossing began
  double t_cross = 0.0;         // s, the centre crossed the lane line (the first step in the target lane)
  std::optional<double> t_end;  // s, the motion stopped within kLcSettleBand of the target centre; none: not
                                // before the end or the next crossing
  std::string new_follower;     // the nearest vehicle behind in the target lane at the crossing, "" none
  std::optional<double>
      imposed_decel;  // m/s^2 >= 0, its strongest deceleration from t_start to t_end + window
  std::optional<double> duration() const {
    return t_end ? std::optional<double>(*t_end - t_start) : std::nullopt;
  }
};

struct TrafficMetrics {
  double duration_s = 0.0;
  int collisions = 0;                // contact episodes with any vehicle (SUMO's check or the rectangles)
  int sumo_collisions = 0;           // of which SUMO reported
  int rect_collisions = 0;           // of which the oriented rectangles overlapped
  int traffic_collisions = 0;        // SUMO collisions between other vehicles (step-vehicle pairs)
  double min_gap_m = 0.0;            // smallest rectangle distance to any vehicle within the watch range
  double min_gap_t = 0.0;            // s, when
  std::string min_gap_with;          // to whom
  std::optional<double> min_ttc_s;   // none: never closing on any vehicle in its path
  double min_ttc_t = 0.0;            // s, when
  std::string min_ttc_with;          // with whom
  bool min_ttc_host_behind = false;  // the host closing on it (else it closing on the host)
  double ttc_below_s = 0.0;          // s with TTC < kTtcLow
  int lc_started = 0, lc_completed = 0, lc_aborted = 0;
  std::optional<double> lc_duration_mean_s;
  double peak_ay_mps2 = 0.0, peak_jerk_mps3 = 0.0;  // |d2Y/dt2|, |d3Y/dt3| at the SUMO step
  double mean_speed_mps = 0.0;
  double stuck_s = 0.0;
  std::optional<double> max_imposed_decel_mps2;
  std::vector<LaneChange> lane_changes;
};

TrafficMetrics traffic_metrics(const TrafficTrace& trace);

// Time to collision of two vehicles sharing their lateral space (|dy| below the half-width
// sum), bumper gap over closing speed along X; none when not in each other's path or not closing;
// 0 when they overlap.
std::optional<double> time_to_collision(const TrafficVehicle& a, const TrafficVehicle& b);

}  // namespace hlad::sim
