// One episode's SUMO side (host_sim/sumo/sumo_traffic.hpp).
#include "host_sim/sumo/sumo_traffic.hpp"

#include <cmath>
#include <cstdio>
#include <set>

#include "host_sim/sumo/road.hpp"

namespace hlad::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRoadTolerance = 0.01;  // m: the net's lanes lie where the ECU's road has them
// m: a curved lane's polyline between its points lies inside the arc by at most
// chord^2 / (8 R) = 5^2 / (8 x 249) = 1.3 cm (road/curve.edg.xml: a point every 5 m)
constexpr double kShapeTolerance = 0.03;

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

}  // namespace

VehicleState centre_of(double front_x, double front_y, double angle_deg, double speed, double length) {
  VehicleState s;
  s.yaw = (90.0 - angle_deg) * kPi / 180.0;
  s.x = front_x - 0.5 * length * std::cos(s.yaw);
  s.y = front_y - 0.5 * length * std::sin(s.yaw);
  s.vx = speed;
  return s;
}

void front_of(const VehicleState& c, double length, double* x, double* y, double* angle_deg) {
  *x = c.x + 0.5 * length * std::cos(c.yaw);
  *y = c.y + 0.5 * length * std::sin(c.yaw);
  *angle_deg = 90.0 - c.yaw * 180.0 / kPi;
}

std::string SumoTraffic::error() const {
  if (!fail_.empty()) return fail_;
  return api_.ok() ? "" : "SUMO: " + api_.error();
}

bool SumoTraffic::start(const TrafficSetup& setup, std::string* err) {
  setup_ = setup;
  trace_.step_s = setup.step_s;
  trace_.lanes = setup.road->lanes;
  trace_.speed_limit = setup.road->speed_limit;
  if (setup.road->curved) {
    const std::string why = frame_.configure(road::spec(*setup.road));
    if (!why.empty()) {
      *err = std::string("the ") + setup.road->name + " road: " + why;
      return false;
    }
  }
  api_.load(setup.sumo_args);
  if (api_.ok() && !check_road(err)) return false;
  while (api_.ok() && api_.time() < setup.warmup_s - 0.5 * setup.step_s) api_.step();
  if (api_.ok() && !insert_host(err)) return false;
  if (!api_.ok()) {
    *err = error();
    return false;
  }
  return true;
}

bool SumoTraffic::check_road(std::string* err) {
  const road::TrafficRoad& r = *setup_.road;
  const std::string name = &r == &road::default_road() ? "default" : r.name;
  std::string why;
  std::vector<std::vector<double>> shapes(static_cast<size_t>(r.lanes));  // lane k over every edge
  for (const std::string& edge : road::edges_of(r)) {
    const int n = api_.lane_count(edge);
    if (!api_.ok()) {
      *err = "not the " + name + " road (no edge '" + edge + "': " + api_.error() + ")";
      return false;
    }
    if (n != r.lanes) {
      why = (edge == road::kEdge ? "" : edge + ": ") + std::to_string(n) + " lanes, the ECU's road has " +
            std::to_string(r.lanes);
    }
    for (int k = 0; why.empty() && k < n; ++k) {
      const std::string lane = edge + "_" + std::to_string(k);
      const double w = api_.lane_width(lane);
      const std::vector<double> xy = api_.lane_shape(lane);
      if (std::fabs(w - params::kRoad.lane_width) > kRoadTolerance) {
        why = lane + " is " + num(w) + " m wide, not " + num(params::kRoad.lane_width) + " m";
      }
      std::vector<double>& all = shapes[static_cast<size_t>(k)];
      all.insert(all.end(), xy.begin(), xy.end());
    }
    if (!why.empty()) break;
  }
  for (int k = 0; why.empty() && k < r.lanes; ++k) check_shape(k, shapes[static_cast<size_t>(k)], &why);
  if (!why.empty()) *err = "not the " + name + " road (" + why + ")";
  return why.empty() && api_.ok();
}

