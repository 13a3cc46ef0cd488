// The decision's inputs for its tests and probes: a car of the default size, an empty slot, and a
// free-choice situation with the host in the right lane.
#pragma once

#include "firmware/decision/game.hpp"
#include "firmware/decision/vehicle_obs.hpp"

namespace hlad::decision::test {

inline VehicleObs car(double x, double y, double v, double kappa = 0.5, bool valid = true) {
  return VehicleObs{valid,
                    Meters::from_double(x),
                    Meters::from_double(y),
                    MetersPerSecond::from_double(v),
                    Radians::zero(),
                    Q16::from_double(kappa),
                    Meters::from_double(4.5),
                    Meters::from_double(1.8),
                    1,
                    MetersPerSecond::zero()};
}

inline VehicleObs none() {
  return car(0, 0, 0, 0, false);
}

// Host in the right lane (alpha_side = -1: left), free choice of alpha.
inline Situation situation(VehicleObs host, VehicleObs leader, VehicleObs nv, VehicleObs nvl) {
  Situation s{};
  s.host = host;
  s.leader = leader;
  s.neighbour = nv;
  s.nv_leader = nvl;
  s.y_lane = Meters::from_double(-3.0);
  s.alpha_side = -1;
  s.alpha_fixed = false;
  s.fixed_alpha = 0;
  return s;
}

}  // namespace hlad::decision::test
