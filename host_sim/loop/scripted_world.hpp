// The paper's scenes as a World (docs/model.md, "Scenarios"): V2 in the left lane at constant
// speed (constant-speed set) or driven by its competitor's IDM (interaction set), V3 the slow
// leader at constant speed in the host's lane; a person may take V2 over (hlad-sim drive).
#pragma once

#include <vector>

#include "host_sim/loop/scenario.hpp"
#include "host_sim/loop/world.hpp"

namespace hlad::sim {

inline constexpr uint8_t kTrackIdV2 = 2;  // choice: track id = the paper's vehicle number
inline constexpr uint8_t kTrackIdV3 = 3;

class ScriptedWorld final : public World {
 public:
  explicit ScriptedWorld(const ScenarioId& id);
  VehicleState host_start() const override { return host_start_; }
  void advance(double t, double dt, const HostPose& host) override;
  const std::vector<WorldObject>& objects() const override { return objects_; }
  // V2 only: the person replaces the competitor's IDM (or the constant speed).
  bool take_over(uint8_t track_id, const DriverCommand& cmd) override;

 private:
  void refresh_objects();

  VehicleState host_start_;
  bool interaction_;
  Vehicle v2_, v3_;
  Competitor competitor_;
  bool v2_taken_over_ = false;
  DriverCommand person_;
  std::vector<WorldObject> objects_;
};

}  // namespace hlad::sim
