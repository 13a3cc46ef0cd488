// The simulated road (host_sim/loop/road.hpp): closed forms for straights and arcs, Gauss-Legendre
// quadrature for clothoids, Newton's method for the foot point.
#include "host_sim/loop/road.hpp"

#include <algorithm>
#include <cmath>

namespace hlad::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kClothoidPiece =
    5.0;                          // m | choice: quadrature piece, 5-point Gauss is exact to ~1e-13 there
constexpr int kNewtonSteps = 30;  // bounded: the foot point converges in a few steps

double wrap_pi(double a) {
  return std::remainder(a, 2.0 * kPi);
}

// Position change along a clothoid piece from heading h with curvature k0 + c u over length u
// (5-point Gauss-Legendre on each kClothoidPiece).
void clothoid_delta(double h, double k0, double c, double u, double* dx, double* dy) {
  static const double kNodes[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                   0.9061798459386640};
  static const double kWeights[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                     0.4786286704993665, 0.2369268850561891};
  const int pieces = std::max(1, static_cast<int>(std::ceil(std::fabs(u) / kClothoidPiece)));
  const double step = u / pieces;
  double sx = 0.0, sy = 0.0;
  for (int p = 0; p < pieces; ++p) {
    const double mid = (p + 0.5) * step;
    for (int i = 0; i < 5; ++i) {
      const double t = mid + 0.5 * step * kNodes[i];
      const double th = h + k0 * t + 0.5 * c * t * t;
      sx += kWeights[i] * std::cos(th);
      sy += kWeights[i] * std::sin(th);
    }
  }
  *dx = 0.5 * step * sx;
  *dy = 0.5 * step * sy;
}

// Pose u metres into a segment that starts at (x, y, h).
void advance(const RoadSegment& seg, double x, double y, double h, double u, double* ox, double* oy,
             double* oh) {
  const double k0 = seg.kappa_start;
  const double c = (seg.kappa_end - seg.kappa_start) / seg.length;
  *oh = h + k0 * u + 0.5 * c * u * u;
  if (c != 0.0) {
    double dx = 0.0, dy = 0.0;
    clothoid_delta(h, k0, c, u, &dx, &dy);
    *ox = x + dx;
    *oy = y + dy;
  } else if (k0 != 0.0) {
    *ox = x + (std::sin(*oh) - std::sin(h)) / k0;
    *oy = y - (std::cos(*oh) - std::cos(h)) / k0;
  } else {
    *ox = x + u * std::cos(h);
    *oy = y + u * std::sin(h);
  }
}

}  // namespace

RoadSpec paper_road() {
  RoadSpec r;
  r.segments = {RoadSegment{1000.0, 0.0, 0.0}};  // straight; the line goes on beyond its end
  r.lane_count = 2;
  return r;
}

std::string Road::configure(const RoadSpec& spec) {
  if (spec.lane_count < 1 || spec.lane_count > 8) return "lane count outside 1..8";
  if (!(spec.lane_width >= 2.0 && spec.lane_width <= 6.0)) return "lane width outside [2, 6] m";
  if (!(spec.speed_limit > 0.0 && spec.speed_limit <= params::kVehicle.v_phys_max)) {
    return "speed limit outside (0, v_phys_max]";
  }
  if (!std::isfinite(spec.x0) || !std::isfinite(spec.y0) || !std::isfinite(spec.heading0) ||
      !std::isfinite(spec.right_lane_centre)) {
    return "a start value is not finite";
  }
  if (spec.segments.empty()) return "a road needs at least one segment";
  for (const RoadSegment& s : spec.segments) {
    if (!(s.length > 0.0 && s.length <= 1e5)) return "a segment length outside (0, 100 km]";
    if (!(std::fabs(s.kappa_start) <= 0.2 && std::fabs(s.kappa_end) <= 0.2)) {
      return "a curvature beyond 0.2 1/m (a 5 m radius)";
    }
  }
  spec_ = spec;
  nodes_.clear();
  double x = spec.x0, y = spec.y0, h = spec.heading0, s = 0.0;
  for (const RoadSegment& seg : spec.segments) {
    nodes_.push_back(Node{s, x, y, h});
    advance(seg, x, y, h, seg.length, &x, &y, &h);
    s += seg.length;
  }
  nodes_.push_back(Node{s, x, y, h});  // the end: the straight continuation starts here
  length_ = s;
  sample_x_.clear();
  sample_y_.clear();
  for (double t = 0.0; t <= length_; t += kRoadSampleStep) {
    double px = 0.0, py = 0.0, ph = 0.0, k = 0.0, dk = 0.0;
    pose_at(t, &px, &py, &ph, &k, &dk);
    sample_x_.push_back(px);
    sample_y_.push_back(py);
  }
  return "";
}

