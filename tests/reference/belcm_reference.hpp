// Independent double-precision reference of the human-like lateral controller (paper
// Eq. 5-22, Algorithm 1): two-point preview on a straight road or on the lane's curve
// (docs/model.md, "Road geometry": the curve's slip in phi, the tangent point or the clothoid's
// far point, the far point's rate on measurement with today's curve, the kinematic angle
// atan(L kappa) after the lag), the BELCM learner, the neuromuscular lag and the output limits.
// It follows the paper and docs/model.md, not the
// fixed-point code: it keeps the paper's weights W (not the firmware's eta-scaled gains), uses
// Eigen vectors for the three stimulus channels and std:: maths in double.
// Both learning rules of docs/model.md ("Steering: two-point preview and BELCM", [steering]
// learn_design): Table IV's as written, and the normalised rule (SI_i = s_i / si_ref_i, ES the
// learn_target-fold initial near-point law, the errors over 1 + |SI|^2, alpha = dt / learn_tau,
// learning after Y_N has been still for learn_hold, the far point and W_Ath frozen, W_Ai - W_Pi
// projected onto [1, learn_box] x its initial value through W_Pi, the learned part of delta_f*
// limited to +-learn_trim_max, the learned part seeing e_N and theta_N along the direction of
// travel: Y_N - Y - tau_N (v_x phi + slip), the slip the low-passed (learn_crab_tau) dY/dt - v_x phi
// bounded to +-learn_crab_max v_x, theta_N less the crab slip / v_x).
// It reproduces the firmware's documented choices (firmware/steering/steering.hpp):
//   - derivative of theta_F "on measurement": the previous far-point angle is re-evaluated with the
//     current Y_N, so a switch of Y_N gives no derivative kick; yaw differences are wrapped;
//   - the raw finite difference is clamped to +-dtheta_f_max, then low-pass filtered (ZOH, tau);
//   - range guards: e_N clamped to +-e_n_max, preview speed at least v_x_min_preview,
//     delta_f* clamped to +-delta_star_max before the lag;
//   - Algorithm 1 order: SI and ES (ES with the previous lag output), the learning rules with the
//     outputs A, P of the old weights, clamp the weights, then delta_f* from the new weights;
//   - the lag 1/(1 + tau_d s) as y_k = a y_{k-1} + (1 - a) u_k, a = exp(-dt/tau_d);
//   - the limits (|delta_f| <= delta_f_max, then the rate limit) act on the output only: the lag
//     state and ES use the unlimited lag output.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "hlad/params.hpp"