// A straight road: lane k is the straight line y = its centre from start_x to end_x. A curved
// one: every point of lane k's shapes lies on lane k's centre of the road's reference line, the
// first at start_x and the last at end_x along it.
bool SumoTraffic::check_shape(int k, const std::vector<double>& xy, std::string* why) const {
  const road::TrafficRoad& r = *setup_.road;
  const std::string lane = std::string(road::kEdge) + "_" + std::to_string(k);
  const double c = road::lane_centre(k);
  if (!r.curved) {
    if (xy.size() != 4 || std::fabs(xy[1] - c) > kRoadTolerance || std::fabs(xy[3] - c) > kRoadTolerance ||
        std::fabs(xy[0] - r.start_x) > kRoadTolerance || std::fabs(xy[2] - r.end_x) > kRoadTolerance) {
      *why = lane + " is not the straight line y = " + num(c) + " from x = " + num(r.start_x) + " to " +
             num(r.end_x);
    }
    return why->empty();
  }
  const size_t points = xy.size() / 2;
  for (size_t i = 0; why->empty() && i < points; ++i) {
    const RoadFrame f = frame_.project(xy[2 * i], xy[2 * i + 1]);
    const bool ends_ok = (i > 0 || std::fabs(f.s - r.start_x) <= kShapeTolerance) &&
                         (i + 1 < points || std::fabs(f.s - r.end_x) <= kShapeTolerance);
    if (std::fabs(f.d - c) > kShapeTolerance || !ends_ok) {
      *why = "lane " + std::to_string(k) + " point " + std::to_string(i) + " (" + num(xy[2 * i]) + ", " +
             num(xy[2 * i + 1]) + ") lies at " + num(f.s) + " m along, " + num(f.d) + " m across the " +
             r.name + " road, not on its lane centre " + num(c) + " m from " + num(r.start_x) + " to " +
             num(r.end_x) + " m";
    }
  }
  if (why->empty() && points < 2) *why = "lane " + std::to_string(k) + " has no shape";
  return why->empty();
}

VehicleState SumoTraffic::to_road(const VehicleState& g) const {
  return setup_.road->curved ? frame_.to_road(g) : g;
}

VehicleState SumoTraffic::to_ground(const VehicleState& r) const {
  if (!setup_.road->curved) return r;
  VehicleState g = r;
  double x = 0.0, y = 0.0, heading = 0.0, kappa = 0.0, dkappa = 0.0;
  frame_.pose_at(r.x, &x, &y, &heading, &kappa, &dkappa);
  frame_.to_ground(r.x, r.y, &g.x, &g.y);
  g.yaw = r.yaw + heading;
  return g;
}

bool SumoTraffic::insert_host(std::string* err) {
  api_.add_vehicle(road::kHostId, road::kRoute, road::kHostType, std::to_string(road::kHostInsertLane),
                   num(road::kHostInsertX - setup_.road->start_x), "max");
  const double deadline = api_.time() + setup_.insert_timeout_s;
  bool in = false;
  while (api_.ok() && !in && api_.time() < deadline) {
    api_.step();
    in = api_.present(road::kHostId);
  }
  if (!api_.ok()) return false;
  if (!in) {
    *err = "the host found no gap at x = " + num(road::kHostInsertX) + " within " +
           num(setup_.insert_timeout_s) + " s";
    return false;
  }
  t0_ = api_.time();
  t_ = 0.0;
  double width = 0.0;
  std::string type;
  api_.dimensions(road::kHostId, &host_.length, &width, &type);
  host_.width = width;
  host_.id = road::kHostId;
  if (setup_.hlad_drives) api_.release_control(road::kHostId);
  api_.watch_around(road::kHostId, road::kWatchRange);
  const SumoVehicle h = api_.vehicle(road::kHostId);
  host_.state = to_road(centre_of(h.x, h.y, h.angle_deg, h.speed, host_.length));
  host_.accel = h.accel;
  host_.lane = road::lane_of(host_.state.y, setup_.road->lanes);
  read_step();
  return api_.ok();
}

