// Lateral controller (firmware/steering): fixed point against the independent double reference
// (tests/reference/belcm_reference.hpp), closed loop with the fixed-point vehicle model, the weight
// bounds, the limits without wind-up and the scaling at its range ends.
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "firmware/steering/lane_path.hpp"
#include "firmware/steering/steering.hpp"
#include "firmware/vehicle/vehicle_model.hpp"
#include "tests/cmocka_cxx.hpp"
#include "tests/reference/belcm_reference.hpp"

using namespace hlad;
using reference::BelcmReference;
using steering::LateralController;
using steering::Params;

namespace {

constexpr double kDt = params::kControl.cycle_time;
constexpr double kW48 = 281474976710656.0;  // 2^48

double w48(int64_t v) {
  return static_cast<double>(v) / kW48;
}

const params::Model& model_of(int m) {
  return m == 0 ? params::kHlmA : params::kHlmB;
}

// xi_i = g_Ai - g_Pi (Eq. 21) of the fixed controller.
double xi_fixed(const LateralController& c, int i) {
  return w48(c.weights().g_A[i] - c.weights().g_P[i]);
}
double xi_ref(const BelcmReference& r, int i) {
  return r.params().eta(i) * (r.W_A()(i) - r.W_P()(i));
}

// Small deterministic generator (xorshift) and Gaussian noise for recorded input sequences.
struct Rng {
  uint64_t s = 0x9E3779B97F4A7C15ULL;
  double uniform() {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return static_cast<double>(s >> 11) / 9007199254740992.0;
  }
  double gauss() {
    const double u1 = uniform() + 1e-12;
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
};

struct Sample {
  double y, yaw, v, y_target;
};

// A recorded input sequence: the double plant under the double controller through a left and a
// right lane change with measurement noise (sigma: 2 cm, 2 mrad, 0.05 m/s).
constexpr int kRecordSteps = 3000;
void record(int m, double v0, Sample* out) {
  BelcmReference ctl(reference::belcm_ref_params(model_of(m)));
  reference::KinematicPlantRef plant;
  plant.v = v0;
  plant.y = -3.0;
  Rng rng;
  for (int k = 0; k < kRecordSteps; ++k) {
    const double t = k * kDt;
    const double target = (t >= 2.0 && t < 16.0) ? 1.0 : -3.0;
    out[k] = Sample{plant.y + 0.02 * rng.gauss(), plant.yaw + 0.002 * rng.gauss(),
                    plant.v + 0.05 * rng.gauss(), target};
    const auto o = ctl.step(out[k].y, out[k].yaw, out[k].v, out[k].y_target);
    plant.step(o.delta_f, kDt);
  }
}

steering::Inputs to_inputs(const Sample& s) {
  return steering::Inputs{Meters::from_double(s.y), Radians::from_double(s.yaw),
                          MetersPerSecond::from_double(s.v), Meters::from_double(s.y_target)};
}

}  // namespace

// ---------------------------------------------------------------- numerics of the scaling
static void test_compile_time_constants_are_exact(void** /*state*/) {
  for (int m = 0; m < 2; ++m) {
    const params::Model& pm = model_of(m);
    const Params p = m == 0 ? steering::kHlmA : steering::kHlmB;
    const double eta[3] = {pm.eta_1, pm.eta_2, pm.eta_3};
    for (int i = 0; i < 3; ++i) {
      const double e = p.eta[i].mantissa / std::ldexp(1.0, p.eta[i].shift);
      HLAD_ASSERT_NEAR(e / eta[i], 1.0, 1e-9);
      const double r = p.rate_A[i].mantissa / std::ldexp(1.0, p.rate_A[i].shift);
      HLAD_ASSERT_NEAR(r / (pm.alpha_A * eta[i] * eta[i]), 1.0, 1e-9);
      assert_true(p.eta[i].mantissa >= (1 << 30));
    }
    // Eq. 22 discretised exactly: a = exp(-dt/tau_d) at compile time.
    HLAD_ASSERT_NEAR(p.lag_gain.to_double(), 1.0 - std::exp(-kDt / pm.tau_d), 2e-9);
    HLAD_ASSERT_NEAR(p.filter_gain.to_double(), 1.0 - std::exp(-kDt / params::kSteering.tau_dtheta_f), 2e-9);
  }
  static_assert(steering::params_in_range(steering::kHlmA), "A in range");
}

// Inputs and weights at the ends of their ranges: the fixed step still agrees with the double
// reference (no product left its format), e_N and dtheta_F are clamped as documented.
static void test_scaling_holds_at_the_range_ends(void** /*state*/) {
  for (int m = 0; m < 2; ++m) {
    for (int corner = 0; corner < 4; ++corner) {
      params::Model pm = model_of(m);
      // Weights start at the upper (or lower) bound: the largest gains the learner can reach.
      const bool hi = (corner & 1) != 0;
      pm.W_A1_0 = hi ? pm.W_A1_max : pm.W_A1_min;
      pm.W_A2_0 = hi ? pm.W_A2_max : pm.W_A2_min;
      pm.W_A3_0 = hi ? pm.W_A3_max : pm.W_A3_min;
      pm.W_P1_0 = hi ? pm.W_P1_min : pm.W_P1_max;
      pm.W_P2_0 = hi ? pm.W_P2_min : pm.W_P2_max;
      pm.W_P3_0 = hi ? pm.W_P3_min : pm.W_P3_max;
      pm.W_Ath_0 = hi ? pm.W_Ath_max : pm.W_Ath_min;
      const Params p = steering::make_params(pm);
      assert_true(steering::params_in_range(p));
      LateralController c(p);
      BelcmReference r(reference::belcm_ref_params(pm));
      const double sign = (corner & 2) != 0 ? -1.0 : 1.0;
      // 60 m lateral error, yaw near -+pi, 40 m/s: e_N clamps, theta_N near its 3pi/2 bound; then
      // a yaw jump of 3 rad in one step: the raw dtheta_F (300 rad/s) clamps to dtheta_f_max.
      const Sample seq[] = {{0.0, -sign * 3.1, 40.0, sign * 60.0},  {0.0, -sign * 3.1, 40.0, sign * 60.0},
                            {0.0, sign * 0.1, 40.0, sign * 60.0},   {0.0, sign * 0.1, 0.0, sign * 60.0},
                            {-sign * 30.0, 0.0, 40.0, sign * 30.0}, {0.0, 0.0, 12.0, 0.0}};
      for (const Sample& s : seq) {
        const steering::Outputs o = c.step(to_inputs(s));
        const reference::BelcmRefOutputs e = r.step(s.y, s.yaw, s.v, s.y_target);
        HLAD_ASSERT_NEAR(o.e_n.to_double(), e.e_n, 1e-4);
        assert_true(std::fabs(o.e_n.to_double()) <= params::kSteering.e_n_max);
        HLAD_ASSERT_NEAR(o.theta_n.to_double(), e.theta_n, 1e-6);
        HLAD_ASSERT_NEAR(o.dtheta_f.to_double(), e.dtheta_f, 1e-5);
        assert_true(std::fabs(o.dtheta_f.to_double()) <= params::kSteering.dtheta_f_max);
        HLAD_ASSERT_NEAR(o.es.to_double(), e.es, 1e-3 + 1e-6 * std::fabs(e.es));
        HLAD_ASSERT_NEAR(o.delta_f_star.to_double(), e.delta_f_star, 1e-5);
        HLAD_ASSERT_NEAR(o.delta_lag.to_double(), e.delta_lag, 1e-5);
        for (int i = 0; i < 3; ++i) {
          HLAD_ASSERT_NEAR(xi_fixed(c, i), xi_ref(r, i), 1e-6 * (1.0 + std::fabs(xi_ref(r, i))));
        }
        HLAD_ASSERT_NEAR(w48(c.weights().w_th), r.W_Ath(), 1e-6);
      }
    }
  }
}

static void test_configure_refuses_parameters_outside_the_proved_ranges(void** /*state*/) {
  params::Model pm = params::kHlmA;
  pm.W_A3_max = 100.0;  // g_A3 = 30 > kGainLimit
  LateralController c(steering::kHlmB);
  assert_true(c.configure(steering::make_params(pm)) == steering::Status::kInvalidParams);
  assert_true(c.params().varpi_4 == steering::kHlmB.varpi_4);  // the old set stays
  params::Steering s = params::kSteering;
  s.e_n_max = 100.0;
  assert_true(c.configure(steering::make_params(params::kHlmA, s)) == steering::Status::kInvalidParams);
  assert_true(c.configure(steering::kHlmA) == steering::Status::kOk);
}

// ---------------------------------------------------------------- fixed against double
// Tolerances: the fixed preview angles carry atan's 1e-7 rad and Q16/Q24 input rounding; their
// finite difference turns 1e-7 rad into 1e-5 rad/s, which the far-point learner (rate
// alpha_A eta_3^2 = 0.018) integrates. Tolerances: delta* 2e-6 rad (1e-4 deg), ES 1e-3, dtheta_F
// 5e-6 rad/s, xi 1e-11 / 1e-10 / 2e-5, W_Ath 1e-5; the measured maxima (printed) are below a tenth.
static void test_fixed_learner_matches_double_step_by_step_on_recorded_sequences(void** /*state*/) {
  static Sample seq[kRecordSteps];
  for (int m = 0; m < 2; ++m) {
    for (double v0 : {12.0, 16.0}) {
      record(m, v0, seq);
      LateralController c(m == 0 ? steering::kHlmA : steering::kHlmB);
      BelcmReference r(reference::belcm_ref_params(model_of(m)));
      double e_star = 0, e_out = 0, e_es = 0, e_xi[3] = {0, 0, 0}, e_th = 0, e_dth = 0;
      for (int k = 0; k < kRecordSteps; ++k) {
        const steering::Outputs o = c.step(to_inputs(seq[k]));
        // The reference sees exactly the quantised inputs the fixed controller sees.
        const steering::Inputs q = to_inputs(seq[k]);
        const reference::BelcmRefOutputs e =
            r.step(q.y.to_double(), q.yaw.to_double(), q.v_x.to_double(), q.y_target.to_double());
        e_star = std::fmax(e_star, std::fabs(o.delta_f_star.to_double() - e.delta_f_star));
        e_out = std::fmax(e_out, std::fabs(o.delta_f.to_double() - e.delta_f));
        e_es = std::fmax(e_es, std::fabs(o.es.to_double() - e.es));
        e_dth = std::fmax(e_dth, std::fabs(o.dtheta_f.to_double() - e.dtheta_f));
        for (int i = 0; i < 3; ++i) e_xi[i] = std::fmax(e_xi[i], std::fabs(xi_fixed(c, i) - xi_ref(r, i)));
        e_th = std::fmax(e_th, std::fabs(w48(c.weights().w_th) - r.W_Ath()));
      }
      std::printf(
          "fixed vs double %s v0=%4.1f: max |d delta*| %.2e rad, |d delta_f| %.2e rad, |d ES| %.2e, "
          "|d dtheta_F| %.2e rad/s, |d xi| %.2e %.2e %.2e, |d W_Ath| %.2e\n",
          model_of(m).name, v0, e_star, e_out, e_es, e_dth, e_xi[0], e_xi[1], e_xi[2], e_th);
      assert_true(e_star <= 2e-6);
      assert_true(e_out <= 1e-6);
      assert_true(e_es <= 1e-3);
      assert_true(e_dth <= 5e-6);
      assert_true(e_xi[0] <= 1e-11 && e_xi[1] <= 1e-10 && e_xi[2] <= 2e-5);
      assert_true(e_th <= 1e-5);
    }
  }
}

// The slow channels learn at alpha eta^2 = 8e-13 (HLM-A, e_N): the fixed update must follow the
// double's drift, not round it to zero.
static void test_slow_channel_learning_is_not_rounded_to_zero(void** /*state*/) {
  static Sample seq[kRecordSteps];
  for (int m = 0; m < 2; ++m) {
    record(m, 14.0, seq);
    LateralController c(m == 0 ? steering::kHlmA : steering::kHlmB);
    BelcmReference r(reference::belcm_ref_params(model_of(m)));
    const double g0[2] = {w48(c.weights().g_A[0]), w48(c.weights().g_A[1])};
    const double p0[2] = {w48(c.weights().g_P[0]), w48(c.weights().g_P[1])};
    const double r0[2] = {r.params().eta(0) * r.W_A()(0), r.params().eta(1) * r.W_A()(1)};
    for (int k = 0; k < kRecordSteps; ++k) {
      const steering::Inputs q = to_inputs(seq[k]);
      c.step(q);
      r.step(q.y.to_double(), q.yaw.to_double(), q.v_x.to_double(), q.y_target.to_double());
    }
    for (int i = 0; i < 2; ++i) {
      const double drift_fixed = w48(c.weights().g_A[i]) - g0[i];
      const double drift_ref = r.params().eta(i) * r.W_A()(i) - r0[i];
      const double drift_p_fixed = w48(c.weights().g_P[i]) - p0[i];
      const double drift_p_ref = r.params().eta(i) * r.W_P()(i);
      std::printf("%s channel %d, 30 s: g_A drift fixed %.4e double %.4e, g_P drift fixed %.4e double %.4e\n",
                  model_of(m).name, i + 1, drift_fixed, drift_ref, drift_p_fixed, drift_p_ref);
      assert_true(std::fabs(drift_ref) > 1e-12);  // the double does learn on this channel
      HLAD_ASSERT_NEAR(drift_fixed, drift_ref, 0.02 * std::fabs(drift_ref));
      HLAD_ASSERT_NEAR(drift_p_fixed, drift_p_ref, 0.02 * std::fabs(drift_p_ref) + 1e-14);
    }
  }
}

// ---------------------------------------------------------------- wiring and limits
// alpha_A = alpha_P = 0: delta_f* = xi_1 e_N + xi_2 theta_N + xi_3 dtheta_F + W_Ath A_th (Eq. 18)
// with the initial weights, computed here from the controller's own e_N, theta_N, dtheta_F.
static void test_zero_learning_rates_reduce_to_the_fixed_preview_law(void** /*state*/) {
  static Sample seq[kRecordSteps];
  for (int m = 0; m < 2; ++m) {
    record(m, 14.0, seq);
    params::Model pm = model_of(m);
    pm.alpha_A = 0.0;
    pm.alpha_P = 0.0;
    pm.W_Ath_0 = 0.1;  // exercise the thalamus path too
    LateralController c(steering::make_params(pm));
    const double xi[3] = {pm.eta_1 * (pm.W_A1_0 - pm.W_P1_0), pm.eta_2 * (pm.W_A2_0 - pm.W_P2_0),
                          pm.eta_3 * (pm.W_A3_0 - pm.W_P3_0)};
    const steering::Weights w0 = c.weights();
    double worst = 0.0;
    for (int k = 0; k < kRecordSteps; ++k) {
      const steering::Outputs o = c.step(to_inputs(seq[k]));
      const double s[3] = {o.e_n.to_double(), o.theta_n.to_double(), o.dtheta_f.to_double()};
      const double a_th = std::fmax(pm.eta_1 * s[0], std::fmax(pm.eta_2 * s[1], pm.eta_3 * s[2]));
      const double law = xi[0] * s[0] + xi[1] * s[1] + xi[2] * s[2] + pm.W_Ath_0 * a_th;
      worst = std::fmax(worst, std::fabs(o.delta_f_star.to_double() - law));
    }
    std::printf("%s alpha = 0: max |delta* - preview law| = %.2e rad\n", pm.name, worst);
    assert_true(worst <= 1e-6);
    for (int i = 0; i < 3; ++i) {
      assert_true(c.weights().g_A[i] == w0.g_A[i] && c.weights().g_P[i] == w0.g_P[i]);
    }
    assert_true(c.weights().w_th == w0.w_th);
  }
}

// The lag is exact for a held input: a constant delta_f* gives delta*(1 - a^k) after k steps.
static void test_lag_is_the_exact_zero_order_hold_discretisation(void** /*state*/) {
  params::Model pm = params::kHlmA;
  pm.alpha_A = 0.0;
  pm.alpha_P = 0.0;
  LateralController c(steering::make_params(pm));
  const steering::Inputs in{Meters::from_double(-3.0), Radians::zero(), MetersPerSecond::from_double(12.0),
                            Meters::from_double(-2.0)};  // constant 1 m error, no motion
  double star = 0.0;
  const double a = std::exp(-kDt / pm.tau_d);
  for (int k = 1; k <= 200; ++k) {
    const steering::Outputs o = c.step(in);
    if (k == 1) star = o.delta_f_star.to_double();
    HLAD_ASSERT_NEAR(o.delta_f_star.to_double(), star, 1e-12);
    HLAD_ASSERT_NEAR(o.delta_lag.to_double(), star * (1.0 - std::pow(a, k)), 1.2e-7);
  }
  assert_true(star > 0.01);
}

// A large demand saturates the output (magnitude and rate) while the lag state and the learner
// follow exactly the run without limits (no wind-up); when the demand reverses the output leaves
// the limit in the step the unlimited lag falls below it.
static void test_limits_bound_the_output_without_wind_up(void** /*state*/) {
  params::Steering wide = params::kSteering;
  wide.delta_f_max = 1.5;
  wide.delta_f_rate_max = 1000.0;
  LateralController limited(steering::kHlmA);
  LateralController free_run(steering::make_params(params::kHlmA, wide));
  double prev = 0.0;
  bool was_saturated = false;
  int steps_saturated = 0;
  bool rejoined = false;
  double prev_before = 0.0;
  for (int k = 0; k < 600; ++k) {
    // 30 m to the left heading 1.5 rad right for 3 s at 3 m/s (delta* ~ 0.67 rad), then mirrored.
    const double target = k < 300 ? 27.0 : -33.0;
    const steering::Inputs in{Meters::from_double(-3.0), Radians::from_double(k < 300 ? -1.5 : 1.5),
                              MetersPerSecond::from_double(3.0), Meters::from_double(target)};
    const steering::Outputs o = limited.step(in);
    const steering::Outputs f = free_run.step(in);
    const double d = o.delta_f.to_double();
    assert_true(std::fabs(d) <= params::kSteering.delta_f_max + 1e-9);
    assert_true(std::fabs(d - prev) <= params::kSteering.delta_f_rate_max * kDt + 1e-7);
    prev = d;
    assert_true(o.delta_lag == f.delta_lag);
    assert_true(o.delta_f_star == f.delta_f_star);
    for (int i = 0; i < 3; ++i) assert_true(limited.weights().g_A[i] == free_run.weights().g_A[i]);
    if (std::fabs(f.delta_lag.to_double()) > params::kSteering.delta_f_max) {
      was_saturated = true;
      ++steps_saturated;
      assert_true(o.limited);
    }
    // Rejoin: in the first step the free lag is back inside the limit the output leaves it, then
    // it moves towards the lag at the full rate (or equals it): nothing held it back.
    const double step = params::kSteering.delta_f_rate_max * kDt;
    const double lag = f.delta_lag.to_double();
    if (k > 300 && lag < params::kSteering.delta_f_max) {
      if (!rejoined) {
        rejoined = true;
        assert_true(d < params::kSteering.delta_f_max);
      }
      const double moved = prev_before - d;
      assert_true(std::fabs(d - lag) < 1e-7 || std::fabs(moved - step) < 1e-7 ||
                  d <= -params::kSteering.delta_f_max + 1e-9);
    }
    prev_before = d;
  }
  std::printf("limits: %d steps with the lag beyond %.2f rad\n", steps_saturated,
              params::kSteering.delta_f_max);
  assert_true(was_saturated);
}

// ---------------------------------------------------------------- closed loop
struct LaneChange {
  double ttl;     // from the Y_N switch to crossing the middle (2 m)
  double settle;  // from the switch until |Y - Y_N| <= 0.1 m for good
  double overshoot;
  double a_lat;  // peak |v * yaw rate|
};

// Host at Y = y0 on the fixed-point vehicle model, the lane centre switched to y1 after 2 s, 15 s
// after it; Y_N follows the model's lane-change path (lane_path.hpp, as in the ECU; none: a step).
LaneChange lane_change(const Params& p, double v, double y0, double y1,
                       steering::LanePathParams path = {0U, Meters::from_int(4)}) {
  LateralController c(p);
  steering::LanePath near;
  near.configure(path);
  const vehicle::Model car;
  vehicle::State s{MetersPerSecond::from_double(v), Radians::zero(), Meters::zero(), Meters::from_double(y0)};
  const Period dt = Period::from_double(kDt);
  LaneChange r{-1.0, -1.0, 0.0, 0.0};
  const double sign = y1 > y0 ? 1.0 : -1.0;
  double entered = -1.0;
  for (int k = 0; k < 1700; ++k) {
    const double t = k * kDt;
    const bool after = t >= 2.0;
    const steering::Inputs in{s.y, s.yaw, s.v_x, near.step(Meters::from_double(after ? y1 : y0))};
    const steering::Outputs o = c.step(in);
    const vehicle::Control u{MetersPerSecond2::zero(), o.delta_f};
    const double y = s.y.to_double();
    if (after) {
      const double a_lat = std::fabs(s.v_x.to_double() * car.yaw_rate(s, u).to_double());
      r.a_lat = std::fmax(r.a_lat, a_lat);
      if (r.ttl < 0.0 && sign * (y - 0.5 * (y0 + y1)) >= 0.0) r.ttl = t - 2.0;
      r.overshoot = std::fmax(r.overshoot, sign * (y - y1));
      const bool in_band = std::fabs(y - y1) <= 0.1;
      if (in_band && entered < 0.0) entered = t - 2.0;
      if (!in_band) entered = -1.0;
    }
    s = car.step(s, u, dt);
  }
  r.settle = entered;
  return r;
}

static void test_lane_change_settles_within_iso_11270_for_both_models(void** /*state*/) {
  for (double v : {12.0, 14.0, 16.0}) {
    LaneChange r[2][2];
    for (int m = 0; m < 2; ++m) {
      for (int dir = 0; dir < 2; ++dir) {
        const Params& p = m == 0 ? steering::kHlmA : steering::kHlmB;
        const steering::LanePathParams path = steering::make_lane_path_params(model_of(m));
        r[m][dir] = dir == 0 ? lane_change(p, v, -3.0, 1.0, path) : lane_change(p, v, 1.0, -3.0, path);
        const LaneChange& x = r[m][dir];
        std::printf(
            "closed loop %s v=%4.1f m/s %s: TTL-like (to 2 m) %.2f s, settling (0.1 m) %.2f s, "
            "overshoot %.3f m, peak lateral acceleration %.2f m/s^2\n",
            model_of(m).name, v, dir == 0 ? "left " : "right", x.ttl, x.settle, x.overshoot, x.a_lat);
        assert_true(x.settle > 0.0);
        assert_true(x.settle <= 12.0);
        assert_true(x.overshoot <= 0.3);
        assert_true(x.a_lat <= 3.0);  // ISO 11270
        assert_true(x.ttl >= 1.5);    // not a 1.5 s manoeuvre
      }
    }
    for (int dir = 0; dir < 2; ++dir) {
      // The paper's finding: HLM-B completes the lane change faster than HLM-A.
      assert_true(r[1][dir].settle < r[0][dir].settle);
      assert_true(r[1][dir].ttl < r[0][dir].ttl);
    }
  }
}

// Every corner of the weight box (learning off) is still a lane change inside the limits: the
// bounds are the envelope the learner may reach.
static void test_every_corner_of_the_weight_bounds_is_a_safe_preview_law(void** /*state*/) {
  double worst_over = 0.0, worst_alat = 0.0, worst_settle = 0.0;
  for (int m = 0; m < 2; ++m) {
    for (int mask = 0; mask < 16; ++mask) {
      params::Model pm = model_of(m);
      pm.alpha_A = 0.0;
      pm.alpha_P = 0.0;
      // xi_i at its smallest (A at min, P at max) or largest (A at max, P at min).
      const auto pick = [&](int bit, double& wa, double& wp, double amin, double amax, double pmin,
                            double pmax) {
        wa = (mask & bit) ? amax : amin;
        wp = (mask & bit) ? pmin : pmax;
      };
      pick(1, pm.W_A1_0, pm.W_P1_0, pm.W_A1_min, pm.W_A1_max, pm.W_P1_min, pm.W_P1_max);
      pick(2, pm.W_A2_0, pm.W_P2_0, pm.W_A2_min, pm.W_A2_max, pm.W_P2_min, pm.W_P2_max);
      pick(4, pm.W_A3_0, pm.W_P3_0, pm.W_A3_min, pm.W_A3_max, pm.W_P3_min, pm.W_P3_max);
      pm.W_Ath_0 = (mask & 8) ? pm.W_Ath_max : pm.W_Ath_min;
      const Params p = steering::make_params(pm);
      for (double v : {12.0, 16.0}) {
        for (int dir = 0; dir < 2; ++dir) {
          const LaneChange x = dir == 0 ? lane_change(p, v, -3.0, 1.0) : lane_change(p, v, 1.0, -3.0);
          worst_over = std::fmax(worst_over, x.overshoot);
          worst_alat = std::fmax(worst_alat, x.a_lat);
          worst_settle = std::fmax(worst_settle, x.settle);
          assert_true(x.settle > 0.0 && x.overshoot <= 0.3 && x.a_lat <= 3.0);
        }
      }
    }
  }
  std::printf(
      "weight-box corners: worst overshoot %.3f m, peak lateral acceleration %.2f m/s^2, settling %.2f s\n",
      worst_over, worst_alat, worst_settle);
}

// 60 s closed loop with noisy measurements and a lane change every 15 s: every weight stays inside
// its bounds at every step (and the far-point channel, which learns fast, does reach them).
static void test_belcm_weights_stay_bounded_over_60_s_with_noisy_inputs(void** /*state*/) {
  for (int m = 0; m < 2; ++m) {
    const Params& p = m == 0 ? steering::kHlmA : steering::kHlmB;
    LateralController c(p);
    const vehicle::Model car;
    vehicle::State s{MetersPerSecond::from_double(14.0), Radians::zero(), Meters::zero(),
                     Meters::from_double(-3.0)};
    const Period dt = Period::from_double(kDt);
    Rng rng;
    bool touched = false;
    double y_min = 1e9, y_max = -1e9;
    for (int k = 0; k < 6000; ++k) {
      const double t = k * kDt;
      const double target = (static_cast<int>(t / 15.0) % 2) == 0 ? -3.0 : 1.0;
      const steering::Inputs in{
          s.y + Meters::from_double(0.05 * rng.gauss()), s.yaw + Radians::from_double(0.005 * rng.gauss()),
          s.v_x + MetersPerSecond::from_double(0.1 * rng.gauss()), Meters::from_double(target)};
      const steering::Outputs o = c.step(in);
      const steering::Weights& w = c.weights();
      for (int i = 0; i < 3; ++i) {
        assert_true(w.g_A[i] >= p.g_A_min[i] && w.g_A[i] <= p.g_A_max[i]);
        assert_true(w.g_P[i] >= p.g_P_min[i] && w.g_P[i] <= p.g_P_max[i]);
      }
      assert_true(w.w_th >= p.w_th_min && w.w_th <= p.w_th_max);
      touched = touched || w.g_A[2] == p.g_A_min[2] || w.g_A[2] == p.g_A_max[2];
      s = car.step(s, vehicle::Control{MetersPerSecond2::zero(), o.delta_f}, dt);
      if (t > 10.0) {
        y_min = std::fmin(y_min, s.y.to_double());
        y_max = std::fmax(y_max, s.y.to_double());
      }
    }
    std::printf(
        "%s 60 s noisy run: weights inside bounds, Y in [%.2f, %.2f] m, xi = %.4f %.4f %.4f, W_Ath %.4f\n",
        model_of(m).name, y_min, y_max, xi_fixed(c, 0), xi_fixed(c, 1), xi_fixed(c, 2),
        w48(c.weights().w_th));
    assert_true(touched);
    assert_true(y_min > -4.0 && y_max < 2.0);  // still on the road, inside the lanes
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_compile_time_constants_are_exact),
      cmocka_unit_test(test_scaling_holds_at_the_range_ends),
      cmocka_unit_test(test_configure_refuses_parameters_outside_the_proved_ranges),
      cmocka_unit_test(test_fixed_learner_matches_double_step_by_step_on_recorded_sequences),
      cmocka_unit_test(test_slow_channel_learning_is_not_rounded_to_zero),
      cmocka_unit_test(test_zero_learning_rates_reduce_to_the_fixed_preview_law),
      cmocka_unit_test(test_lag_is_the_exact_zero_order_hold_discretisation),
      cmocka_unit_test(test_limits_bound_the_output_without_wind_up),
      cmocka_unit_test(test_lane_change_settles_within_iso_11270_for_both_models),
      cmocka_unit_test(test_every_corner_of_the_weight_bounds_is_a_safe_preview_law),
      cmocka_unit_test(test_belcm_weights_stay_bounded_over_60_s_with_noisy_inputs),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