namespace hlad::reference {

struct BelcmRefParams {
  Eigen::Vector3d eta;                                // Eq. 16 channel weights [1/m, 1/rad, s/rad]
  Eigen::Vector4d varpi;                              // Eq. 17 ES weights
  Eigen::Vector3d alpha_A = Eigen::Vector3d::Zero();  // Eq. 9 per channel
  Eigen::Vector3d alpha_P = Eigen::Vector3d::Zero();  // Eq. 12 per channel
  double alpha_th = 0.0;                              // Eq. 9 with A_th
  bool normalised = false;                            // errors over 1 + |SI|^2 (|SI_i| <= 8)
  bool course = false;                                // the learned part on the direction of travel
  double tau_crab = 1.0;
  double crab_speed_max = 50.0;
  double crab_max = 0.15;
  int hold_steps = 0;              // learn after Y_N still this many steps
  Eigen::Vector3d xi_min, xi_max;  // W_A - W_P in paper units (times eta: xi)
  Eigen::Vector3d W_base;          // the initial law's W_A (trim reference)
  double trim_max = 1e9;
  double tau_N = 0.6;
  double tau_F = 2.0;
  double tau_d = 0.2;
  double tau_dtheta = 0.1;
  double dt = 0.01;
  Eigen::Vector3d W_A0, W_P0;
  double W_Ath0 = 0.0;
  Eigen::Vector3d W_A_min, W_A_max, W_P_min, W_P_max;
  double W_Ath_min = 0.0;
  double W_Ath_max = 0.0;
  double delta_max = 0.5;
  double rate_max = 0.4;
  double e_n_max = 20.0;
  double dtheta_max = 10.0;
  double delta_star_max = 1.5;
  double v_min = 1.0;
  double b_r = params::kVehicle.b_r;                               // m, the curve's slip tan beta = b_r kappa
  double wheelbase = params::kVehicle.b_f + params::kVehicle.b_r;  // m, the curve's steering angle
};

// The lane's curve at the car (SI units): curvature (1/m, left +), its rate along the lane (1/m^2,
// the clothoid's c3) and the CG's distance to the lane's inner edge (m). Zero: the straight road.
struct RoadCurveRef {
  double kappa = 0.0;
  double kappa_rate = 0.0;
  double inner_edge = 0.0;
};

inline BelcmRefParams belcm_ref_params(const params::Model& m,
                                       const params::Steering& s = params::kSteering) {
  BelcmRefParams p;
  p.eta << m.eta_1, m.eta_2, m.eta_3;
  p.varpi << m.varpi_1, m.varpi_2, m.varpi_3, m.varpi_4;
  p.alpha_A.setConstant(m.alpha_A);
  p.alpha_P.setConstant(m.alpha_P);
  p.alpha_th = m.alpha_A;
  p.tau_N = m.tau_N;
  p.tau_F = m.tau_F;
  p.tau_d = m.tau_d;
  p.tau_dtheta = s.tau_dtheta_f;
  p.dt = params::kControl.cycle_time;
  p.W_A0 << m.W_A1_0, m.W_A2_0, m.W_A3_0;
  p.W_P0 << m.W_P1_0, m.W_P2_0, m.W_P3_0;
  p.W_Ath0 = m.W_Ath_0;
  p.W_A_min << m.W_A1_min, m.W_A2_min, m.W_A3_min;
  p.W_A_max << m.W_A1_max, m.W_A2_max, m.W_A3_max;
  p.W_P_min << m.W_P1_min, m.W_P2_min, m.W_P3_min;
  p.W_P_max << m.W_P1_max, m.W_P2_max, m.W_P3_max;
  p.W_Ath_min = m.W_Ath_min;
  p.W_Ath_max = m.W_Ath_max;
  p.delta_max = s.delta_f_max;
  p.rate_max = s.delta_f_rate_max;
  p.e_n_max = s.e_n_max;
  p.dtheta_max = s.dtheta_f_max;
  p.delta_star_max = s.delta_star_max;
  p.v_min = s.v_x_min_preview;
  p.xi_min = p.W_A_min - p.W_P_max;  // Table IV: the box alone bounds the law
  p.xi_max = p.W_A_max - p.W_P_min;
  p.W_base = p.W_A0;
  if (s.learn_design < 0.5) return p;
  // The normalised rule: the same initial law (the calibrated gains eta_i W_Ai_0 of the file, in
  // Table IV's eta) written in the normalised stimuli, W = gain / eta_new.
  const Eigen::Vector3d gain0 = p.eta.cwiseProduct(p.W_A0);
  p.eta << 1.0 / s.si_ref_1, 1.0 / s.si_ref_2, 1.0 / s.si_ref_3;
  p.W_A0 = gain0.cwiseQuotient(p.eta);
  p.W_P0.setZero();
  p.W_Ath0 = 0.0;
  const Eigen::Vector3d ratio_target(s.learn_target, s.learn_target, 1.0);
  const Eigen::Vector3d ratio_box(s.learn_box, s.learn_box, 1.0);
  p.varpi.head<3>() = ratio_target.cwiseProduct(gain0);  // ES = the stiffer near-point law
  p.varpi(3) = 0.0;
  const double a = p.dt / s.learn_tau;
  p.alpha_A << a, a, 0.0;
  p.alpha_P << a, a, 0.0;
  p.alpha_th = 0.0;
  p.W_A_min = p.W_A0;
  p.W_A_max = ratio_box.cwiseProduct(p.W_A0);
  p.W_P_max = (ratio_box - Eigen::Vector3d::Ones()).cwiseProduct(p.W_A0);
  p.W_P_min = -p.W_P_max;
  p.W_Ath_min = p.W_Ath_max = 0.0;
  p.xi_min = p.W_A0;
  p.xi_max = ratio_box.cwiseProduct(p.W_A0);
  p.W_base = p.W_A0;
  p.normalised = true;
  p.course = true;
  p.tau_crab = s.learn_crab_tau;
  p.crab_speed_max = s.learn_crab_speed_max;
  p.crab_max = s.learn_crab_max;
  p.hold_steps = static_cast<int>(std::lround(s.learn_hold / p.dt));
  p.trim_max = s.learn_trim_max;
  return p;
}

struct BelcmRefOutputs {
  double delta_f = 0.0;       // limited output to the vehicle
  double delta_lag = 0.0;     // unlimited lag output (Eq. 22)
  double delta_f_star = 0.0;  // Eq. 18
  double trim = 0.0;          // delta_f* minus the initial law
  bool learning = false;
  double e_n = 0.0;
  double theta_n = 0.0;
  double theta_f = 0.0;
  double dtheta_f = 0.0;
  double es = 0.0;
  double crab = 0.0;
};

class BelcmReference {
 public:
  explicit BelcmReference(const BelcmRefParams& p) : p_(p) { reset(); }

