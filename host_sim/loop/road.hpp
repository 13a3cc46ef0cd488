// The simulated road (docs/model.md, "Road geometry"): a reference line made of straight, arc and
// clothoid segments laid end to end from a start pose, N lanes of one width to its left, a speed
// limit. The plant integrates in the ground frame X/Y; the sensors ask the road for the
// road-frame quantities a lane camera reports: the offset from the lane centre, the heading
// relative to the lane, the curvature and its rate, the lane index (0 = rightmost) and count.
// Before its start and past its end the reference line goes on straight along its end tangents.
#pragma once

#include <string>
#include <vector>

#include "hlad/params.hpp"
#include "host_sim/loop/plant.hpp"

namespace hlad::sim {

// One piece of the reference line: curvature linear in the arc length from kappa_start to
// kappa_end (equal and 0: a straight, equal: an arc, different: a clothoid). Curvature > 0 turns left.
struct RoadSegment {
  double length = 0.0;       // m, > 0
  double kappa_start = 0.0;  // 1/m
  double kappa_end = 0.0;    // 1/m
};

struct RoadSpec {
  std::vector<RoadSegment> segments;
  double x0 = 0.0, y0 = 0.0, heading0 = 0.0;     // m, m, rad: the reference line's start pose
  int lane_count = 2;                            // 1..8
  double lane_width = params::kRoad.lane_width;  // m
  double right_lane_centre =
      params::kRoad.right_lane_centre;       // m, lateral offset of lane 0's centre (left +)
  double speed_limit = params::kRoad.v_max;  // m/s
};

// The paper's road: straight, two lanes, the [road] section's centres (the reference line is the X axis).
RoadSpec paper_road();

// Where a point lies relative to the road, and what the lane there looks like.
struct RoadFrame {
  double s = 0.0;        // m, arc length of the foot point on the reference line
  double d = 0.0;        // m, lateral offset from the reference line, left +
  double heading = 0.0;  // rad, the reference line's heading at s
  double kappa = 0.0;    // 1/m, its curvature at s
  double dkappa = 0.0;   // 1/m^2, its curvature rate at s
  int lane =
      -1;  // the lane whose band holds d (a boundary belongs to the lane on its left), -1 off the lanes
};

// The host's lane as a lane camera reports it: lane = the one its CG is in (the nearest lane when off the
// lanes).
struct LaneView {
  int lane = 0;
  int lane_count = 0;
  double lane_width = 0.0;   // m
  double offset = 0.0;       // m, the CG's lateral offset from the lane centre, left +  (c0)
  double heading = 0.0;      // rad, the car's yaw relative to the lane, left +           (c1)
  double kappa = 0.0;        // 1/m, the lane's curvature at the CG                        (c2)
  double dkappa = 0.0;       // 1/m^2, its rate along the lane                             (c3)
  double speed_limit = 0.0;  // m/s
  double lane_centre = 0.0;  // m, the lane centre's offset from the reference line (the pose's frame)
};

class Road {
 public:
  Road() { configure(paper_road()); }
  // "" when the spec is sound, else what is wrong; an unsound spec leaves the road as before.
  std::string configure(const RoadSpec& spec);
  const RoadSpec& spec() const { return spec_; }
  double length() const { return length_; }

  // The reference line's pose and curvature at arc length s (straight beyond its ends).
  void pose_at(double s, double* x, double* y, double* heading, double* kappa, double* dkappa) const;
  // The ground point at (s, d) and the lane centre's lateral offset.
  void to_ground(double s, double d, double* x, double* y) const;
  double lane_centre(int lane) const { return spec_.right_lane_centre + lane * spec_.lane_width; }
  // The road's edges (lateral offsets): half a lane beyond the outer lanes' centres, so they follow
  // the lane count and width.
  double right_edge() const { return spec_.right_lane_centre - 0.5 * spec_.lane_width; }
  double left_edge() const { return right_edge() + spec_.lane_count * spec_.lane_width; }

  // The road frame of ground point (x, y): the nearest foot point on the reference line.
  RoadFrame project(double x, double y) const;
  // The host's lane at CG (x, y) with yaw.
  LaneView view(double x, double y, double yaw) const;
  // A ground-frame state in the road frame: x = s, y = d, yaw relative to the reference line; and
  // a ground velocity (dx, dy) and yaw rate r as ds/dt-free rates: dd/dt and r - kappa ds/dt.
  VehicleState to_road(const VehicleState& g) const;
  void road_rates(const VehicleState& g, double dx, double dy, double r, double* dd, double* dyaw) const;

 private:
  struct Node {  // the reference line at the start of a segment
    double s, x, y, heading;
  };
  int segment_of(double s) const;
  RoadSpec spec_ = paper_road();
  std::vector<Node> nodes_{Node{0.0, 0.0, 0.0, 0.0}};
  double length_ = 0.0;
  std::vector<double> sample_x_, sample_y_;  // the line every kSampleStep, for the coarse search
};

inline constexpr double kRoadSampleStep = 2.0;  // m | choice: coarse search grid, << the smallest radius

}  // namespace hlad::sim
