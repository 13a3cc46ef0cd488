// Lateral controller (firmware/steering): fixed point against the independent double reference
// (tests/reference/belcm_reference.hpp) for both learning rules (the shipped normalised rule and
// Table IV's), closed loop with the fixed-point vehicle model, the weight bounds, the learning
// gate, the limits without wind-up and the scaling at its range ends.
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "firmware/steering/lane_path.hpp"
#include "firmware/steering/steering.hpp"
#include "firmware/vehicle/vehicle_model.hpp"
#include "tests/cmocka_cxx.hpp"
#include "tests/noise.hpp"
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

// The two learning rules: the shipped [steering] and the same with Table IV's rule.
constexpr params::Steering table_iv() {
  params::Steering s = params::kSteering;
  s.learn_design = 0.0;
  return s;
}
constexpr params::Steering kTableIV = table_iv();
const params::Steering& rule_of(int r) {
  return r == 0 ? params::kSteering : kTableIV;
}
const char* rule_name(int r) {
  return r == 0 ? "normalised" : "Table IV";
}

// xi_i = g_Ai - g_Pi (Eq. 21) of the fixed controller.
double xi_fixed(const LateralController& c, int i) {
  return w48(c.weights().g_A[i] - c.weights().g_P[i]);
}
double xi_ref(const BelcmReference& r, int i) {
  return r.params().eta(i) * (r.W_A()(i) - r.W_P()(i));
}

// Small deterministic generator (xorshift) and Gaussian noise for recorded input sequences.
using Rng = hlad::test::Noise;

struct Sample {
  double y, yaw, v, y_target;
};

// A recorded input sequence: the double plant under the double controller through a left and a
// right lane change with measurement noise (sigma: 2 cm, 2 mrad, 0.05 m/s); `offset` misaligns
// the plant's steering (rad), so that the normalised rule has a persistent error to learn from.
constexpr int kRecordSteps = 3000;
void record(int m, const params::Steering& rule, double v0, double offset, Sample* out) {
  BelcmReference ctl(reference::belcm_ref_params(model_of(m), rule));
  reference::KinematicPlantRef plant;
  plant.v = v0;
  plant.y = -3.0;
  plant.steer_offset = offset;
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

// Start both controllers at a corner of the reachable law: every channel whose bit of `mask` is
// set at its largest xi (g_A at its maximum, g_P as low as the box and the law's projection let
// it), the others at their smallest; W_Ath at its upper (bit 3) or lower bound. The reference gets
// the same start in its own weights (W = g / eta).
void start_at_corner(Params* p, reference::BelcmRefParams* r, int mask) {
  for (int i = 0; i < steering::kChannels; ++i) {
    const bool hi = (mask & (1 << i)) != 0;
    p->g_A0[i] = hi ? p->g_A_max[i] : p->g_A_min[i];
    const int64_t lo_p =
        p->g_A0[i] - p->xi_max[i] > p->g_P_min[i] ? p->g_A0[i] - p->xi_max[i] : p->g_P_min[i];
    const int64_t hi_p =
        p->g_A0[i] - p->xi_min[i] < p->g_P_max[i] ? p->g_A0[i] - p->xi_min[i] : p->g_P_max[i];
    p->g_P0[i] = hi ? lo_p : hi_p;
    if (r != nullptr) {
      r->W_A0(i) = w48(p->g_A0[i]) / r->eta(i);
      r->W_P0(i) = w48(p->g_P0[i]) / r->eta(i);
    }
  }
  p->w_th0 = (mask & 8) != 0 ? p->w_th_max : p->w_th_min;
  if (r != nullptr) r->W_Ath0 = w48(p->w_th0);
}

}  // namespace