  void reset() {
    W_A_ = p_.W_A0;
    W_P_ = p_.W_P0;
    W_Ath_ = p_.W_Ath0;
    lag_ = 0.0;
    out_ = 0.0;
    dtheta_ = 0.0;
    slip_ = 0.0;
    have_prev_ = false;
    still_ = 0;
  }

  static double wrap(double a) {
    const double two_pi = 2.0 * M_PI;
    a = std::fmod(a + M_PI, two_pi);
    if (a < 0.0) a += two_pi;
    return a - M_PI;
  }

  // The far point's angle to the lane's tangent from a CG `edge` inside the inner edge, preview
  // length L: the tangent point (Eq. 15, arccos((R - edge) / R) towards the inside) when it is nearer
  // than the centre line's point at L on the clothoid, which lies kappa L^2 / 2 + c3 L^3 / 6 off the
  // tangent; on a lane straight at the car only the clothoid's point.
  static double far_curve(const RoadCurveRef& c, double edge, double L) {
    const double centre = std::atan((c.kappa * L * L / 2.0 + c.kappa_rate * L * L * L / 6.0) / L);
    if (c.kappa == 0.0) return centre;
    const double R = 1.0 / std::fabs(c.kappa);
    const double tangent = edge <= 0.0 ? 0.0 : (edge >= R ? M_PI / 2.0 : std::acos((R - edge) / R));
    const double signed_tangent = c.kappa > 0.0 ? tangent : -tangent;
    return std::fabs(signed_tangent) < std::fabs(centre) ? signed_tangent : centre;
  }

