// The run's metrics (docs/model.md, "Metrics"), rectangle distance, LCSS/TS.
#include "host_sim/loop/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hlad::sim {

std::optional<double> time_to_line(const std::vector<double>& t, const std::vector<double>& y, double line) {
  for (size_t i = 1; i < y.size(); ++i) {
    const double a = y[i - 1] - line, b = y[i] - line;
    if (a == 0.0 && i == 1) return t[0];
    if ((a < 0.0 && b >= 0.0) || (a > 0.0 && b <= 0.0)) {
      return t[i - 1] + (t[i] - t[i - 1]) * a / (a - b);
    }
  }
  return std::nullopt;
}

double steady_y(const std::vector<double>& t, const std::vector<double>& y, double window) {
  if (t.empty()) return 0.0;
  // Samples with t >= t_end - window (with a rounding margin of a microsecond).
  const double from = t.back() - window - 1e-6;
  double sum = 0.0;
  int n = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= from) {
      sum += y[i];
      ++n;
    }
  }
  return n > 0 ? sum / n : y.back();
}

std::optional<double> lane_change_time(const std::vector<double>& t, const std::vector<double>& y, double sy,
                                       double band) {
  if (t.empty()) return std::nullopt;
  // Last sample outside the band; the answer is the band crossing just after it.
  size_t last_out = t.size();
  for (size_t i = t.size(); i-- > 0;) {
    if (std::fabs(y[i] - sy) > band) {
      last_out = i;
      break;
    }
  }
  if (last_out == t.size()) return t[0];              // inside the band from the start
  if (last_out + 1 >= t.size()) return std::nullopt;  // never settles
  const size_t i = last_out + 1;
  const double a = std::fabs(y[i - 1] - sy) - band, b = std::fabs(y[i] - sy) - band;
  // a > 0 >= b: linear interpolation of the band crossing.
  return t[i - 1] + (t[i] - t[i - 1]) * a / (a - b);
}

namespace {

struct Corners {
  Point p[4];
};

Corners corners(const Rect& r) {
  const double c = std::cos(r.yaw), s = std::sin(r.yaw);
  const double hl = r.length / 2, hw = r.width / 2;
  const double lx[4] = {hl, -hl, -hl, hl}, ly[4] = {hw, hw, -hw, -hw};
  Corners k;
  for (int i = 0; i < 4; ++i) k.p[i] = Point{r.x + c * lx[i] - s * ly[i], r.y + s * lx[i] + c * ly[i]};
  return k;
}

// Separating-axis test of two convex quadrilaterals (rectangles: 4 candidate axes).
bool overlap(const Corners& a, const Corners& b) {
  const Corners* shapes[2] = {&a, &b};
  for (const Corners* s : shapes) {
    for (int e = 0; e < 2; ++e) {
      const double ax = s->p[e + 1].x - s->p[e].x, ay = s->p[e + 1].y - s->p[e].y;
      double amin = std::numeric_limits<double>::max(), amax = -amin, bmin = amin, bmax = -amin;
      for (int i = 0; i < 4; ++i) {
        const double pa = a.p[i].x * ax + a.p[i].y * ay, pb = b.p[i].x * ax + b.p[i].y * ay;
        amin = std::min(amin, pa), amax = std::max(amax, pa);
        bmin = std::min(bmin, pb), bmax = std::max(bmax, pb);
      }
      if (amax < bmin || bmax < amin) return false;
    }
  }
  return true;
}

double point_segment(const Point& p, const Point& a, const Point& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double l2 = dx * dx + dy * dy;
  double u = l2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / l2 : 0.0;
  u = std::clamp(u, 0.0, 1.0);
  return std::hypot(p.x - (a.x + u * dx), p.y - (a.y + u * dy));
}

}  // namespace

double rect_distance(const Rect& ra, const Rect& rb) {
  const Corners a = corners(ra), b = corners(rb);
  if (overlap(a, b)) return 0.0;
  // Disjoint convex polygons: the distance is attained at a vertex of one and an edge of the other.
  double d = std::numeric_limits<double>::max();
  for (int i = 0; i < 4; ++i) {
    for (int e = 0; e < 4; ++e) {
      d = std::min(d, point_segment(a.p[i], b.p[e], b.p[(e + 1) % 4]));
      d = std::min(d, point_segment(b.p[i], a.p[e], a.p[(e + 1) % 4]));
    }
  }
  return d;
}

const char* collision_class_name(CollisionClass c) {
  switch (c) {
    case CollisionClass::kHostFrontSide:
      return "host front/side";
    case CollisionClass::kRearIntoHost:
      return "rear into host";
    default:
      return "none";
  }
}

