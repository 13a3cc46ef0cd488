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

// What a real car meets and the kinematic model cannot express, for the host plant (the steering
// study, host_sim/experiments/belcm_study). Additive: the default is none, and then the plant is
// exactly the kinematic model (the same code path). docs/model.md, "Steering: two-point preview
// and BELCM" (the study's plant).
//
// With compliant_tyres each axle's lateral force is linear in its slip (on the slip's tangent),
// F = C (tan(wheel heading) - tan(velocity direction)), and the body is quasi-static: the tyres
// carry the centripetal force and the external side force, F_f + F_r = m v r - F_ext, and balance
// the side force's yaw moment, F_f b_f - F_r b_r = -F_side arm (no yaw or lateral inertia: the
// steady state of the linear single-track model at every instant, with its understeer). Solved
// in closed form: r = v (tan delta - c_f/C_f + c_r/C_r) / (L + K v^2), K = m (b_r/C_f - b_f/C_r)/L.
// Stiff tyres (C -> inf) and no force give the kinematic model.
struct PlantDisturbance {
  bool compliant_tyres = false;  // false: the kinematic model (side forces need compliant tyres)
  double mass = 1500.0;          // kg | choice: a mid-size car with driver
  double c_f = 80000.0;          // N/rad | choice: front axle cornering stiffness (~10 kN/rad per kN of load)
  double c_r = 80000.0;          // N/rad | choice: rear axle; K = 2.7e-3 rad/(m/s^2), 1.5 deg/g understeer
  double side_force = 0.0;       // N along the body's +Y: a steady crosswind's side force
  double side_force_arm = 0.0;   // m: its centre of pressure ahead of the CG (yaw moment)
  double bank = 0.0;             // rad: road cross slope, > 0 rising to +Y (gravity pulls towards -Y)
  double steer_offset = 0.0;     // rad at the road wheels, added to the actuator's angle
  double steer_scale = 1.0;      // road-wheel angle per actuator angle (a steering-ratio error)

  // The kinematic plant with the actuator's angle unchanged.
  bool none() const { return !compliant_tyres && steer_offset == 0.0 && steer_scale == 1.0; }
};
inline constexpr double kGravity = 9.80665;  // m/s^2, standard gravity

// Why d cannot be simulated (nullptr: it can): non-finite values, non-positive mass or stiffness,
// a steering scale outside (0, 2], a side force or bank without compliant tyres, |bank| > 0.3 rad.
const char* plant_disturbance_error(const PlantDisturbance& d);

// Time derivative of the single-track model under (a_x, delta_f).
VehicleState single_track_derivative(const VehicleState& s, double a_x, double delta_f,
                                     const VehicleGeometry& g);
// Yaw rate r = v_x tan(beta) / b_r (Eq. 2) and lateral speed dY/dt (Eq. 4).
double single_track_yaw_rate(const VehicleState& s, double delta_f, const VehicleGeometry& g);
double single_track_lateral_speed(const VehicleState& s, double delta_f, const VehicleGeometry& g);
// One classic RK4 step of length dt with the control held; v_x clamped to [0, v_phys_max].
VehicleState rk4_step(const VehicleState& s, double a_x, double delta_f, double dt, const VehicleGeometry& g);

// The same under a disturbance (delta_f is the road-wheel angle acting on the body: the offset and
// the scale are the actuator side's, Vehicle applies them). d.none(): exactly the functions above.
VehicleState single_track_derivative(const VehicleState& s, double a_x, double delta_f,
                                     const VehicleGeometry& g, const PlantDisturbance& d);
VehicleState rk4_step(const VehicleState& s, double a_x, double delta_f, double dt, const VehicleGeometry& g,
                      const PlantDisturbance& d);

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
  PlantDisturbance disturbance;  // host only; none by default
  double ax_applied = 0.0;       // m/s^2 acting on the body in the last step
  double delta_applied = 0.0;    // rad acting on the body in the last step (after offset and scale)

  double yaw_rate() const {
    return single_track_derivative(state, 0.0, delta_applied, geom, disturbance).yaw;
  }
  // dY/dt in the ground frame.
  double lateral_speed() const {
    return single_track_derivative(state, 0.0, delta_applied, geom, disturbance).y;
  }
  // Host: advance the actuators towards the commands, then the body, one step of dt.
  void step_with_actuators(double delta_cmd, double ax_cmd, double dt);
  // Other traffic: a driver model sets a_x directly (the IDM is driver plus car), wheels straight.
  void step_direct(double ax, double delta, double dt);
};

}  // namespace hlad::sim