  BelcmRefOutputs step(double y, double yaw, double v_x, double y_target, const RoadCurveRef& curve_in = {}) {
    BelcmRefOutputs o;
    // The curve inputs within the controller's documented ranges (firmware/steering: the bus's
    // curvature +-16.384 1/km and rate +-1024 1/km^2, the CG 0..10 m from the inner edge); beyond
    // them a value acts as the bound (a CG past its lane's inner edge as at the edge).
    RoadCurveRef road = curve_in;
    road.kappa = std::clamp(road.kappa, -16.384e-3, 16.384e-3);
    road.kappa_rate = std::clamp(road.kappa_rate, -1024e-6, 1024e-6);
    road.inner_edge = std::clamp(road.inner_edge, 0.0, 10.0);
    const bool curve = road.kappa != 0.0 || road.kappa_rate != 0.0;
    // On a curve phi is the velocity's heading in the road frame: the body's yaw plus the slip.
    const double phi = wrap(yaw) + (road.kappa != 0.0 ? std::atan(p_.b_r * road.kappa) : 0.0);
    const double v = std::max(v_x, p_.v_min);
    const double dy = y_target - y;
    o.e_n = std::clamp(dy - p_.tau_N * v * phi, -p_.e_n_max, p_.e_n_max);  // Eq. 13
    o.theta_n = std::atan(dy / (p_.tau_N * v)) - phi;                      // Eq. 14
    const double far_now =
        std::atan(dy / (p_.tau_F * v)) + (curve ? far_curve(road, road.inner_edge, p_.tau_F * v) : 0.0);
    o.theta_f = far_now - phi;  // far point on the centre line, or the tangent point
    if (have_prev_) {
      // On measurement: the previous CG and preview length with today's Y_N and lane curve; the
      // previous CG's edge distance is the one measured then, or (Y_N moved, and the edge with it)
      // today's edge plus the CG's move away from it.
      const double toward_inside = road.kappa > 0.0 ? y - y_prev_ : y_prev_ - y;
      const double edge_then =
          y_target == target_prev_ ? edge_prev_ : std::clamp(road.inner_edge + toward_inside, 0.0, 10.0);
      const double far_prev = std::atan((y_target - y_prev_) / (p_.tau_F * v_prev_)) +
                              (curve ? far_curve(road, edge_then, p_.tau_F * v_prev_) : 0.0);
      const double raw = ((far_now - far_prev) - wrap(phi - phi_prev_)) / p_.dt;
      const double b = std::exp(-p_.dt / p_.tau_dtheta);
      dtheta_ = b * dtheta_ + (1.0 - b) * std::clamp(raw, -p_.dtheta_max, p_.dtheta_max);
      if (p_.course) {
        // Lateral speed over the step (dY/dt) beside the yaw's halfway through it, low-passed.
        const double slip = (y - y_prev_) / p_.dt - v * (phi_prev_ + 0.5 * wrap(phi - phi_prev_));
        const double c = std::exp(-p_.dt / p_.tau_crab);
        slip_ = c * slip_ + (1.0 - c) * std::clamp(slip, -p_.crab_speed_max, p_.crab_speed_max);
      }
    }
    still_ = (!have_prev_ || y_target != target_prev_) ? 0 : std::min(still_ + 1, p_.hold_steps);
    have_prev_ = true;
    y_prev_ = y;
    phi_prev_ = phi;
    v_prev_ = v;
    target_prev_ = y_target;
    edge_prev_ = road.inner_edge;
    o.dtheta_f = dtheta_;
    const double slip = p_.course ? std::clamp(slip_, -p_.crab_max * v, p_.crab_max * v) : 0.0;
    const double crab = slip / v;  // small angles, as Eq. 13's v_x phi
    o.crab = crab;

    const Eigen::Vector3d s(o.e_n, o.theta_n, o.dtheta_f);
    // The learned part's stimuli: the near point seen along the direction of travel.
    const Eigen::Vector3d s_l(std::clamp(dy - p_.tau_N * (v * phi + slip), -p_.e_n_max, p_.e_n_max),
                              o.theta_n - crab, o.dtheta_f);
    const Eigen::Vector3d si = p_.eta.cwiseProduct(s_l);  // Eq. 16
    const Eigen::Vector3d si_yaw = p_.eta.cwiseProduct(s);
    const double a_th = si.maxCoeff();                                   // Eq. 5
    const double a_sum = W_A_.dot(si);                                   // sum A_i, Eq. 7-8
    const double a = W_Ath_ * a_th + a_sum;                              // A with W_Ath
    const double pfc = W_P_.dot(si);                                     // P, Eq. 10-11
    o.es = p_.varpi.dot(Eigen::Vector4d(s_l(0), s_l(1), s_l(2), lag_));  // Eq. 17

    o.learning = still_ >= p_.hold_steps;
    if (o.learning) {
      // The normalised LMS divides both errors by 1 + |SI|^2 (each |SI_i| taken at most 8).
      const double n = p_.normalised ? 1.0 / (1.0 + si.cwiseMax(-8.0).cwiseMin(8.0).squaredNorm()) : 1.0;
      const double reward = std::max(0.0, o.es - a) * n;  // Eq. 9
      W_A_ += p_.alpha_A.cwiseProduct(si) * reward;
      W_Ath_ += p_.alpha_th * reward * a_th;
      W_P_ += p_.alpha_P.cwiseProduct(si) * ((a_sum - pfc - o.es) * n);  // Eq. 12
      W_A_ = W_A_.cwiseMax(p_.W_A_min).cwiseMin(p_.W_A_max);
      W_P_ = W_P_.cwiseMax(p_.W_P_min).cwiseMin(p_.W_P_max);
      W_P_ = W_P_.cwiseMax(W_A_ - p_.xi_max).cwiseMin(W_A_ - p_.xi_min);  // the law's projection
      W_Ath_ = std::clamp(W_Ath_, p_.W_Ath_min, p_.W_Ath_max);
    }

    const double base = p_.W_base.dot(si_yaw);  // the initial law on the yaw (Eq. 13-14)
    const double star = W_Ath_ * si.maxCoeff() + (W_A_ - W_P_ - p_.W_base).dot(si) + base;  // Eq. 18
    o.trim = std::clamp(star - base, -p_.trim_max, p_.trim_max);
    o.delta_f_star = std::clamp(base + o.trim, -p_.delta_star_max, p_.delta_star_max);
    const double lag_a = std::exp(-p_.dt / p_.tau_d);  // Eq. 22, exact for a held input
    lag_ = lag_a * lag_ + (1.0 - lag_a) * o.delta_f_star;
    o.delta_lag = lag_;
    // The curve's kinematic steering angle, tan delta = L kappa, outside the brain.
    const double feed_forward = road.kappa != 0.0 ? std::atan(p_.wheelbase * road.kappa) : 0.0;
    const double limited = std::clamp(lag_ + feed_forward, -p_.delta_max, p_.delta_max);
    const double step_max = p_.rate_max * p_.dt;
    out_ = std::clamp(limited, out_ - step_max, out_ + step_max);
    o.delta_f = out_;
    return o;
  }