// ---------------------------------------------------------------- numerics of the scaling
// The folded constants against the reference's own derivation of the rule's eta and rates.
static void test_compile_time_constants_are_exact(void** /*state*/) {
  for (int rule = 0; rule < 2; ++rule) {
    for (int m = 0; m < 2; ++m) {
      const params::Model& pm = model_of(m);
      const Params p = steering::make_params(pm, rule_of(rule));
      const reference::BelcmRefParams r = reference::belcm_ref_params(pm, rule_of(rule));
      for (int i = 0; i < 3; ++i) {
        const double e = p.eta[i].mantissa / std::ldexp(1.0, p.eta[i].shift);
        HLAD_ASSERT_NEAR(e / r.eta(i), 1.0, 1e-9);
        assert_true(p.eta[i].mantissa >= (1 << 30));
        const double want_a = r.alpha_A(i) * r.eta(i) * r.eta(i);
        const double ra = p.rate_A[i].mantissa / std::ldexp(1.0, p.rate_A[i].shift);
        if (want_a == 0.0) {
          assert_true(p.rate_A[i].mantissa == 0);
        } else {
          HLAD_ASSERT_NEAR(ra / want_a, 1.0, 1e-9);
        }
        HLAD_ASSERT_NEAR(w48(p.es_w[i]), r.varpi(i), 1e-14 + 1e-12 * std::fabs(r.varpi(i)));
      }
      HLAD_ASSERT_NEAR(w48(p.es_w_lag), r.varpi(3), 1e-12 * std::fabs(r.varpi(3)) + 1e-14);
      assert_true(p.normalised == r.normalised);
      assert_true(static_cast<int>(p.hold_cycles) == r.hold_steps);
      // Eq. 22 discretised exactly: a = exp(-dt/tau_d) at compile time.
      HLAD_ASSERT_NEAR(p.lag_gain.to_double(), 1.0 - std::exp(-kDt / pm.tau_d), 2e-9);
      HLAD_ASSERT_NEAR(p.filter_gain.to_double(), 1.0 - std::exp(-kDt / params::kSteering.tau_dtheta_f),
                       2e-9);
      assert_true(steering::params_in_range(p));
    }
  }
  static_assert(steering::params_in_range(steering::kHlmA), "A in range");
  static_assert(steering::design_of(params::kSteering) == steering::Design::kNormalised, "shipped rule");
}

// Inputs and weights at the ends of their ranges: the fixed step still agrees with the double
// reference (no product left its format), e_N and dtheta_F are clamped as documented.
static void test_scaling_holds_at_the_range_ends(void** /*state*/) {
  for (int rule = 0; rule < 2; ++rule) {
    for (int m = 0; m < 2; ++m) {
      for (int corner = 0; corner < 4; ++corner) {
        Params p = steering::make_params(model_of(m), rule_of(rule));
        reference::BelcmRefParams rp = reference::belcm_ref_params(model_of(m), rule_of(rule));
        // Weights start at the upper (or lower) corner: the largest gains the learner can reach.
        start_at_corner(&p, &rp, (corner & 1) != 0 ? 15 : 0);
        assert_true(steering::params_in_range(p));
        LateralController c(p);
        BelcmReference r(rp);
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
          HLAD_ASSERT_NEAR(o.trim.to_double(), e.trim, 1e-5);
          HLAD_ASSERT_NEAR(o.delta_lag.to_double(), e.delta_lag, 1e-5);
          for (int i = 0; i < 3; ++i) {
            HLAD_ASSERT_NEAR(xi_fixed(c, i), xi_ref(r, i), 1e-6 * (1.0 + std::fabs(xi_ref(r, i))));
          }
          HLAD_ASSERT_NEAR(w48(c.weights().w_th), r.W_Ath(), 1e-6);
        }
      }
    }
  }
}

static void test_configure_refuses_parameters_outside_the_proved_ranges(void** /*state*/) {
  LateralController c(steering::kHlmB);
  params::Model pm = params::kHlmA;
  pm.W_A3_max = 100.0;  // g_A3 = 30 > kGainLimit (Table IV's box)
  assert_true(c.configure(steering::make_params(pm, kTableIV)) == steering::Status::kInvalidParams);
  assert_true(c.params().tau_N == steering::kHlmB.tau_N);  // the old set stays
  params::Steering s = params::kSteering;
  s.e_n_max = 100.0;
  assert_true(c.configure(steering::make_params(params::kHlmA, s)) == steering::Status::kInvalidParams);
  s = params::kSteering;
  s.learn_box = 200.0;  // g_A2 up to 42 > kGainLimit
  assert_true(c.configure(steering::make_params(params::kHlmA, s)) == steering::Status::kInvalidParams);
  s = params::kSteering;
  s.si_ref_2 = 1e-4;  // SI_2 up to 47200 > 512
  assert_true(c.configure(steering::make_params(params::kHlmA, s)) == steering::Status::kInvalidParams);
  s = params::kSteering;
  s.learn_trim_max = 20000.0;  // beyond the 2^14 rad the trim's format allows
  assert_true(c.configure(steering::make_params(params::kHlmA, s)) == steering::Status::kInvalidParams);
  assert_true(c.params().tau_N == steering::kHlmB.tau_N);
  assert_true(c.configure(steering::kHlmA) == steering::Status::kOk);
}