bool SumoTraffic::step(const VehicleState* host) {
  if (!api_.ok()) return false;
  if (setup_.hlad_drives && host != nullptr) {
    double x = 0.0, y = 0.0, angle = 0.0;
    front_of(to_ground(*host), host_.length, &x, &y, &angle);
    api_.move(road::kHostId, x, y, angle, host->vx);
  }
  api_.step();
  if (!api_.ok()) return false;
  t_ = api_.time() - t0_;
  if (setup_.hlad_drives && host != nullptr) {
    host_.accel = (host->vx - host_.state.vx) / setup_.step_s;
    host_.state = *host;
  } else {
    const SumoVehicle h = api_.vehicle(road::kHostId);
    host_.state = to_road(centre_of(h.x, h.y, h.angle_deg, h.speed, host_.length));
    host_.accel = h.accel;
  }
  host_.lane = road::lane_of(host_.state.y, setup_.road->lanes);
  if (!api_.present(road::kHostId)) fail_ = "the host left the road at t = " + num(t_) + " s";
  read_step();
  return api_.ok() && fail_.empty();
}

TrafficVehicle SumoTraffic::from_sumo(const SumoVehicle& s) {
  auto it = dims_.find(s.id);
  if (it == dims_.end()) {
    TrafficVehicle d;
    std::string type;
    api_.dimensions(s.id, &d.length, &d.width, &type);
    it = dims_.emplace(s.id, d).first;
  }
  TrafficVehicle v;
  v.id = s.id;
  v.length = it->second.length;
  v.width = it->second.width;
  v.state = to_road(centre_of(s.x, s.y, s.angle_deg, s.speed, v.length));
  v.accel = s.accel;
  v.lane = road::lane_of(v.state.y, setup_.road->lanes);
  return v;
}

uint8_t SumoTraffic::track_id_for(const std::string& id) {
  auto it = track_ids_.find(id);
  if (it != track_ids_.end()) return it->second;
  std::set<uint8_t> used;
  for (const auto& kv : track_ids_) used.insert(kv.second);
  for (int tries = 0; tries < 255 && used.count(next_track_) != 0; ++tries) {
    next_track_ = static_cast<uint8_t>(next_track_ == 255 ? 1 : next_track_ + 1);
  }
  const uint8_t tid = next_track_;
  next_track_ = static_cast<uint8_t>(next_track_ == 255 ? 1 : next_track_ + 1);
  track_ids_[id] = tid;
  return tid;
}

void SumoTraffic::read_step() {
  const std::vector<SumoVehicle> around = api_.around(road::kHostId);
  std::map<std::string, TrackedVehicle> before;
  for (TrackedVehicle& o : others_) before.emplace(o.v.id, o);
  others_.clear();
  std::map<std::string, uint8_t> still;
  for (const SumoVehicle& s : around) {
    TrackedVehicle o;
    o.v = from_sumo(s);
    auto prev = before.find(s.id);
    if (prev != before.end()) {
      const VehicleState& p = prev->second.v.state;
      o.vx = (o.v.state.x - p.x) / setup_.step_s;
      o.vy = (o.v.state.y - p.y) / setup_.step_s;
      o.yaw_rate = std::remainder(o.v.state.yaw - p.yaw, 2.0 * kPi) / setup_.step_s;
    } else {
      o.vx = o.v.state.vx * std::cos(o.v.state.yaw);
      o.vy = o.v.state.vx * std::sin(o.v.state.yaw);
    }
    o.track_id = track_id_for(s.id);
    still[s.id] = o.track_id;
    others_.push_back(o);
  }
  track_ids_.swap(still);  // a vehicle out of range gives its track id back
  TrafficStep st;
  st.t = t_;
  st.host = host_;
  for (const TrackedVehicle& o : others_) st.others.push_back(o.v);
  for (const SumoCollision& c : api_.collisions()) {
    if (c.collider == road::kHostId) {
      st.sumo_collisions.push_back(c.victim);
    } else if (c.victim == road::kHostId) {
      st.sumo_collisions.push_back(c.collider);
    } else {
      ++st.traffic_collisions;
    }
  }
  trace_.steps.push_back(std::move(st));
}

}  // namespace hlad::sim