  const Eigen::Vector3d& W_A() const { return W_A_; }
  const Eigen::Vector3d& W_P() const { return W_P_; }
  double W_Ath() const { return W_Ath_; }
  const BelcmRefParams& params() const { return p_; }

 private:
  BelcmRefParams p_;
  Eigen::Vector3d W_A_, W_P_;
  double W_Ath_ = 0.0;
  double lag_ = 0.0;
  double out_ = 0.0;
  double dtheta_ = 0.0;
  double slip_ = 0.0;  // m/s, the low-passed dY/dt - v_x phi
  bool have_prev_ = false;
  double y_prev_ = 0.0;
  double phi_prev_ = 0.0;
  double v_prev_ = 1.0;
  double target_prev_ = 0.0;
  double edge_prev_ = 0.0;
  int still_ = 0;
};

// Double kinematic single-track plant (Eq. 1-4), RK4; for closed-loop reference runs.
struct KinematicPlantRef {
  double b_f = params::kVehicle.b_f;
  double b_r = params::kVehicle.b_r;
  double v = 0.0, yaw = 0.0, x = 0.0, y = 0.0;
  double steer_offset = 0.0;  // rad added to the commanded angle (a misaligned steering)
  void deriv(const double s[4], double delta, double d[4]) const {
    const double tb = b_r / (b_f + b_r) * std::tan(delta + steer_offset);
    const double beta = std::atan(tb);
    d[0] = 0.0;
    d[1] = s[0] * tb / b_r;
    d[2] = s[0] * std::cos(s[1] + beta) / std::cos(beta);
    d[3] = s[0] * std::sin(s[1] + beta) / std::cos(beta);
  }
  double yaw_rate(double delta) const {
    return v * (b_r / (b_f + b_r) * std::tan(delta + steer_offset)) / b_r;
  }
  void step(double delta, double h) {
    double s[4] = {v, yaw, x, y}, k1[4], k2[4], k3[4], k4[4], t[4];
    deriv(s, delta, k1);
    for (int i = 0; i < 4; ++i) t[i] = s[i] + 0.5 * h * k1[i];
    deriv(t, delta, k2);
    for (int i = 0; i < 4; ++i) t[i] = s[i] + 0.5 * h * k2[i];
    deriv(t, delta, k3);
    for (int i = 0; i < 4; ++i) t[i] = s[i] + h * k3[i];
    deriv(t, delta, k4);
    for (int i = 0; i < 4; ++i) s[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    v = s[0];
    yaw = s[1];
    x = s[2];
    y = s[3];
  }
};

}  // namespace hlad::reference
