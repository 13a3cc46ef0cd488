// The decision's parameter set, the strategy sets and the horizon, folded from the parameter file at
// compile time (docs/model.md, "Cost", "Game", "Decision rules").
//
// Formats: positions, speeds, accelerations Q16; angles Q24; kappa Q16 in [0, 1]; costs Cost
// (Q21.10, see below); the APF field Q16. No floating point at run time.
#pragma once

#include <cstdint>

#include "firmware/fixed/compile_time.hpp"
#include "firmware/fixed/units.hpp"
#include "firmware/road/lanes.hpp"
#include "firmware/vehicle/vehicle_model.hpp"
#include "hlad/params.hpp"

namespace hlad::decision {

// Cost format Q21.10 (range +-2.1e6, step 1e-3). Per horizon sample the largest term is
// (1-kappa)*k_slat*(omega_vlat*v_max^2 + omega_slat/eps_gap) + kappa*(vartheta*k_e*v_max^2 + k_c*16)
// (speeds clamped to [0, v_max] by the prediction, |a_x| <= 4): at the highest speed limit the
// decision takes, kSpeedLimitMax = 36 m/s, 80*(3*1296 + 8) + 0.31*8*1296 + 0.07*16 = 3.15e5 for
// HLM-A, times 6 samples = 1.89e6. Every cost is a sum of non-negative terms, and the only sum the
// game forms of a cost is cost + tie_tolerance (equilibrium.cpp), so a bound of 95 % of the range
// leaves no reachable state saturating (check_params bounds it for the actual parameters; at the
// paper's 16.67 m/s the same sum is 4.1e5). Q16 would saturate at 32768.
using Cost = Fixed<int32_t, 10>;
inline constexpr double kCostBound = 0.95 * (2147483647.0 / 1024.0);  // 95 % of the Cost range
// The highest speed limit the decision takes from the bus (130 km/h); a higher one is driven as this.
inline constexpr double kSpeedLimitMax = 36.0;  // m/s

// ---- the strategy sets and the horizon (docs/model.md, "Game") ----
inline constexpr int kAxCount = 13;        // a_x = -4 .. +2 in 0.5 steps
inline constexpr int kHorizonSamples = 6;  // 3 s evaluated every 0.5 s
// Host model steps per sample. One 0.5 s Heun step: with pred_t_yaw = 0.5 s the yaw loop is
// dead-beat and the lateral loop (dt / pred_t_lat = 0.42) well damped; Y stays within 0.4 m of a
// 1/16 s integration (two 0.25 s steps: 0.16 m, for 156 more model steps per solve, which the
// cycle budget does not afford).
inline constexpr int kHostSubsteps = 1;
inline constexpr int kRowsPerAlpha = kAxCount;
inline constexpr int kMaxRows = 2 * kRowsPerAlpha;  // alpha in {0, alpha_side}, see Situation
inline constexpr int kMaxCols = kAxCount;           // the NV chooses a_x only
inline constexpr int kMaxObjects = 16;              // fixed-size object list of the inputs
inline constexpr int kCyclesPerSolve = 10;          // 10 ms cycles per solve: 10 Hz
inline constexpr Period kSampleDt = Period::from_double(0.5);
inline constexpr Period kHostSubDt = Period::from_double(0.5 / kHostSubsteps);
inline constexpr MetersPerSecond2 kAxMin = MetersPerSecond2::from_double(-4.0);
inline constexpr MetersPerSecond2 kAxStep = MetersPerSecond2::from_double(0.5);
static_assert(kHorizonSamples * kHostSubsteps <= vehicle::kMaxPredictionSteps, "prediction storage");

// Compile-time work of one full solve (worst case: every row in the set, every trigger test in the
// band where it needs exp). The cycle budget is checked against these in tests/bench.
inline constexpr int kModelStepsPerSolve =
    kMaxCols * kHorizonSamples + kMaxRows * kHorizonSamples * kHostSubsteps;          // 78 + 156 = 234
inline constexpr int kPairSamplesPerSolve = kMaxRows * kMaxCols * kHorizonSamples;    // 2028
inline constexpr int kApfEvalsPerSolve = kRowsPerAlpha * kMaxCols * kHorizonSamples;  // 1014
inline constexpr int kCostSamplesPerSolve =
    kMaxRows * kHorizonSamples + kMaxCols * kHorizonSamples + kRowsPerAlpha * kMaxCols * kHorizonSamples;

constexpr MetersPerSecond2 ax_of(int k) {
  return kAxMin + kAxStep.mul_int(k);
}
// The index of a_x = 0: holding the speed (the NV's prediction of the safe-gap rule).
inline constexpr int kAxSteady = 8;
static_assert(ax_of(kAxSteady) == MetersPerSecond2::zero(), "kAxSteady is a_x = 0");

struct Params {
  road::Lanes lanes;
  MetersPerSecond v_max;
  // cost (Eq. 26-36, Table IV)
  Q16 k_slog, k_slat, k_e;
  Q16 omega_vlog, omega_slog, omega_vlat, omega_slat;
  Q16 vartheta;  // normalisation of Gamma_e
  Q16 k_c;       // comfort weight (0: the paper's cost)
  Q16 eps_gap;   // m^2, epsilon of Eq. 28/32 (>= 1, see Cost)
  Cost tie_tolerance;
  // APF (Eq. 23-24) and trigger (Eq. 25)
  int apf_a;  // integer shape exponent 1..4
  Q16 apf_b_x, apf_b_y;
  Q16 apf_lambda0;  // s^2
  Seconds apf_eps;  // s
  Q16 apf_y_sf;
  Seconds ttc_max;
  Q16 apf_log_cut;   // ln(lambda0 / (eps^2 * Y_sf)): above q^a >= this + kappa nothing can fire
  Q16 apf_log_sure;  // ln(lambda0 / ((ttc_max+eps)^2 * Y_sf)): below this - kappa it always fires
  Q16 apf_cap_rhs;   // Y_sf * (ttc_max + eps)^2, s^2: the trigger's bound at the TTC cap
  // the host predictor's lane-change law (game.cpp)
  Seconds pred_t_lat, pred_t_yaw;
  Q16 pred_inv_t_lat;     // 1 / pred_t_lat, 1/s
  Q16 pred_l_over_t_yaw;  // (b_f + b_r) / pred_t_yaw, m/s
  Radians pred_yaw_max;
  Meters pred_e_lat_max;   // pred_v_lat_max * pred_t_lat: e_y beyond it asks no faster lateral motion
  Radians pred_delta_max;  // the predictor's steering bound: the ECU's absolute |delta_f| bound
  MetersPerSecond pred_v_min;
  Seconds pred_lat_delay;  // the model's lateral start delay in the predictor's change rows
  Meters lc_done_tol;
  // Safety rules beyond the paper's cost (docs/model.md, "Decision rules"): the overlap
  // exclusion's margins (every vehicle of the scene) and the abort rule's stop check.
  Meters overlap_margin_x, overlap_margin_y;
  MetersPerSecond2 abort_decel;  // > 0, braking assumed for an abort
  Seconds abort_t_react;         // dead time before that braking acts
  Meters abort_margin;           // bumper gap left after the stop
  // The pass bound of a change in progress: within this lateral clearance of the origin-lane
  // leader, and behind it, the host keeps the stop check's gap to it; rows braking at pass_decel or
  // harder are not bounded.
  Meters pass_clearance;
  MetersPerSecond2 pass_decel;
  // The safe-gap rule (docs/model.md, "Safe-gap rule"): the rear vehicle's reaction and braking,
  // the front vehicle's braking, the gap that always remains; 1/(2b) folded for a division-free test.
  Seconds gap_t_react;
  Q16 gap_inv_2b_rear;   // 1 / (2 gap_rear_decel), s^2/m
  Q16 gap_inv_2b_front;  // 1 / (2 gap_front_decel), s^2/m
  Meters gap_min;
  // The time-gap rule (docs/model.md, "Decision rules"): a lane-keeping row above -follow_decel leaves
  // gap_min + follow_time_gap v behind the leader at the horizon's end, or closes the rest within
  // follow_restore_time at its closing speed there.
  Seconds follow_time_gap;
  Seconds follow_restore_time;
  MetersPerSecond2 follow_decel;
  // The lane-change reason (docs/model.md, "Decision rules"): a leader at or below v_max - lc_reason_dv
  // within (v_max - v_leader) * lc_reason_time + v_leader * lc_reason_headway of bumper gap.
  MetersPerSecond lc_reason_dv;
  Seconds lc_reason_time;
  Seconds lc_reason_headway;
  // The lane a leader leaves (docs/model.md, "Decision rules"): a leader lc_leave_offset or more off
  // the host's lane centre towards a side, or on that side moving towards it at lc_leave_v_y or
  // faster, caps that side's offer at its speed.
  Meters lc_leave_offset;
  MetersPerSecond lc_leave_v_y;
  uint32_t lc_leave_hold_cycles;  // and for lc_leave_hold after, while it is still the leader
  // Patience (docs/model.md, "Decision rules"): a leader at or below v_max - lc_patience_dv within the
  // reason's range that has held the host back for lc_patience_cycles is a reason too, and the lane
  // must gain lc_patience_dv on it.
  MetersPerSecond lc_patience_dv;
  uint32_t lc_patience_cycles;
  // Cycles after a completed lane change before a new one may start (lc_hold_time).
  uint32_t lc_hold_cycles;
  // The keep-right return (docs/model.md, "Decision rules"): with a lane to the right and no leader
  // there that would hold the host back, a return to it is a lane-change reason.
  bool keep_right;
  // vehicle: the prediction model clamps speed to [0, v_max]
  vehicle::Params vehicle;
  Meters default_length, default_width;
};

// Why a parameter set is outside the ranges the fixed-point decision supports (kOk: inside).
enum class ParamsCheck : uint8_t {
  kOk = 0,
  kApfShape,     // apf_a not an integer in 1..4, apf_eps < 0.1 s, Y_sf or lambda0 not positive
  kCostWeights,  // vartheta or k_c negative, or eps_gap < 1 m^2
  kCostFormat,   // the worst horizon sum of a cost at kSpeedLimitMax exceeds kCostBound
  kPredictor,    // pred_v_min < 1 m/s (its reciprocal must fit Q16 below 1), pred_v_lat_max not positive,
                 // pred_lat_delay outside [0, 3] s
  kSafetyRules,  // a negative margin or pass_clearance, abort_decel outside [0.5, 10], abort_t_react
                 // outside [0, 5]
  kGapRule,      // gap_t_react outside [0, 5], a gap deceleration outside [0.5, 10], a negative gap_min,
                 // follow_time_gap outside [0, 5], follow_restore_time outside [0, 10], follow_decel
                 // outside [0, abort_decel],
                 // lc_reason_dv outside [0, v_max], lc_reason_time or lc_hold_time outside [0, 60],
                 // lc_reason_headway outside [0, lc_reason_time), lc_leave_offset outside (0, 4],
                 // lc_leave_v_y outside (0, 3], lc_leave_hold outside [0, 60], lc_patience_dv outside
                 // [0, lc_reason_dv], lc_patience_time outside [0, 600], keep_right not 0 or 1
};

// The supported ranges, for the shipped sets at compile time (static_assert below) and for sets
// built at run time on the host (the calibration), which must check before make_params.
constexpr ParamsCheck check_params(const params::Model& m, const params::Decision& d = params::kDecision,
                                   const params::Road& r = params::kRoad) {
  if (m.apf_a < 1.0 || m.apf_a > 4.0 || static_cast<double>(static_cast<int>(m.apf_a)) != m.apf_a ||
      m.apf_eps < 0.1 || m.apf_y_sf <= 0.0 || m.apf_lambda0 <= 0.0) {
    return ParamsCheck::kApfShape;
  }
  if (m.vartheta < 0.0 || m.k_c < 0.0 || d.eps_gap < 1.0) {
    return ParamsCheck::kCostWeights;
  }
  const double v = r.v_max > kSpeedLimitMax ? r.v_max : kSpeedLimitMax;  // every limit it may take
  const double w_lat = m.k_slat * (m.omega_vlat * v * v + m.omega_slat / d.eps_gap);
  const double w_log = m.k_slog * (m.omega_vlog * v * v + m.omega_slog / d.eps_gap);
  const double w_e = m.vartheta * m.k_e * v * v + m.k_c * 16.0;
  if (kHorizonSamples * ((w_lat > w_log ? w_lat : w_log) + w_e) > kCostBound) {
    return ParamsCheck::kCostFormat;
  }
  if (d.pred_v_min < 1.0 || d.pred_v_lat_max <= 0.0 || m.pred_lat_delay < 0.0 || m.pred_lat_delay > 3.0) {
    return ParamsCheck::kPredictor;
  }
  if (d.overlap_margin_x < 0.0 || d.overlap_margin_y < 0.0 || d.abort_decel < 0.5 || d.abort_decel > 10.0 ||
      d.abort_t_react < 0.0 || d.abort_t_react > 5.0 || d.abort_margin < 0.0 || d.pass_clearance < 0.0 ||
      d.pass_decel < 0.0 || d.pass_decel > d.abort_decel) {
    return ParamsCheck::kSafetyRules;
  }
  if (d.gap_t_react < 0.0 || d.gap_t_react > 5.0 || d.gap_rear_decel < 0.5 || d.gap_rear_decel > 10.0 ||
      d.gap_front_decel < 0.5 || d.gap_front_decel > 10.0 || d.gap_min < 0.0 || d.follow_time_gap < 0.0 ||
      d.follow_time_gap > 5.0 || d.follow_restore_time < 0.0 || d.follow_restore_time > 10.0 ||
      d.follow_decel < 0.0 || d.follow_decel > d.abort_decel || d.lc_reason_dv < 0.0 ||
      d.lc_reason_dv > r.v_max || d.lc_reason_time < 0.0 || d.lc_reason_time > 60.0 ||
      d.lc_reason_headway < 0.0 || d.lc_reason_headway >= d.lc_reason_time || d.lc_hold_time < 0.0 ||
      d.lc_hold_time > 60.0 || d.lc_leave_offset <= 0.0 || d.lc_leave_offset > 4.0 || d.lc_leave_v_y <= 0.0 ||
      d.lc_leave_v_y > 3.0 || d.lc_leave_hold < 0.0 || d.lc_leave_hold > 60.0 || d.lc_patience_dv < 0.0 ||
      d.lc_patience_dv > d.lc_reason_dv || d.lc_patience_time < 0.0 || d.lc_patience_time > 600.0 ||
      (d.keep_right != 0.0 && d.keep_right != 1.0)) {
    return ParamsCheck::kGapRule;
  }
  return ParamsCheck::kOk;
}

// Folds a parameter set into fixed point; the set must pass check_params.
constexpr Params make_params(const params::Model& m) {
  const params::Road& r = params::kRoad;
  const params::Vehicle& v = params::kVehicle;
  const params::Decision& d = params::kDecision;
  const double log_l = ct::ln(m.apf_lambda0 / m.apf_y_sf);
  Params p{};
  p.lanes = road::make_lanes(r);
  p.v_max = MetersPerSecond::from_double(r.v_max);
  p.k_slog = Q16::from_double(m.k_slog);
  p.k_slat = Q16::from_double(m.k_slat);
  p.k_e = Q16::from_double(m.k_e);
  p.omega_vlog = Q16::from_double(m.omega_vlog);
  p.omega_slog = Q16::from_double(m.omega_slog);
  p.omega_vlat = Q16::from_double(m.omega_vlat);
  p.omega_slat = Q16::from_double(m.omega_slat);
  p.vartheta = Q16::from_double(m.vartheta);
  p.k_c = Q16::from_double(m.k_c);
  p.eps_gap = Q16::from_double(d.eps_gap);
  p.tie_tolerance = Cost::from_double(d.tie_tolerance);
  p.apf_a = static_cast<int>(m.apf_a);
  p.apf_b_x = Q16::from_double(m.apf_b_x);
  p.apf_b_y = Q16::from_double(m.apf_b_y);
  p.apf_lambda0 = Q16::from_double(m.apf_lambda0);
  p.apf_eps = Seconds::from_double(m.apf_eps);
  p.apf_y_sf = Q16::from_double(m.apf_y_sf);
  p.ttc_max = Seconds::from_double(d.ttc_max);
  p.apf_log_cut = Q16::from_double(log_l - 2.0 * ct::ln(m.apf_eps));
  p.apf_log_sure = Q16::from_double(log_l - 2.0 * ct::ln(d.ttc_max + m.apf_eps));
  p.apf_cap_rhs = Q16::from_double(m.apf_y_sf * (d.ttc_max + m.apf_eps) * (d.ttc_max + m.apf_eps));
  p.pred_t_lat = Seconds::from_double(d.pred_t_lat);
  p.pred_t_yaw = Seconds::from_double(d.pred_t_yaw);
  p.pred_inv_t_lat = Q16::from_double(1.0 / d.pred_t_lat);
  p.pred_l_over_t_yaw = Q16::from_double((v.b_f + v.b_r) / d.pred_t_yaw);
  p.pred_yaw_max = Radians::from_double(d.pred_yaw_max);
  p.pred_e_lat_max = Meters::from_double(d.pred_v_lat_max * d.pred_t_lat);
  p.pred_delta_max = Radians::from_double(params::kSupervisor.delta_max);
  p.pred_v_min = MetersPerSecond::from_double(d.pred_v_min);
  p.pred_lat_delay = Seconds::from_double(m.pred_lat_delay);
  p.lc_done_tol = Meters::from_double(d.lc_done_tol);
  p.overlap_margin_x = Meters::from_double(d.overlap_margin_x);
  p.overlap_margin_y = Meters::from_double(d.overlap_margin_y);
  p.abort_decel = MetersPerSecond2::from_double(d.abort_decel);
  p.abort_t_react = Seconds::from_double(d.abort_t_react);
  p.abort_margin = Meters::from_double(d.abort_margin);
  p.pass_clearance = Meters::from_double(d.pass_clearance);
  p.pass_decel = MetersPerSecond2::from_double(d.pass_decel);
  p.gap_t_react = Seconds::from_double(d.gap_t_react);
  p.gap_inv_2b_rear = Q16::from_double(0.5 / d.gap_rear_decel);
  p.gap_inv_2b_front = Q16::from_double(0.5 / d.gap_front_decel);
  p.gap_min = Meters::from_double(d.gap_min);
  p.follow_time_gap = Seconds::from_double(d.follow_time_gap);
  p.follow_restore_time = Seconds::from_double(d.follow_restore_time);
  p.follow_decel = MetersPerSecond2::from_double(d.follow_decel);
  p.lc_reason_dv = MetersPerSecond::from_double(d.lc_reason_dv);
  p.lc_reason_time = Seconds::from_double(d.lc_reason_time);
  p.lc_reason_headway = Seconds::from_double(d.lc_reason_headway);
  p.lc_leave_offset = Meters::from_double(d.lc_leave_offset);
  p.lc_leave_v_y = MetersPerSecond::from_double(d.lc_leave_v_y);
  p.lc_leave_hold_cycles =
      static_cast<uint32_t>(ct::round_nonneg(d.lc_leave_hold / params::kControl.cycle_time));
  p.lc_patience_dv = MetersPerSecond::from_double(d.lc_patience_dv);
  p.lc_patience_cycles =
      static_cast<uint32_t>(ct::round_nonneg(d.lc_patience_time / params::kControl.cycle_time));
  p.lc_hold_cycles = static_cast<uint32_t>(ct::round_nonneg(d.lc_hold_time / params::kControl.cycle_time));
  p.keep_right = d.keep_right != 0.0;
  p.vehicle = vehicle::Params{Meters::from_double(v.b_f), Meters::from_double(v.b_r),
                              MetersPerSecond::from_double(r.v_max)};
  p.default_length = Meters::from_double(v.length);
  p.default_width = Meters::from_double(v.width);
  return p;
}

constexpr bool every_model_in_range() {
  for (int i = 0; i < params::kModelCount; ++i) {
    if (check_params(*params::kModels[i]) != ParamsCheck::kOk) return false;
  }
  return true;
}
static_assert(every_model_in_range(), "a [model] section is outside the decision's supported ranges");

}  // namespace hlad::decision
