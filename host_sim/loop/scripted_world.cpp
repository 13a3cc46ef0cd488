// The paper's scenes behind the World face (host_sim/loop/scripted_world.hpp).
#include "host_sim/loop/scripted_world.hpp"

namespace hlad::sim {
namespace {

WorldObject object_of(const Vehicle& v, uint8_t track_id) {
  WorldObject o;
  o.track_id = track_id;
  o.state = v.state;
  o.geom = v.geom;
  o.yaw_rate = v.yaw_rate();
  o.ax = v.ax_applied;
  return o;
}

}  // namespace

ScriptedWorld::ScriptedWorld(const ScenarioId& id)
    : interaction_(id.set == ScenarioSet::kInteraction),
      competitor_(competitor_params(interaction_ ? id.competitor : 2)) {
  const InitialConditions ic = initial_conditions(id);
  host_start_ = ic.host;
  v2_.state = ic.v2;
  v3_.state = ic.v3;
  if (id.set == ScenarioSet::kHighway) v3_.geom.length = kTruckLength;
  refresh_objects();
}

void ScriptedWorld::advance(double t, double dt, const HostPose& host) {
  if (v2_taken_over_) {
    v2_.step_with_actuators(person_.delta_cmd, person_.ax_cmd, dt);
  } else {
    double a2 = 0.0;  // the constant-speed set's V2 holds its speed
    if (interaction_) {
      competitor_.set_time(t);
      a2 = competitor_.update(host.state, host.lateral_speed, host.length, v2_.state, v2_.geom.length);
    }
    v2_.step_direct(a2, 0.0, dt);
  }
  v3_.step_direct(0.0, 0.0, dt);
  refresh_objects();
}

bool ScriptedWorld::take_over(uint8_t track_id, const DriverCommand& cmd) {
  if (track_id != kTrackIdV2) return false;
  v2_taken_over_ = true;
  person_ = cmd;
  return true;
}

void ScriptedWorld::refresh_objects() {
  objects_.clear();
  WorldObject v2 = object_of(v2_, kTrackIdV2);
  v2.reacting = competitor_.triggered();
  v2.reacting_since_s = competitor_.trigger_time();
  objects_.push_back(v2);
  objects_.push_back(object_of(v3_, kTrackIdV3));
}

}  // namespace hlad::sim