int Road::segment_of(double s) const {
  const int n = static_cast<int>(spec_.segments.size());
  if (s < 0.0) return -1;
  if (s > length_) return n;  // the end point is the last segment's
  int i = static_cast<int>(std::upper_bound(nodes_.begin(), nodes_.end(), s,
                                            [](double v, const Node& nd) { return v < nd.s; }) -
                           nodes_.begin()) -
          1;
  return std::clamp(i, 0, n - 1);
}

void Road::pose_at(double s, double* x, double* y, double* heading, double* kappa, double* dkappa) const {
  const int i = segment_of(s);
  const int n = static_cast<int>(spec_.segments.size());
  if (i < 0 || i >= n) {  // the straight continuations
    const Node& nd = i < 0 ? nodes_.front() : nodes_.back();
    const double u = s - nd.s;
    *x = nd.x + u * std::cos(nd.heading);
    *y = nd.y + u * std::sin(nd.heading);
    *heading = nd.heading;
    *kappa = 0.0;
    *dkappa = 0.0;
    return;
  }
  const RoadSegment& seg = spec_.segments[static_cast<size_t>(i)];
  const Node& nd = nodes_[static_cast<size_t>(i)];
  const double u = s - nd.s;
  advance(seg, nd.x, nd.y, nd.heading, u, x, y, heading);
  const double c = (seg.kappa_end - seg.kappa_start) / seg.length;
  *kappa = seg.kappa_start + c * u;
  *dkappa = c;
}

void Road::to_ground(double s, double d, double* x, double* y) const {
  double rx = 0.0, ry = 0.0, h = 0.0, k = 0.0, dk = 0.0;
  pose_at(s, &rx, &ry, &h, &k, &dk);
  *x = rx - d * std::sin(h);
  *y = ry + d * std::cos(h);
}

RoadFrame Road::project(double x, double y) const {
  // Coarse: the nearest sample; fine: Newton on f(s) = (P - C(s)) . T(s) = 0, f' = -1 + kappa (P - C) . N.
  size_t best = 0;
  double best_d2 = INFINITY;
  for (size_t i = 0; i < sample_x_.size(); ++i) {
    const double dx = x - sample_x_[i], dy = y - sample_y_[i];
    const double d2 = dx * dx + dy * dy;
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  double s = static_cast<double>(best) * kRoadSampleStep;
  RoadFrame f;
  for (int it = 0; it < kNewtonSteps; ++it) {
    double rx = 0.0, ry = 0.0, h = 0.0, k = 0.0, dk = 0.0;
    pose_at(s, &rx, &ry, &h, &k, &dk);
    const double ex = x - rx, ey = y - ry;
    const double along = ex * std::cos(h) + ey * std::sin(h);
    const double across = -ex * std::sin(h) + ey * std::cos(h);
    f = RoadFrame{s, across, h, k, dk, -1};
    const double slope = 1.0 - k * across;                // -f'
    if (std::fabs(along) < 1e-10 || slope <= 0.0) break;  // converged, or at the centre of curvature
    s += along / slope;
  }
  // Lane k holds d in (b_k, b_k+1] with b_k = centre_k - w/2: a lane line counts in the lane on its right.
  const RoadSpec& r = spec_;
  if (f.d > right_edge() && f.d <= left_edge()) {
    int lane = 0;
    for (int k = 1; k < r.lane_count; ++k) {  // bounded by 8
      if (f.d > lane_centre(k) - 0.5 * r.lane_width) lane = k;
    }
    f.lane = lane;
  }
  return f;
}

VehicleState Road::to_road(const VehicleState& g) const {
  const RoadFrame f = project(g.x, g.y);
  return VehicleState{g.vx, g.yaw - f.heading, f.s, f.d};
}

void Road::road_rates(const VehicleState& g, double dx, double dy, double r, double* dd, double* dyaw) const {
  const RoadFrame f = project(g.x, g.y);
  const double c = std::cos(f.heading), s = std::sin(f.heading);
  *dd = -dx * s + dy * c;
  const double ds = (dx * c + dy * s) / (1.0 - f.kappa * f.d);  // the foot point's speed
  *dyaw = r - f.kappa * ds;
}

LaneView Road::view(double x, double y, double yaw) const {
  const RoadFrame f = project(x, y);
  LaneView v;
  v.lane_count = spec_.lane_count;
  v.lane_width = spec_.lane_width;
  v.speed_limit = spec_.speed_limit;
  if (f.lane >= 0) {
    v.lane = f.lane;
  } else {
    v.lane = f.d <= spec_.right_lane_centre ? 0 : spec_.lane_count - 1;
  }
  const double centre = lane_centre(v.lane);
  v.offset = f.d - centre;
  v.heading = wrap_pi(yaw - f.heading);
  // The lane centre's curvature: the reference line's, seen at the lateral offset of the lane.
  v.kappa = f.kappa / (1.0 - f.kappa * centre);
  v.dkappa = f.dkappa;
  v.lane_centre = centre;
  return v;
}

}  // namespace hlad::sim