// ---------------------------------------------------------------- fixed against double
// Table IV's rule. Tolerances: the fixed preview angles carry atan's 1e-7 rad and Q16/Q24 input
// rounding; their finite difference turns 1e-7 rad into 1e-5 rad/s, which the far-point learner
// (rate alpha_A eta_3^2 = 0.018) integrates. Tolerances: delta* 2e-6 rad (1e-4 deg), ES 1e-3,
// dtheta_F 5e-6 rad/s, xi 1e-11 / 1e-10 / 2e-5, W_Ath 1e-5; the measured maxima (printed) are
// below a tenth.
// The normalised rule, with and without a 0.2 deg steering offset of the recording plant (the
// weights then move by several times their size): delta* 2e-6 rad, xi 1e-6 of their range.
static void test_fixed_learner_matches_double_step_by_step_on_recorded_sequences(void** /*state*/) {
  static Sample seq[kRecordSteps];
  for (int rule = 0; rule < 2; ++rule) {
    for (int m = 0; m < 2; ++m) {
      for (double v0 : {12.0, 16.0}) {
        for (double offset : {0.0, 0.0035}) {
          if (rule == 1 && offset != 0.0) continue;
          record(m, rule_of(rule), v0, offset, seq);
          LateralController c(steering::make_params(model_of(m), rule_of(rule)));
          BelcmReference r(reference::belcm_ref_params(model_of(m), rule_of(rule)));
          double e_star = 0, e_out = 0, e_es = 0, e_xi[3] = {0, 0, 0}, e_th = 0, e_dth = 0, moved = 0;
          int learned = 0;
          for (int k = 0; k < kRecordSteps; ++k) {
            const steering::Outputs o = c.step(to_inputs(seq[k]));
            // The reference sees exactly the quantised inputs the fixed controller sees.
            const steering::Inputs q = to_inputs(seq[k]);
            const reference::BelcmRefOutputs e =
                r.step(q.y.to_double(), q.yaw.to_double(), q.v_x.to_double(), q.y_target.to_double());
            assert_true(o.learning == e.learning);
            learned += o.learning ? 1 : 0;
            e_star = std::fmax(e_star, std::fabs(o.delta_f_star.to_double() - e.delta_f_star));
            e_out = std::fmax(e_out, std::fabs(o.delta_f.to_double() - e.delta_f));
            e_es = std::fmax(e_es, std::fabs(o.es.to_double() - e.es));
            e_dth = std::fmax(e_dth, std::fabs(o.dtheta_f.to_double() - e.dtheta_f));
            for (int i = 0; i < 3; ++i)
              e_xi[i] = std::fmax(e_xi[i], std::fabs(xi_fixed(c, i) - xi_ref(r, i)));
            e_th = std::fmax(e_th, std::fabs(w48(c.weights().w_th) - r.W_Ath()));
            moved = std::fmax(moved, std::fabs(xi_ref(r, 0) / r.params().eta(0) / r.params().W_A0(0) - 1.0));
          }
          std::printf(
              "fixed vs double %s %s v0=%4.1f offset %.4f: max |d delta*| %.2e rad, |d delta_f| %.2e rad, "
              "|d ES| %.2e, |d dtheta_F| %.2e rad/s, |d xi| %.2e %.2e %.2e, |d W_Ath| %.2e; learned in %d "
              "steps, xi_1 moved %.2f of itself\n",
              rule_name(rule), model_of(m).name, v0, offset, e_star, e_out, e_es, e_dth, e_xi[0], e_xi[1],
              e_xi[2], e_th, learned, moved);
          assert_true(e_star <= 2e-6);
          assert_true(e_out <= 1e-6);
          assert_true(e_es <= 1e-3);
          assert_true(e_dth <= 5e-6);
          if (rule == 1) {
            assert_true(e_xi[0] <= 1e-11 && e_xi[1] <= 1e-10 && e_xi[2] <= 2e-5);
            assert_true(e_th <= 1e-5);
          } else {
            const Params& p = c.params();
            // plus half a W48 LSB: a collapsed box (xi_max = xi_min) holds the gain rounded once to W48
            for (int i = 0; i < 3; ++i)
              assert_true(e_xi[i] <=
                          1e-6 * w48(p.xi_max[i] - p.xi_min[i]) + std::ldexp(1.0, -(steering::kW48Frac + 1)));
            assert_true(learned > 0);
            if (offset != 0.0) assert_true(moved > 1.0);  // the weights did move a long way
          }
        }
      }
    }
  }
}

