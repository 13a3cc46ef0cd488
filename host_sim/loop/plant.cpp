// Single-track plant in double precision (docs/model.md, "Vehicle model"), RK4, actuators.
#include "host_sim/loop/plant.hpp"

#include <algorithm>
#include <cmath>

namespace hlad::sim {
namespace {

double slip_angle(double delta_f, const VehicleGeometry& g) {
  return std::atan(g.b_r / (g.b_f + g.b_r) * std::tan(delta_f));  // Eq. 1's beta
}

VehicleState axpy(const VehicleState& s, const VehicleState& d, double h) {
  return VehicleState{s.vx + h * d.vx, s.yaw + h * d.yaw, s.x + h * d.x, s.y + h * d.y};
}

}  // namespace

VehicleState single_track_derivative(const VehicleState& s, double a_x, double delta_f,
                                     const VehicleGeometry& g) {
  const double beta = slip_angle(delta_f, g);
  const double v = std::max(0.0, s.vx);
  VehicleState d;
  d.vx = (v <= 0.0 && a_x < 0.0) ? 0.0 : a_x;         // a car does not reverse on braking
  d.yaw = v * std::tan(beta) / g.b_r;                 // Eq. 2
  d.x = v * std::cos(s.yaw + beta) / std::cos(beta);  // Eq. 3
  d.y = v * std::sin(s.yaw + beta) / std::cos(beta);  // Eq. 4
  return d;
}

double single_track_yaw_rate(const VehicleState& s, double delta_f, const VehicleGeometry& g) {
  return single_track_derivative(s, 0.0, delta_f, g).yaw;
}

double single_track_lateral_speed(const VehicleState& s, double delta_f, const VehicleGeometry& g) {
  return single_track_derivative(s, 0.0, delta_f, g).y;
}

VehicleState rk4_step(const VehicleState& s, double a_x, double delta_f, double dt,
                      const VehicleGeometry& g) {
  const VehicleState k1 = single_track_derivative(s, a_x, delta_f, g);
  const VehicleState k2 = single_track_derivative(axpy(s, k1, dt / 2), a_x, delta_f, g);
  const VehicleState k3 = single_track_derivative(axpy(s, k2, dt / 2), a_x, delta_f, g);
  const VehicleState k4 = single_track_derivative(axpy(s, k3, dt), a_x, delta_f, g);
  VehicleState n;
  n.vx = s.vx + dt / 6 * (k1.vx + 2 * k2.vx + 2 * k3.vx + k4.vx);
  n.yaw = s.yaw + dt / 6 * (k1.yaw + 2 * k2.yaw + 2 * k3.yaw + k4.yaw);
  n.x = s.x + dt / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x);
  n.y = s.y + dt / 6 * (k1.y + 2 * k2.y + 2 * k3.y + k4.y);
  n.vx = std::clamp(n.vx, 0.0, params::kVehicle.v_phys_max);  // the model's speed bound
  return n;
}

const char* plant_disturbance_error(const PlantDisturbance& d) {
  const double v[] = {d.mass,           d.c_f,  d.c_r,          d.side_force,
                      d.side_force_arm, d.bank, d.steer_offset, d.steer_scale};
  for (double x : v) {
    if (!std::isfinite(x)) return "a disturbance value is not finite";
  }
  if (d.mass <= 0.0 || d.c_f <= 0.0 || d.c_r <= 0.0) return "mass and cornering stiffnesses must be positive";
  if (d.steer_scale <= 0.0 || d.steer_scale > 2.0) return "steer_scale must lie in (0, 2]";
  if (std::fabs(d.bank) > 0.3) return "|bank| above 0.3 rad (17 deg) is not a road";
  if (!d.compliant_tyres && (d.side_force != 0.0 || d.bank != 0.0)) {
    return "a side force or a bank needs compliant_tyres (the kinematic model has no lateral force path)";
  }
  return nullptr;
}

