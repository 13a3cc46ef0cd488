// The host plant in double precision: every vehicle is the single-track kinematic model of
// (paper Eq. 1-4) integrated with classic RK4 at 1 ms; the host car adds a steering actuator
// (rate limit + first-order lag) and a powertrain (first-order lag on a_x). The firmware's own
// fixed-point model (firmware/vehicle) is not used here: the plant is an independent double model.
#pragma once

#include "hlad/params.hpp"

namespace hlad::sim {

// Plant constants, each with its unit and reason (the plant is not part of the ECU's parameter
// set: these describe the simulated car, not the controller).
struct PlantConstants {
  double dt = 0.001;  // s | choice: plant integration step (RK4), a tenth of the control cycle
  // Steering actuator (EPS position loop seen at the road wheels).
  double steer_tau = 0.05;      // s | choice: EPS position-loop bandwidth ~3 Hz
  double steer_rate_max = 0.5;  // rad/s | choice: ~460 deg/s at the hand wheel with a 16:1 rack
  double steer_max = 0.6;       // rad | choice: mechanical end stop at the road wheels
  // Powertrain and brakes (engine/brake torque build-up).
  double ax_tau = 0.25;  // s | choice: typical drive/brake torque build-up time constant
  double ax_min = -9.0;  // m/s^2 | choice: tyre limit on dry asphalt (~0.9 g)
  double ax_max = 4.0;   // m/s^2 | choice: a mid-size car's traction/power limit
};
inline constexpr PlantConstants kPlant{};

struct VehicleState {
  double vx = 0.0;   // m/s, longitudinal speed, [0, v_phys_max]
  double yaw = 0.0;  // rad, counter-clockwise from X
  double x = 0.0;    // m, CG position, ISO 8855 ground frame
  double y = 0.0;
};

struct VehicleGeometry {
  double length = params::kVehicle.length;  // m
  double width = params::kVehicle.width;    // m
  double b_f = params::kVehicle.b_f;        // m, CG to front axle
  double b_r = params::kVehicle.b_r;        // m, CG to rear axle
};

// Time derivative of the single-track model under (a_x, delta_f).
VehicleState single_track_derivative(const VehicleState& s, double a_x, double delta_f,
                                     const VehicleGeometry& g);
// Yaw rate r = v_x tan(beta) / b_r (Eq. 2) and lateral speed dY/dt (Eq. 4).
double single_track_yaw_rate(const VehicleState& s, double delta_f, const VehicleGeometry& g);
double single_track_lateral_speed(const VehicleState& s, double delta_f, const VehicleGeometry& g);
// One classic RK4 step of length dt with the control held; v_x clamped to [0, v_phys_max].
VehicleState rk4_step(const VehicleState& s, double a_x, double delta_f, double dt, const VehicleGeometry& g);

// Steering actuator: d(delta)/dt = clamp((delta_cmd - delta)/tau, +-rate_max), |delta| <= max.
class SteeringActuator {
 public:
  void reset(double delta = 0.0) { delta_ = delta; }
  void step(double delta_cmd, double dt, const PlantConstants& c = kPlant);
  double angle() const { return delta_; }

 private:
  double delta_ = 0.0;
};

// Powertrain: d(a_x)/dt = (a_cmd - a_x)/tau, with a_cmd limited to [ax_min, ax_max]; discretised
// exactly for a command held over the step.
class Powertrain {
 public:
  void reset(double ax = 0.0) { ax_ = ax; }
  void step(double ax_cmd, double dt, const PlantConstants& c = kPlant);
  double accel() const { return ax_; }

 private:
  double ax_ = 0.0;
};

// One simulated car: state, geometry, and (for the host) its actuators.
struct Vehicle {
  VehicleState state;
  VehicleGeometry geom;
  SteeringActuator steer;
  Powertrain powertrain;
  double ax_applied = 0.0;     // m/s^2 acting on the body in the last step
  double delta_applied = 0.0;  // rad acting on the body in the last step

  double yaw_rate() const { return single_track_yaw_rate(state, delta_applied, geom); }
  double lateral_speed() const { return single_track_lateral_speed(state, delta_applied, geom); }
  // Host: advance the actuators towards the commands, then the body, one step of dt.
  void step_with_actuators(double delta_cmd, double ax_cmd, double dt);
  // Other traffic: a driver model sets a_x directly (the IDM is driver plus car), wheels straight.
  void step_direct(double ax, double delta, double dt);
};

}  // namespace hlad::sim
