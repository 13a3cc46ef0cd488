// A driver in the loop: a person (hlad-sim drive) or a script steering the host (its commands
// replace the ECU's at the actuators; the ECU keeps running) or another vehicle of the world.
#pragma once

#include "host_sim/loop/metrics.hpp"

namespace hlad::sim {

// What a driver asks of its car for the next 10 ms.
struct DriverCommand {
  double delta_cmd = 0.0;  // rad, road-wheel angle request (through the car's steering actuator)
  double ax_cmd = 0.0;     // m/s^2 (through the car's powertrain lag)
  bool stop = false;       // end the run after this sample (the person quit)
};

// Called by the closed loop with each sample t_k before the plant integrates t_k .. t_k + 10 ms;
// the command holds over that interval.
class Driver {
 public:
  virtual ~Driver() = default;
  virtual DriverCommand command(const Sample& s) = 0;
};

inline constexpr int kDrivenHost = 1;       // the driver steers V1, the host
inline constexpr int kDrivenNeighbour = 2;  // the driver steers V2, the left-lane neighbour

}  // namespace hlad::sim