// Table IV's slow channels learn at alpha eta^2 = 8e-13 (HLM-A, e_N): the fixed update must follow
// the double's drift, not round it to zero.
static void test_slow_channel_learning_is_not_rounded_to_zero(void** /*state*/) {
  static Sample seq[kRecordSteps];
  for (int m = 0; m < 2; ++m) {
    record(m, kTableIV, 14.0, 0.0, seq);
    LateralController c(steering::make_params(model_of(m), kTableIV));
    BelcmReference r(reference::belcm_ref_params(model_of(m), kTableIV));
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
// Learning off (every rate at zero): the weights never change and delta_f* is exactly the
// fixed-gain preview law xi_1 e_N + xi_2 theta_N + xi_3 dtheta_F + W_Ath A_th of the initial
// weights (Eq. 18), computed here in double from the controller's own e_N, theta_N, dtheta_F: at
// most one Q24 rounding (6e-8 rad) away. Both rules; Table IV's with W_Ath_0 = 0.1 (the thalamus
// path too) on a recording with a steering offset (large, persistent stimuli).
static void test_learning_off_reproduces_the_fixed_gain_law_exactly(void** /*state*/) {
  static Sample seq[kRecordSteps];
  for (int rule = 0; rule < 2; ++rule) {
    for (int m = 0; m < 2; ++m) {
      record(m, rule_of(rule), 14.0, 0.0035, seq);
      params::Model pm = model_of(m);
      if (rule == 1) pm.W_Ath_0 = 0.1;
      const Params p = steering::frozen(steering::make_params(pm, rule_of(rule)));
      LateralController c(p);
      const reference::BelcmRefParams r = reference::belcm_ref_params(pm, rule_of(rule));
      const steering::Weights w0 = c.weights();
      double worst = 0.0;
      for (int k = 0; k < kRecordSteps; ++k) {
        const steering::Outputs o = c.step(to_inputs(seq[k]));
        const double s[3] = {o.e_n.to_double(), o.theta_n.to_double(), o.dtheta_f.to_double()};
        const double a_th = std::fmax(r.eta(0) * s[0], std::fmax(r.eta(1) * s[1], r.eta(2) * s[2]));
        double law = r.W_Ath0 * a_th;
        for (int i = 0; i < 3; ++i) law += r.eta(i) * (r.W_A0(i) - r.W_P0(i)) * s[i];
        worst = std::fmax(worst, std::fabs(o.delta_f_star.to_double() - law));
        assert_true(o.trim.raw() == 0 || rule == 1);
      }
      std::printf("%s %s learning off: max |delta* - fixed-gain law| = %.2e rad\n", rule_name(rule), pm.name,
                  worst);
      assert_true(worst <= 6.5e-8);
      for (int i = 0; i < 3; ++i) {
        assert_true(c.weights().g_A[i] == w0.g_A[i] && c.weights().g_P[i] == w0.g_P[i]);
      }
      assert_true(c.weights().w_th == w0.w_th);
    }
  }
}

// On a curve (docs/model.md, "Road geometry"), hand-derived: the output adds atan(L kappa); phi is
// the body's yaw plus atan(b_r kappa); theta_F is the tangent point, arccos((R - e) / R), when it
// is nearer than the centre line's point at L_F = tau_F v_x on the lane's clothoid (curvature
// kappa + c3 s: kappa L_F^2 / 2 + c3 L_F^3 / 6 off the lane's tangent, seen at that over L_F),
// else that point; kappa = 0 is the straight-road law exactly; an out-of-range curvature acts as
// the DBC's bound.
static void test_the_curve_terms_match_their_geometry(void** /*state*/) {
  const params::Model& pm = params::kHlmA;
  const double L = params::kVehicle.b_f + params::kVehicle.b_r, b_r = params::kVehicle.b_r;
  struct Case {
    double kappa_per_km, edge, v, rate_per_km2;
  };
  // The first five see the centre line's point (the tangent point beyond tau_F v_x), the next three
  // the tangent point (the CG near the inner edge); up to the highest speed limit, 36 m/s; the last
  // four are on clothoids (a 60 m one into a 250 m radius: 67 1/km^2), one where it starts.
  const Case cases[] = {{4.0, 2.0, 25.0, 0},    {-4.0, 1.5, 16.67, 0}, {10.0, 0.3, 12.0, 0},
                        {1.0, 2.0, 30.0, 0},    {-2.0, 1.8, 36.0, 0},  {4.0, 0.1, 25.0, 0},
                        {-8.0, 0.05, 30.0, 0},  {2.0, 0.05, 36.0, 0},  {2.0, 2.0, 16.67, 67},
                        {-3.0, 1.5, 25.0, -67}, {0.0, 2.0, 25.0, 67},  {4.0, 2.0, 30.0, -200}};
  for (const Case& k : cases) {
    LateralController c(steering::frozen(steering::kHlmA));
    steering::Inputs in{Meters::from_double(-3.0), Radians::zero(), MetersPerSecond::from_double(k.v),
                        Meters::from_double(-3.0)};
    in.kappa_per_km = Q16::from_double(k.kappa_per_km);
    in.inner_edge = Meters::from_double(k.edge);
    in.kappa_rate_per_km2 = static_cast<int16_t>(k.rate_per_km2);
    const steering::Outputs o = c.step(in);
    const double kappa = k.kappa_per_km / 1000.0, R = 1.0 / std::fabs(kappa), L_F = pm.tau_F * k.v;
    const double offset = kappa * L_F * L_F / 2.0 + k.rate_per_km2 / 1e6 * L_F * L_F * L_F / 6.0;
    const double centre = std::atan(offset / L_F);
    const double tangent = kappa == 0.0 ? 99.0 : std::acos((R - k.edge) / R);
    const double far = std::fabs(centre) < tangent ? centre : (kappa > 0 ? 1.0 : -1.0) * tangent;
    const double phi = std::atan(b_r * kappa);
    HLAD_ASSERT_NEAR(o.delta_curve.to_double(), std::atan(L * kappa), 2e-6);
    HLAD_ASSERT_NEAR(o.theta_f.to_double(), far - phi, 2e-5);
    HLAD_ASSERT_NEAR(o.theta_n.to_double(), -phi, 2e-6);  // on the centre line: only the slip
  }
  // kappa = 0: the same outputs as without the curve inputs.
  LateralController a(steering::kHlmA), b(steering::kHlmA);
  steering::Inputs plain{Meters::from_double(-3.0), Radians::from_double(0.01),
                         MetersPerSecond::from_double(14.0), Meters::from_double(-2.0)};
  steering::Inputs zero = plain;
  zero.inner_edge = Meters::from_double(2.0);
  for (int i = 0; i < 50; ++i) {
    const steering::Outputs oa = a.step(plain), ob = b.step(zero);
    assert_true(oa.delta_f == ob.delta_f && oa.theta_f == ob.theta_f && oa.dtheta_f == ob.dtheta_f);
    assert_true(oa.delta_curve == Radians::zero());
  }
  // Far beyond the DBC's range: the bound's angle, no overflow.
  LateralController big(steering::kHlmA);
  steering::Inputs huge = plain;
  huge.kappa_per_km = Q16::from_double(30000.0);
  huge.inner_edge = Meters::from_double(1000.0);
  HLAD_ASSERT_NEAR(big.step(huge).delta_curve.to_double(), std::atan(L * 16.384 / 1000.0), 2e-6);
}

// On a clothoid the lane bends under a car that follows it (docs/model.md, "Road geometry"): the
// far point's rate is the car's motion relative to the lane, so the lane's own bending, which the
// curve's feed-forward steers, gives no dtheta_F (the far point's curve term would give c3 v L_F / 2,
// 0.010 rad/s here), and a lateral drift gives what it gives on a straight road.
static void test_the_lane_bending_is_not_a_far_point_motion(void** /*state*/) {
  const double b_r = params::kVehicle.b_r, v = 16.67, rate = 67.0;  // a 60 m clothoid into R 250 m
  for (double drift : {0.0, 0.3}) {                                 // m/s to the left
    LateralController bent(steering::frozen(steering::kHlmA)), straight(steering::frozen(steering::kHlmA));
    double worst = 0.0;
    for (int k = 0; k < 300; ++k) {
      const double t = k * params::kControl.cycle_time, kappa_per_km = rate * v * t / 1000.0;
      steering::Inputs in{Meters::from_double(-3.0 + drift * t), Radians::zero(),
                          MetersPerSecond::from_double(v), Meters::from_double(-3.0)};
      const steering::Outputs os = straight.step(in);
      in.yaw = Radians::from_double(-std::atan(b_r * kappa_per_km / 1000.0));  // the velocity along the lane
      in.kappa_per_km = Q16::from_double(kappa_per_km);
      in.inner_edge = Meters::from_double(2.0 - drift * t);
      in.kappa_rate_per_km2 = static_cast<int16_t>(rate);
      const steering::Outputs ob = bent.step(in);
      worst = std::fmax(worst, std::fabs(ob.dtheta_f.to_double() - os.dtheta_f.to_double()));
    }
    std::printf("drift %.1f m/s: worst |dtheta_F(clothoid) - dtheta_F(straight)| = %.2e rad/s\n", drift,
                worst);
    assert_true(worst < 1e-4);
  }
}

// The lag is exact for a held input: a constant delta_f* gives delta*(1 - a^k) after k steps.
static void test_lag_is_the_exact_zero_order_hold_discretisation(void** /*state*/) {
  const params::Model& pm = params::kHlmA;
  LateralController c(steering::frozen(steering::kHlmA));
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
  double onset;  // from the switch until the lateral speed first reaches 0.1 m/s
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
  LaneChange r{-1.0, -1.0, 0.0, 0.0, -1.0};
  const double sign = y1 > y0 ? 1.0 : -1.0;
  double entered = -1.0, y_prev = y0;
  for (int k = 0; k < 1700; ++k) {
    const double t = k * kDt;
    const bool after = t >= 2.0;
    if (after && r.onset < 0.0 && sign * (s.y.to_double() - y_prev) / kDt >= 0.1) r.onset = t - 2.0;
    y_prev = s.y.to_double();
    const steering::Inputs in{s.y, s.yaw, s.v_x, near.step(Meters::from_double(after ? y1 : y0))};
    const steering::Outputs o = c.step(in);
    const vehicle::Control u{MetersPerSecond2::zero(), o.delta_f + near.feedforward(s.v_x)};  // as the ECU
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

// How soon the lane change's lateral motion starts (the lateral speed at 0.1 m/s, the traffic
// study's end of "stuck"), through the model's lane path as in the ECU: printed, not bounded.
static void test_lane_change_onset_is_printed(void** /*state*/) {
  for (int m = 0; m < 2; ++m) {
    const Params& p = m == 0 ? steering::kHlmA : steering::kHlmB;
    const steering::LanePathParams path = steering::make_lane_path_params(model_of(m));
    for (double v : {2.0, 3.0, 4.0, 6.0, 8.4, 12.0, 16.67, 25.0}) {
      const LaneChange x = lane_change(p, v, -3.0, 1.0, path);
      std::printf(
          "lane change onset %s v=%5.2f m/s: 0.1 m/s lateral after %.2f s, middle at %.2f s, "
          "settled at %.2f s, overshoot %.3f m\n",
          model_of(m).name, v, x.onset, x.ttl, x.settle, x.overshoot);
      assert_true(x.onset > 0.0);
    }
  }
}

// Every corner of the reachable weights (learning off) is still a lane change inside the limits:
// the bounds (and, for the normalised rule, the trim limit) are the envelope the learner may reach.
// Y_N jumps (the abort's way back), the hardest way the law can be asked to steer.
static void test_every_corner_of_the_weight_bounds_is_a_safe_preview_law(void** /*state*/) {
  for (int rule = 0; rule < 2; ++rule) {
    double worst_over = 0.0, worst_alat = 0.0, worst_settle = 0.0;
    for (int m = 0; m < 2; ++m) {
      for (int mask = 0; mask < 16; ++mask) {
        Params p = steering::frozen(steering::make_params(model_of(m), rule_of(rule)));
        start_at_corner(&p, nullptr, mask);
        assert_true(steering::params_in_range(p));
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
        "%s weight-box corners: worst overshoot %.3f m, peak lateral acceleration %.2f m/s^2, settling %.2f "
        "s\n",
        rule_name(rule), worst_over, worst_alat, worst_settle);
  }
}

// Table IV's rule, 60 s closed loop with noisy measurements and a lane change every 15 s: every
// weight stays inside its bounds at every step (and the far-point channel, which learns fast,
// does reach them).
static void test_table_iv_weights_stay_bounded_over_60_s_with_noisy_inputs(void** /*state*/) {
  for (int m = 0; m < 2; ++m) {
    const Params p = steering::make_params(model_of(m), kTableIV);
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
        "%s Table IV 60 s noisy run: weights inside bounds, Y in [%.2f, %.2f] m, xi = %.4f %.4f %.4f, "
        "W_Ath %.4f\n",
        model_of(m).name, y_min, y_max, xi_fixed(c, 0), xi_fixed(c, 1), xi_fixed(c, 2),
        w48(c.weights().w_th));
    assert_true(touched);
    assert_true(y_min > -4.0 && y_max < 2.0);  // still on the road, inside the lanes
  }
}

// ---------------------------------------------------------------- what the normalised rule learns
// Lane keeping on the fixed-point vehicle model with a steering offset (rad) added to the command:
// the mean of Y - Y_N over the last 10 s of `seconds`, the steps a bound acted and the final xi_1.
struct Keep {
  double steady;
  int projected;
  double xi1;
};
Keep keep_lane(const Params& p, double v, double offset, double seconds) {
  LateralController c(p);
  const vehicle::Model car;
  vehicle::State s{MetersPerSecond::from_double(v), Radians::zero(), Meters::zero(),
                   Meters::from_double(-3.0)};
  const Period dt = Period::from_double(kDt);
  const Radians off = Radians::from_double(offset);
  const int n = static_cast<int>(seconds / kDt);
  Keep r{0.0, 0, 0.0};
  for (int k = 0; k < n; ++k) {
    const steering::Outputs o = c.step(steering::Inputs{s.y, s.yaw, s.v_x, Meters::from_double(-3.0)});
    r.projected += o.projected ? 1 : 0;
    if (k >= n - 1000) r.steady += (s.y.to_double() + 3.0) / 1000.0;
    s = car.step(s, vehicle::Control{MetersPerSecond2::zero(), o.delta_f + off}, dt);
  }
  r.xi1 = xi_fixed(c, 0);
  return r;
}

// The acceptance property on the ECU's own model: with learning on, the steady lateral error of a
// 0.2 deg steering offset (either side) falls to at most half of the frozen law's within 120 s, and
// no bound acts on the way (the law settles inside its box).
static void test_learning_halves_the_steady_error_of_a_steering_offset(void** /*state*/) {
  for (int m = 0; m < 2; ++m) {
    const Params& p = m == 0 ? steering::kHlmA : steering::kHlmB;
    for (double v : {12.0, 16.0}) {
      for (double offset : {0.0035, -0.0035}) {
        const Keep on = keep_lane(p, v, offset, 120.0);
        const Keep off = keep_lane(steering::frozen(p), v, offset, 120.0);
        std::printf(
            "%s v=%4.1f offset %+.4f rad: steady Y - Y_N learning %+.4f m, frozen %+.4f m (ratio %.2f), xi_1 "
            "%.2f x initial, bound acted in %d steps\n",
            model_of(m).name, v, offset, on.steady, off.steady, on.steady / off.steady,
            on.xi1 / w48(p.g_A0[0]), on.projected);
        assert_true(std::fabs(off.steady) > 0.05);  // the offset does make a steady error
        assert_true(on.steady * off.steady > 0.0);  // same side, no overcompensation
        assert_true(std::fabs(on.steady) <= 0.5 * std::fabs(off.steady));
        assert_true(on.projected == 0);
      }
    }
  }
}

// The gate: while Y_N moves (a lane change along the model's path) and for learn_hold after it
// stops, the weights do not move, even with a persistent error; after that they do.
static void test_learning_waits_until_the_near_point_has_been_still(void** /*state*/) {
  const Params& p = steering::kHlmA;
  const uint32_t hold = p.hold_cycles;
  assert_true(hold > 0U);
  LateralController c(p);
  steering::LanePath near;
  near.configure(steering::make_lane_path_params(params::kHlmA));
  near.step(Meters::from_double(-3.0));
  const vehicle::Model car;
  vehicle::State s{MetersPerSecond::from_double(14.0), Radians::zero(), Meters::zero(),
                   Meters::from_double(-3.0)};
  const Period dt = Period::from_double(kDt);
  const Radians off = Radians::from_double(0.0035);
  const steering::Weights w0 = c.weights();
  int still = -1;  // steps since Y_N last moved
  Meters last = Meters::from_double(-3.0);
  bool learned_after = false;
  for (int k = 0; k < 3000; ++k) {
    const Meters goal = Meters::from_double(k < 100 ? -3.0 : 1.0);
    const Meters y_n = near.step(goal);
    still = (k == 0 || y_n != last) ? 0 : still + 1;
    last = y_n;
    const steering::Outputs o = c.step(steering::Inputs{s.y, s.yaw, s.v_x, y_n});
    const bool unchanged = c.weights().g_A[0] == w0.g_A[0] && c.weights().g_P[0] == w0.g_P[0] &&
                           c.weights().g_A[1] == w0.g_A[1] && c.weights().g_P[1] == w0.g_P[1];
    assert_true(o.learning == (static_cast<uint32_t>(still) >= hold));
    if (k < 100 + static_cast<int>(hold)) assert_true(unchanged);  // never before the first hold
    if (o.learning && !unchanged) learned_after = true;
    s = car.step(s, vehicle::Control{MetersPerSecond2::zero(), o.delta_f + off}, dt);
  }
  assert_true(learned_after);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_compile_time_constants_are_exact),
      cmocka_unit_test(test_scaling_holds_at_the_range_ends),
      cmocka_unit_test(test_configure_refuses_parameters_outside_the_proved_ranges),
      cmocka_unit_test(test_fixed_learner_matches_double_step_by_step_on_recorded_sequences),
      cmocka_unit_test(test_slow_channel_learning_is_not_rounded_to_zero),
      cmocka_unit_test(test_learning_off_reproduces_the_fixed_gain_law_exactly),
      cmocka_unit_test(test_lag_is_the_exact_zero_order_hold_discretisation),
      cmocka_unit_test(test_limits_bound_the_output_without_wind_up),
      cmocka_unit_test(test_lane_change_settles_within_iso_11270_for_both_models),
      cmocka_unit_test(test_lane_change_onset_is_printed),
      cmocka_unit_test(test_every_corner_of_the_weight_bounds_is_a_safe_preview_law),
      cmocka_unit_test(test_table_iv_weights_stay_bounded_over_60_s_with_noisy_inputs),
      cmocka_unit_test(test_the_curve_terms_match_their_geometry),
      cmocka_unit_test(test_the_lane_bending_is_not_a_far_point_motion),
      cmocka_unit_test(test_learning_halves_the_steady_error_of_a_steering_offset),
      cmocka_unit_test(test_learning_waits_until_the_near_point_has_been_still),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
