// A traffic episode's metrics (host_sim/experiments/traffic_metrics.hpp).
#include "host_sim/experiments/traffic_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "host_sim/loop/metrics.hpp"
#include "host_sim/sumo/road.hpp"

namespace hlad::sim {
namespace {

double ground_vx(const TrafficVehicle& v) {
  return v.state.vx * std::cos(v.state.yaw);
}

Rect rect_of(const TrafficVehicle& v) {
  return Rect{v.state.x, v.state.y, v.state.yaw, v.length, v.width};
}

// Bumper gap along X, positive when apart.
double bumper_gap(const TrafficVehicle& a, const TrafficVehicle& b) {
  return std::fabs(b.state.x - a.state.x) - 0.5 * (a.length + b.length);
}

// The nearest vehicle in `lane` ahead of (or behind) the host, by centre; nullptr when none.
const TrafficVehicle* nearest(const TrafficStep& s, int lane, bool ahead) {
  const TrafficVehicle* best = nullptr;
  for (const TrafficVehicle& o : s.others) {
    if (o.lane != lane) continue;
    const double dx = o.state.x - s.host.state.x;
    if (ahead != (dx > 0.0)) continue;
    if (best == nullptr || std::fabs(dx) < std::fabs(best->state.x - s.host.state.x)) best = &o;
  }
  return best;
}

// Y and its time derivatives at the SUMO step (central differences).
struct Lateral {
  std::vector<double> y, ay, jerk;
};

Lateral lateral(const TrafficTrace& tr) {
  const size_t n = tr.steps.size();
  const double h = tr.step_s;
  Lateral l;
  l.y.resize(n), l.ay.assign(n, 0.0), l.jerk.assign(n, 0.0);
  for (size_t k = 0; k < n; ++k) l.y[k] = tr.steps[k].host.state.y;
  for (size_t k = 1; k + 1 < n; ++k) l.ay[k] = (l.y[k + 1] - 2 * l.y[k] + l.y[k - 1]) / (h * h);
  for (size_t k = 2; k + 2 < n; ++k) l.jerk[k] = (l.ay[k + 1] - l.ay[k - 1]) / (2 * h);
  return l;
}

// The strongest deceleration of vehicle `id` between two times (none when never seen).
std::optional<double> strongest_decel(const TrafficTrace& tr, const std::string& id, double from, double to) {
  std::optional<double> worst;
  for (const TrafficStep& s : tr.steps) {
    if (s.t < from - 1e-9 || s.t > to + 1e-9) continue;
    for (const TrafficVehicle& o : s.others) {
      if (o.id == id) worst = std::max(worst.value_or(0.0), std::max(0.0, -o.accel));
    }
  }
  return worst;
}

void find_lane_changes(const TrafficTrace& tr, const Lateral& lat, TrafficMetrics* m) {
  const auto& st = tr.steps;
  std::vector<size_t> crossings;
  for (size_t k = 1; k < st.size(); ++k) {
    if (st[k].host.lane != st[k - 1].host.lane) crossings.push_back(k);
  }
  for (size_t c = 0; c < crossings.size(); ++c) {
    const size_t kc = crossings[c];
    const size_t next = c + 1 < crossings.size() ? crossings[c + 1] : st.size();
    LaneChange lc;
    lc.from_lane = st[kc - 1].host.lane;
    lc.to_lane = st[kc].host.lane;
    lc.t_cross = st[kc].t;
    // The lateral motion: the run of steps moving faster than kLcMotionSpeed around the crossing.
    auto moving = [&](size_t k) {
      return k + 1 < st.size() && std::fabs(lat.y[k + 1] - lat.y[k]) >= kLcMotionSpeed * tr.step_s;
    };
    size_t ks = kc - 1;
    while (ks > 0 && moving(ks - 1)) --ks;
    lc.t_start = st[ks].t;
    const double centre = road::lane_centre(lc.to_lane);
    for (size_t k = kc; k < next; ++k) {
      if (!moving(k) && std::fabs(lat.y[k] - centre) < kLcSettleBand) {
        lc.t_end = st[k].t;
        break;
      }
    }
    if (const TrafficVehicle* f = nearest(st[kc], lc.to_lane, false)) {
      lc.new_follower = f->id;
      const double until = lc.t_end ? *lc.t_end + kFollowerWindow : st.back().t;
      lc.imposed_decel = strongest_decel(tr, f->id, lc.t_start, until);
    }
    m->lane_changes.push_back(lc);
  }
}

// Lane changes begun and given up: the host left its settled lane centre by kAbortExcursion and
// came back within kLcSettleBand without crossing.
int count_aborts(const TrafficTrace& tr, const Lateral& lat) {
  int aborts = 0;
  bool settled = false, out = false;
  for (size_t k = 0; k < tr.steps.size(); ++k) {
    const int lane = tr.steps[k].host.lane;
    if (k > 0 && lane != tr.steps[k - 1].host.lane) settled = out = false;  // a crossing: a lane change
    const double off = std::fabs(lat.y[k] - road::lane_centre(lane));
    if (off < kLcSettleBand) {
      if (out) ++aborts;
      settled = true, out = false;
    } else if (settled && off > kAbortExcursion) {
      settled = false, out = true;
    }
  }
  return aborts;
}

// Behind a slower leader below 80 % of the limit while an adjacent lane had room.
bool stuck(const TrafficStep& s, int lanes, double v_lim) {
  const TrafficVehicle& h = s.host;
  if (h.state.vx >= kStuckSpeedShare * v_lim) return false;
  const TrafficVehicle* lead = nearest(s, h.lane, true);
  if (lead == nullptr || lead->state.vx >= kStuckSpeedShare * v_lim) return false;
  if (bumper_gap(h, *lead) > kStuckHeadway * h.state.vx + kStuckGap0) return false;
  for (int lane : {h.lane + 1, h.lane - 1}) {
    if (lane < 0 || lane >= lanes) continue;
    const TrafficVehicle* a_lead = nearest(s, lane, true);
    const TrafficVehicle* a_lag = nearest(s, lane, false);
    const bool lead_room =
        a_lead == nullptr || bumper_gap(h, *a_lead) >= kRoomLeadHeadway * h.state.vx + kRoomGap0;
    const bool lag_room =
        a_lag == nullptr || bumper_gap(h, *a_lag) >= kRoomLagHeadway * a_lag->state.vx + kRoomGap0;
    const bool faster = a_lead == nullptr || a_lead->state.vx > lead->state.vx + kRoomFaster;
    if (lead_room && lag_room && faster) return true;
  }
  return false;
}

}  // namespace

std::optional<double> time_to_collision(const TrafficVehicle& a, const TrafficVehicle& b) {
  if (std::fabs(b.state.y - a.state.y) >= 0.5 * (a.width + b.width)) return std::nullopt;
  const double gap = bumper_gap(a, b);
  if (gap <= 0.0) return 0.0;
  const bool b_ahead = b.state.x > a.state.x;
  const double closing = b_ahead ? ground_vx(a) - ground_vx(b) : ground_vx(b) - ground_vx(a);
  if (closing <= 0.0) return std::nullopt;
  return gap / closing;
}

TrafficMetrics traffic_metrics(const TrafficTrace& tr) {
  TrafficMetrics m;
  if (tr.steps.empty()) return m;
  const Lateral lat = lateral(tr);
  m.duration_s = tr.steps.back().t - tr.steps.front().t;
  m.min_gap_m = std::numeric_limits<double>::infinity();
  std::set<std::string> touching;  // partners in contact at the previous step
  double vsum = 0.0;
  find_lane_changes(tr, lat, &m);
  // A lane change under way takes the room: from the start of its lateral motion to the crossing the
  // driver is not stuck (docs/traffic.md, "Metrics").
  const auto changing = [&m](double t) {
    return std::any_of(m.lane_changes.begin(), m.lane_changes.end(),
                       [t](const LaneChange& lc) { return t >= lc.t_start && t < lc.t_cross; });
  };
  for (size_t k = 0; k < tr.steps.size(); ++k) {
    const TrafficStep& s = tr.steps[k];
    vsum += s.host.state.vx;
    std::set<std::string> now;
    std::optional<double> ttc_step;
    const TrafficVehicle* ttc_other = nullptr;
    for (const TrafficVehicle& o : s.others) {
      const double gap = rect_distance(rect_of(s.host), rect_of(o));
      if (gap < m.min_gap_m) m.min_gap_m = gap, m.min_gap_t = s.t, m.min_gap_with = o.id;
      const bool by_sumo =
          std::find(s.sumo_collisions.begin(), s.sumo_collisions.end(), o.id) != s.sumo_collisions.end();
      if ((gap <= 0.0 || by_sumo) && touching.count(o.id) == 0) {
        ++m.collisions;
        if (by_sumo) ++m.sumo_collisions;
        if (gap <= 0.0) ++m.rect_collisions;
      }
      if (gap <= 0.0 || by_sumo) now.insert(o.id);
      const auto ttc = time_to_collision(s.host, o);
      if (ttc && (!ttc_step || *ttc < *ttc_step)) ttc_step = ttc, ttc_other = &o;
    }
    touching.swap(now);
    m.traffic_collisions += s.traffic_collisions;
    if (ttc_step) {
      if (!m.min_ttc_s || *ttc_step < *m.min_ttc_s) {
        m.min_ttc_s = ttc_step, m.min_ttc_t = s.t, m.min_ttc_with = ttc_other->id;
        m.min_ttc_host_behind = ttc_other->state.x > s.host.state.x;
      }
      if (*ttc_step < kTtcLow && k > 0) m.ttc_below_s += tr.step_s;
    }
    if (k > 0 && !changing(s.t) && stuck(s, tr.lanes, tr.speed_limit)) m.stuck_s += tr.step_s;
    m.peak_ay_mps2 = std::max(m.peak_ay_mps2, std::fabs(lat.ay[k]));
    m.peak_jerk_mps3 = std::max(m.peak_jerk_mps3, std::fabs(lat.jerk[k]));
  }
  if (!std::isfinite(m.min_gap_m)) m.min_gap_m = road::kWatchRange;  // nobody within the watch range
  m.mean_speed_mps = vsum / static_cast<double>(tr.steps.size());
  m.lc_aborted = count_aborts(tr, lat);
  double dsum = 0.0;
  int dn = 0;
  for (const LaneChange& lc : m.lane_changes) {
    if (lc.t_end) ++m.lc_completed, dsum += *lc.duration(), ++dn;
    if (lc.imposed_decel) {
      m.max_imposed_decel_mps2 = std::max(m.max_imposed_decel_mps2.value_or(0.0), *lc.imposed_decel);
    }
  }
  m.lc_started = static_cast<int>(m.lane_changes.size()) + m.lc_aborted;
  if (dn > 0) m.lc_duration_mean_s = dsum / dn;
  return m;
}

}  // namespace hlad::sim