VehicleState single_track_derivative(const VehicleState& s, double a_x, double delta_f,
                                     const VehicleGeometry& g, const PlantDisturbance& d) {
  if (!d.compliant_tyres) return single_track_derivative(s, a_x, delta_f, g);
  const double v = std::max(0.0, s.vx);
  const double len = g.b_f + g.b_r;
  // External lateral force on the body: the side force and gravity's component on the bank.
  const double f_ext = d.side_force - d.mass * kGravity * std::sin(d.bank);
  // Axle forces F = a r + c (quasi-static balance, see plant.hpp).
  const double a_f = d.mass * v * g.b_r / len, a_r = d.mass * v * g.b_f / len;
  const double c_f = (-f_ext * g.b_r - d.side_force * d.side_force_arm) / len;
  const double c_r = (-f_ext * g.b_f + d.side_force * d.side_force_arm) / len;
  const double under = d.mass * (g.b_r / d.c_f - g.b_f / d.c_r) / len;  // K, rad/(m/s^2)
  const double r = v * (std::tan(delta_f) - c_f / d.c_f + c_r / d.c_r) / (len + under * v * v);
  const double t_f = std::tan(delta_f) - (a_f * r + c_f) / d.c_f;  // tangents of the axles' velocity
  const double t_r = -(a_r * r + c_r) / d.c_r;                     // directions in the body frame
  const double v_y = v * (g.b_r * t_f + g.b_f * t_r) / len;        // body lateral speed at the CG
  VehicleState out;
  out.vx = (v <= 0.0 && a_x < 0.0) ? 0.0 : a_x;
  out.yaw = r;
  out.x = v * std::cos(s.yaw) - v_y * std::sin(s.yaw);
  out.y = v * std::sin(s.yaw) + v_y * std::cos(s.yaw);
  return out;
}

VehicleState rk4_step(const VehicleState& s, double a_x, double delta_f, double dt, const VehicleGeometry& g,
                      const PlantDisturbance& d) {
  if (!d.compliant_tyres) return rk4_step(s, a_x, delta_f, dt, g);
  const VehicleState k1 = single_track_derivative(s, a_x, delta_f, g, d);
  const VehicleState k2 = single_track_derivative(axpy(s, k1, dt / 2), a_x, delta_f, g, d);
  const VehicleState k3 = single_track_derivative(axpy(s, k2, dt / 2), a_x, delta_f, g, d);
  const VehicleState k4 = single_track_derivative(axpy(s, k3, dt), a_x, delta_f, g, d);
  VehicleState n;
  n.vx = s.vx + dt / 6 * (k1.vx + 2 * k2.vx + 2 * k3.vx + k4.vx);
  n.yaw = s.yaw + dt / 6 * (k1.yaw + 2 * k2.yaw + 2 * k3.yaw + k4.yaw);
  n.x = s.x + dt / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x);
  n.y = s.y + dt / 6 * (k1.y + 2 * k2.y + 2 * k3.y + k4.y);
  n.vx = std::clamp(n.vx, 0.0, params::kVehicle.v_phys_max);
  return n;
}

void SteeringActuator::step(double delta_cmd, double dt, const PlantConstants& c) {
  const double target = std::clamp(delta_cmd, -c.steer_max, c.steer_max);
  const double rate = std::clamp((target - delta_) / c.steer_tau, -c.steer_rate_max, c.steer_rate_max);
  double next = delta_ + rate * dt;
  // Never step past the target (the lag's exact solution does not overshoot).
  if ((target - delta_) * (target - next) < 0.0) next = target;
  delta_ = std::clamp(next, -c.steer_max, c.steer_max);
}

void Powertrain::step(double ax_cmd, double dt, const PlantConstants& c) {
  const double target = std::clamp(ax_cmd, c.ax_min, c.ax_max);
  ax_ = target + (ax_ - target) * std::exp(-dt / c.ax_tau);  // exact first-order lag
}

void Vehicle::step_with_actuators(double delta_cmd, double ax_cmd, double dt) {
  steer.step(delta_cmd, dt);
  powertrain.step(ax_cmd, dt);
  ax_applied = powertrain.accel();
  if (state.vx <= 0.0 && ax_applied < 0.0) ax_applied = 0.0;  // standing car: brakes hold it
  if (disturbance.none()) {
    delta_applied = steer.angle();
    state = rk4_step(state, ax_applied, delta_applied, dt, geom);
    return;
  }
  delta_applied = disturbance.steer_scale * steer.angle() + disturbance.steer_offset;
  state = rk4_step(state, ax_applied, delta_applied, dt, geom, disturbance);
}

void Vehicle::step_direct(double ax, double delta, double dt) {
  ax_applied = (state.vx <= 0.0 && ax < 0.0) ? 0.0 : ax;
  delta_applied = delta;
  state = rk4_step(state, ax_applied, delta_applied, dt, geom);
}

}  // namespace hlad::sim
