// SUMO behind the World seam (host_sim/sumo/sumo_world.hpp).
#include "host_sim/sumo/sumo_world.hpp"

#include <cmath>

#include "host_sim/loop/vehicle_bus.hpp"
#include "host_sim/sumo/road.hpp"

namespace hlad::sim {
namespace {

constexpr long kCycleSteps = static_cast<long>(kCycleUs / 1000U);  // plant steps of 1 ms per ECU cycle

long plant_step_index(double t) {
  return std::lround(t / kPlant.dt);
}

}  // namespace

SumoWorld::SumoWorld(SumoTraffic& traffic, size_t expected_cycles)
    : traffic_(traffic),
      start_(traffic.host().state),
      steps_per_sumo_(std::lround(traffic.step_s() / kPlant.dt)),
      host_(start_) {
  slots_.reserve(expected_cycles + 1);
  record_slots(0.0);
}

void SumoWorld::advance(double t, double dt, const HostPose& host) {
  const long i = plant_step_index(t);
  if (!failed_ && i > 0 && i % steps_per_sumo_ == 0) failed_ = !traffic_.step(&host.state);
  host_ = host.state;
  host_lateral_speed_ = host.lateral_speed;
  t_ = t + dt;
  placed_ = false;
  if (plant_step_index(t_) % kCycleSteps == 0) record_slots(t_);
}

const std::vector<WorldObject>& SumoWorld::objects() const {
  if (!placed_) place();
  return objects_;
}

// The vehicles at t_, extrapolated from the last SUMO step, in slot order.
void SumoWorld::place() const {
  const std::vector<TrackedVehicle>& others = traffic_.others();
  const double tau = failed_ ? 0.0 : t_ - traffic_.t();
  moved_.resize(others.size());
  where_.resize(others.size());
  for (size_t k = 0; k < others.size(); ++k) {
    const TrackedVehicle& o = others[k];
    WorldObject& w = moved_[k];
    w = WorldObject{};
    w.track_id = o.track_id;
    w.state = o.v.state;
    w.state.x += o.vx * tau;
    w.state.y += o.vy * tau;
    w.state.yaw += o.yaw_rate * tau;
    w.geom.length = o.v.length;
    w.geom.width = o.v.width;
    w.yaw_rate = o.yaw_rate;
    w.ax = o.v.accel;
    where_[k] = SlotCandidate{w.state.x, w.state.y};
  }
  order_ =
      order_objects(host_.x, host_.y, host_lateral_speed_, where_, road::kSensorRange, traffic_.road().lanes);
  objects_.clear();
  for (int k : order_) objects_.push_back(moved_[static_cast<size_t>(k)]);
  placed_ = true;
}

void SumoWorld::record_slots(double t) {
  const std::vector<WorldObject>& objects = this->objects();
  SlotSample s;
  s.t = t;
  s.count = static_cast<int>(std::min<size_t>(objects.size(), kObjectSlots));
  for (int k = 0; k < s.count; ++k) {
    s.id[k] = traffic_.others()[static_cast<size_t>(order_[static_cast<size_t>(k)])].v.id;
    s.object[k] = objects[static_cast<size_t>(k)];
  }
  slots_.push_back(s);
}

}  // namespace hlad::sim
