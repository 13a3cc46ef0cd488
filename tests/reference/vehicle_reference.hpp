// Independent double-precision reference of the single-track kinematic model (paper Eq. 1-4),
// written from the paper's equations with Eigen, not from the fixed-point code: it keeps beta and
// the heading phi + beta explicitly. Two integrators: RK4 (the plant's) and Heun (the firmware's),
// so the fixed-point step can be compared with the double step of the same integrator.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace hlad::reference {

struct VehicleRef {
  double b_f = 1.2;
  double b_r = 1.6;
  double v_max = 40.0;

  using State = Eigen::Vector4d;  // [v_x, phi, X, Y]

  // F(x, u) of Eq. 2 with beta (Eq. 3) and heading phi + beta (Eq. 4).
  State derivative(const State& x, double a_x, double delta_f) const {
    const double beta = std::atan(b_r / (b_f + b_r) * std::tan(delta_f));
    const double heading = x(1) + beta;
    State d;
    d << a_x, x(0) * std::tan(beta) / b_r, x(0) * std::cos(heading) / std::cos(beta),
        x(0) * std::sin(heading) / std::cos(beta);
    return d;
  }

  double clamp_v(double v) const { return std::clamp(v, 0.0, v_max); }

  State rk4(const State& x, double a_x, double delta_f, double dt) const {
    const State k1 = derivative(x, a_x, delta_f);
    const State k2 = derivative(x + 0.5 * dt * k1, a_x, delta_f);
    const State k3 = derivative(x + 0.5 * dt * k2, a_x, delta_f);
    const State k4 = derivative(x + dt * k3, a_x, delta_f);
    State next = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    next(0) = clamp_v(next(0));
    return next;
  }

  // Heun with the speed clamped in the predictor, as the firmware's model clamps v_x.
  State heun(const State& x, double a_x, double delta_f, double dt) const {
    const State k1 = derivative(x, a_x, delta_f);
    State pred = x + dt * k1;
    pred(0) = clamp_v(pred(0));
    const State k2 = derivative(pred, a_x, delta_f);
    State next = x + 0.5 * dt * (k1 + k2);
    next(0) = pred(0);
    return next;
  }
};

}  // namespace hlad::reference