CollisionClass classify_contact(const Rect& host, double host_vx, const Rect& other, double other_vx) {
  // The other's centre along the host's heading: behind its rear bumper and faster means it ran
  // into the host from behind.
  const double along = (other.x - host.x) * std::cos(host.yaw) + (other.y - host.y) * std::sin(host.yaw);
  if (along < -0.5 * host.length && other_vx > host_vx) return CollisionClass::kRearIntoHost;
  return CollisionClass::kHostFrontSide;
}

int lcss(const std::vector<Point>& a, const std::vector<Point>& b, double eps) {
  // Bottom-up form of Eq. 40's recursion: L[i][j] = LCSS of a[i..] and b[j..].
  const size_t m = a.size(), n = b.size();
  std::vector<int> next(n + 1, 0), cur(n + 1, 0);
  for (size_t i = m; i-- > 0;) {
    cur[n] = 0;
    for (size_t j = n; j-- > 0;) {
      if (std::hypot(a[i].x - b[j].x, a[i].y - b[j].y) <= eps) {
        cur[j] = 1 + next[j + 1];
      } else {
        cur[j] = std::max(next[j], cur[j + 1]);
      }
    }
    std::swap(cur, next);
  }
  return next[0];
}

double trajectory_similarity(const std::vector<Point>& a, const std::vector<Point>& b, double eps) {
  const size_t k = std::min(a.size(), b.size());
  if (k == 0) return 0.0;
  return static_cast<double>(lcss(a, b, eps)) / static_cast<double>(k);  // Eq. 41
}

std::vector<Point> resample(const std::vector<double>& t, const std::vector<double>& x,
                            const std::vector<double>& y, double rate_hz) {
  std::vector<Point> out;
  if (t.empty()) return out;
  const double step = 1.0 / rate_hz;
  size_t j = 0;
  for (long k = 0;; ++k) {
    const double tk = t[0] + static_cast<double>(k) * step;
    if (tk > t.back() + 1e-9) break;
    while (j + 1 < t.size() && t[j + 1] < tk - 1e-12) ++j;
    if (j + 1 >= t.size()) {
      out.push_back(Point{x.back(), y.back()});
      continue;
    }
    const double dt = t[j + 1] - t[j];
    double u = dt > 0 ? (tk - t[j]) / dt : 0.0;
    u = std::clamp(u, 0.0, 1.0);
    out.push_back(Point{x[j] + u * (x[j + 1] - x[j]), y[j] + u * (y[j + 1] - y[j])});
  }
  return out;
}

Metrics compute_metrics(const std::vector<Sample>& s) {
  Metrics m;
  if (s.empty()) return m;
  std::vector<double> t(s.size()), y(s.size());
  for (size_t i = 0; i < s.size(); ++i) t[i] = s[i].t, y[i] = s[i].host.y;
  m.duration_s = t.back() - t.front();
  m.ttl_s = time_to_line(t, y, params::kRoad.lane_line);
  if (m.ttl_s) {
    m.sy_m = steady_y(t, y, kSyWindow);
    m.lct_s = lane_change_time(t, y, *m.sy_m, kLctBand);
  }
  double vsum = 0.0, ksum = 0.0;
  int kn = 0;
  m.vx_max_mps = s[0].host.vx;
  m.min_gap_m = std::numeric_limits<double>::max();
  int last_decision = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const Sample& r = s[i];
    vsum += r.host.vx;
    m.vx_max_mps = std::max(m.vx_max_mps, r.host.vx);
    if (r.kappa_valid) ksum += r.host_kappa, ++kn;
    const VehicleGeometry g;
    const Rect h{r.host.x, r.host.y, r.host.yaw, g.length, g.width};
    for (int k = 2; k <= 3; ++k) {
      const VehicleState& o = k == 2 ? r.v2 : r.v3;
      const Rect ro{o.x, o.y, o.yaw, g.length, g.width};
      const double d = rect_distance(h, ro);
      m.min_gap_m = std::min(m.min_gap_m, d);
      bool seen = false;
      for (const Collision& c : m.collisions) seen = seen || c.other == k;
      if (d <= 0.0 && !seen) {
        m.collisions.push_back(Collision{classify_contact(h, r.host.vx, ro, o.vx), r.t, k, r.host.vx, o.vx,
                                         r.host_ax, r.host_ax_cmd, r.host_mode});
      }
    }
    if (r.host_decision != last_decision) {
      m.decision_times_s.push_back(r.t);
      last_decision = r.host_decision;
    }
  }
  m.vx_avg_mps = vsum / static_cast<double>(s.size());
  m.kappa_avg = kn > 0 ? ksum / kn : 0.0;
  if (!m.ttl_s) {
    m.yielded = true;
  } else {
    // Host and V2 at the crossing sample: behind V2 means it gave way.
    size_t i = 0;
    while (i + 1 < s.size() && s[i].t < *m.ttl_s) ++i;
    m.yielded = s[i].host.x < s[i].v2.x;
  }
  return m;
}

}  // namespace hlad::sim
