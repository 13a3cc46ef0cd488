// The world around the host: the other road users, behind one small face so that the scripted
// scenes of the paper and a traffic simulation (e.g. SUMO) plug into the same closed loop. Per
// 1 ms plant step the loop hands the world the host's pose and advances it; per 10 ms cycle the
// vehicle bus turns the world's objects into the DBC's object frames. The ECU never learns which
// world it drives in.
#pragma once

#include <cstdint>
#include <vector>

#include "host_sim/loop/driver.hpp"
#include "host_sim/loop/plant.hpp"

namespace hlad::sim {

// Positions in the world are in the road frame (host_sim/loop/road.hpp): x the distance along the
// road's reference line, y the offset from it (left +), yaw relative to it; on the paper's straight
// road that is the ground frame itself. The host as the world sees it at the start of a plant step.
struct HostPose {
  VehicleState state;
  double lateral_speed = 0.0;  // m/s, dY/dt (Eq. 4)
  double length = 0.0;         // m
};

// Another road user, as the sensors report it.
struct WorldObject {
  uint8_t track_id = 0;  // the sensors' track number (the scripted scenes: the paper's vehicle number)
  VehicleState state;
  VehicleGeometry geom;
  double yaw_rate = 0.0;           // rad/s
  double ax = 0.0;                 // m/s^2 acting on it in the last step
  bool reacting = false;           // its driver reacts to the host (a competitor's trigger has fired)
  double reacting_since_s = -1.0;  // when it started to, -1 never
};

class World {
 public:
  virtual ~World() = default;
  // Where the host starts (t = 0).
  virtual VehicleState host_start() const = 0;
  // Advance the other road users from t by dt, the host at `host` meanwhile.
  virtual void advance(double t, double dt, const HostPose& host) = 0;
  // The other road users now; the first four fill the object slots in this order (the
  // trajectory's v2 and v3 columns are the first two).
  virtual const std::vector<WorldObject>& objects() const = 0;
  // A person drives the object with this track id over the next cycle instead of its driver
  // model; false when this world cannot hand that vehicle over.
  virtual bool take_over(uint8_t track_id, const DriverCommand& cmd) = 0;
};

}  // namespace hlad::sim
