// Lane-change decision (paper Sec. IV, Eq. 22-39; SPEC 4-5): the APF risk of the neighbour and its
// event trigger, the cost of Eq. 26-36, the discrete dynamic game between the host (HV) and the
// neighbour in the target lane (NV), the scene interpretation that finds the players, and the
// decision state machine (lane keeping / lane change / abort) that hands Y_N to the steering and
// a_x to the longitudinal control.
//
// Formats: positions, speeds, accelerations Q16; angles Q24; kappa Q16 in [0, 1]; costs Cost
// (Q21.10, see below); the APF field Q16. No floating point at run time: make_params folds the
// parameter file into fixed point at compile time.
#pragma once

#include <cstdint>

#include "firmware/fixed/compile_time.hpp"
#include "firmware/fixed/units.hpp"
#include "firmware/vehicle/vehicle_model.hpp"
#include "hlad/params.hpp"

namespace hlad::decision {

// Cost format Q21.10 (range +-2.1e6, step 1e-3). Per horizon sample the largest realistic term is
// (1-kappa)*k_slat*(omega_vlat*v_max^2 + omega_slat/eps_gap) + kappa*vartheta*k_e*v_max^2
// = 80*(3*278 + 8) + 0.1*15*278 = 67.8e3 (HLM-A, speeds clamped to [0, v_max] by the prediction),
// times 6 samples = 4.1e5: 5x inside the range, so no reachable state saturates (make_params
// checks the bound for the actual parameters). Q16 would saturate at 32768 in the same case.
using Cost = Fixed<int32_t, 10>;

// ---- the strategy sets and the horizon (SPEC 5 [choice]) ----
inline constexpr int kAxCount = 13;                        // a_x = -4 .. +2 in 0.5 steps
inline constexpr int kHorizonSamples = 6;                  // 3 s evaluated every 0.5 s
// Host model steps per sample. One 0.5 s Heun step: with pred_t_yaw = 0.5 s the yaw loop is
// dead-beat and the lateral loop (dt / pred_t_lat = 0.42) well damped. Measured on the same law:
// Y within 0.4 m of a 1/16 s integration (two 0.25 s steps: 0.16 m, for 156 more model steps per
// solve, which the cycle budget does not afford).
inline constexpr int kHostSubsteps = 1;
inline constexpr int kRowsPerAlpha = kAxCount;
inline constexpr int kMaxRows = 2 * kRowsPerAlpha;         // alpha in {0, alpha_side}, see Situation
inline constexpr int kMaxCols = kAxCount;                  // the NV chooses a_x only
inline constexpr int kMaxObjects = 16;                     // fixed-size object list of the inputs
inline constexpr int kCyclesPerSolve = 10;                 // 10 ms cycles per solve: 10 Hz
inline constexpr Period kSampleDt = Period::from_double(0.5);
inline constexpr Period kHostSubDt = Period::from_double(0.5 / kHostSubsteps);
inline constexpr MetersPerSecond2 kAxMin = MetersPerSecond2::from_double(-4.0);
inline constexpr MetersPerSecond2 kAxStep = MetersPerSecond2::from_double(0.5);
static_assert(kHorizonSamples * kHostSubsteps <= vehicle::kMaxPredictionSteps, "prediction storage");

// Compile-time work of one full solve (worst case: every row in the set, every trigger test in the
// band where it needs exp). The lead's cycle budget is checked against these in tests/bench.
inline constexpr int kModelStepsPerSolve =
    kMaxCols * kHorizonSamples + kMaxRows * kHorizonSamples * kHostSubsteps;   // 78 + 156 = 234
inline constexpr int kPairSamplesPerSolve = kMaxRows * kMaxCols * kHorizonSamples;  // 2028
inline constexpr int kApfEvalsPerSolve = kRowsPerAlpha * kMaxCols * kHorizonSamples; // 1014
inline constexpr int kCostSamplesPerSolve =
    kMaxRows * kHorizonSamples + kMaxCols * kHorizonSamples + kRowsPerAlpha * kMaxCols * kHorizonSamples;

constexpr MetersPerSecond2 ax_of(int k) { return kAxMin + kAxStep.mul_int(k); }

// Deliberately undefined: reached only by make_params in a constant expression when a parameter is
// out of its supported range, which turns the mistake into a compile error.
void decision_params_out_of_range();

struct Params {
  // road (SPEC 0)
  Meters lane_width;
  Meters right_lane_centre;
  Meters right_road_edge;
  Meters left_road_edge;
  MetersPerSecond v_max;
  int lane_count;
  // cost (Eq. 26-36, Table IV) and its choices (SPEC 5)
  Q16 k_slog, k_slat, k_e;
  Q16 omega_vlog, omega_slog, omega_vlat, omega_slat;
  Q16 vartheta;       // normalisation of Gamma_e
  Q16 k_c;            // comfort weight (0: the paper's cost)
  Q16 eps_gap;        // m^2, epsilon of Eq. 28/31 (>= 1, see Cost)
  Cost tie_tolerance;
  // APF (Eq. 22-24) and trigger (Eq. 25)
  int apf_a;          // integer shape exponent 1..4
  Q16 apf_b_x, apf_b_y;
  Q16 apf_lambda0;    // s^2
  Seconds apf_eps;    // s
  Q16 apf_y_sf;
  Seconds ttc_max;
  Q16 apf_log_cut;    // ln(lambda0 / (eps^2 * Y_sf)): above q^a >= this + kappa nothing can fire
  Q16 apf_log_sure;   // ln(lambda0 / ((ttc_max+eps)^2 * Y_sf)): below this - kappa it always fires
  Q16 apf_cap_rhs;    // Y_sf * (ttc_max + eps)^2, s^2: the trigger's bound at the TTC cap
  // the host predictor's lane-change law (documented in game.cpp)
  Seconds pred_t_lat, pred_t_yaw;
  Q16 pred_inv_t_lat;       // 1 / pred_t_lat, 1/s
  Q16 pred_l_over_t_yaw;    // (b_f + b_r) / pred_t_yaw, m/s
  Radians pred_yaw_max;
  MetersPerSecond pred_v_min;
  Meters lc_done_tol;
  // Safety rules beyond the paper's cost (documented in game.cpp and decision.cpp):
  // the overlap exclusion's margins (every vehicle of the scene) and the abort rule's stop check.
  Meters overlap_margin_x, overlap_margin_y;
  MetersPerSecond2 abort_decel;   // > 0, braking assumed for an abort
  Seconds abort_t_react;          // dead time before that braking acts
  Meters abort_margin;            // bumper gap left after the stop
  // vehicle: the prediction model clamps speed to [0, v_max] (SPEC 5 [choice])
  vehicle::Params vehicle;
  Meters default_length, default_width;
};

constexpr Params make_params(const params::Model& m) {
  const params::Road& r = params::kRoad;
  const params::Vehicle& v = params::kVehicle;
  const params::Decision& d = params::kDecision;
  if (m.apf_a < 1.0 || m.apf_a > 4.0 || static_cast<double>(static_cast<int>(m.apf_a)) != m.apf_a ||
      d.eps_gap < 1.0 || d.pred_v_min < 1.0 || d.overlap_margin_x < 0.0 || d.overlap_margin_y < 0.0 ||
      d.abort_decel < 0.5 || d.abort_decel > 10.0 || d.abort_t_react < 0.0 || d.abort_t_react > 5.0 ||
      d.abort_margin < 0.0 || m.apf_eps < 0.1 || m.apf_y_sf <= 0.0 || m.apf_lambda0 <= 0.0) {
    decision_params_out_of_range();
  }
  // Cost format bound (see Cost): the worst horizon sum must stay below half the range.
  const double w_lat = m.k_slat * (m.omega_vlat * r.v_max * r.v_max + m.omega_slat / d.eps_gap);
  const double w_log = m.k_slog * (m.omega_vlog * r.v_max * r.v_max + m.omega_slog / d.eps_gap);
  const double w_e = m.vartheta * m.k_e * r.v_max * r.v_max + m.k_c * 16.0;
  const double worst = kHorizonSamples * ((w_lat > w_log ? w_lat : w_log) + w_e);
  if (worst > 0.5 * (2147483647.0 / 1024.0)) {
    decision_params_out_of_range();
  }
  const double log_l = ct::ln(m.apf_lambda0 / m.apf_y_sf);
  int lanes = 0;  // lanes that fit between the road edges (2 on the SPEC road)
  for (int k = 1; k <= 8; ++k) {  // bounded
    if (r.right_road_edge + k * r.lane_width <= r.left_road_edge + 1e-6) {
      lanes = k;
    }
  }
  Params p{};
  p.lane_width = Meters::from_double(r.lane_width);
  p.right_lane_centre = Meters::from_double(r.right_lane_centre);
  p.right_road_edge = Meters::from_double(r.right_road_edge);
  p.left_road_edge = Meters::from_double(r.left_road_edge);
  p.v_max = MetersPerSecond::from_double(r.v_max);
  p.lane_count = lanes;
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
  p.pred_v_min = MetersPerSecond::from_double(d.pred_v_min);
  p.lc_done_tol = Meters::from_double(d.lc_done_tol);
  p.overlap_margin_x = Meters::from_double(d.overlap_margin_x);
  p.overlap_margin_y = Meters::from_double(d.overlap_margin_y);
  p.abort_decel = MetersPerSecond2::from_double(d.abort_decel);
  p.abort_t_react = Seconds::from_double(d.abort_t_react);
  p.abort_margin = Meters::from_double(d.abort_margin);
  p.vehicle = vehicle::Params{Meters::from_double(v.b_f), Meters::from_double(v.b_r),
                              MetersPerSecond::from_double(r.v_max)};
  p.default_length = Meters::from_double(v.length);
  p.default_width = Meters::from_double(v.width);
  return p;
}

// One tracked vehicle (positions in the ground frame, CG).
struct VehicleObs {
  bool valid;
  Meters x, y;
  MetersPerSecond v_x;
  Radians yaw;
  Q16 kappa;            // estimated aggressiveness, [0, 1]
  Meters length, width;
  uint8_t track_id;
};

// What the game needs: the host and the three other vehicles that enter its costs.
struct Situation {
  VehicleObs host;           // host kappa in host.kappa
  VehicleObs leader;         // host's leader in the reference lane (valid = false: none)
  // NV: the closest target-lane vehicle not entirely ahead of the host (behind or alongside; the
  // game's 2nd player, interpret_scene). A vehicle entirely ahead is the target-lane leader (LV).
  VehicleObs neighbour;
  VehicleObs nv_leader;      // the NV's own leader; without an NV, the target-lane leader
  Meters y_lane;             // centre of the reference lane (alpha is relative to it)
  // The lane-change direction the game considers: -1 (left) or +1 (right); 0 = none (only lane
  // keeping). On the SPEC road (two lanes) at most one direction stays on the road.
  int8_t alpha_side;
  // true: only the rows of fixed_alpha (0 or alpha_side) are in the host's set: a change in
  // progress (a_x only), an abort or an inhibited / triggered start (lane keeping only).
  bool alpha_fixed;
  int8_t fixed_alpha;
};

enum class SolutionKind : uint8_t { kNone = 0, kNash = 1, kSecurity = 2 };

struct GameResult {
  int8_t alpha;
  MetersPerSecond2 hv_ax;
  MetersPerSecond2 nv_ax;
  SolutionKind kind;
  Cost hv_cost;
  Cost nv_cost;
  int nash_count;
};

// ---- APF (Eq. 22-24) ----
// The field's shape for one neighbour (per solve: depends on the NV's kappa and size).
struct ApfShape {
  uint32_t inv_2sx2_q30;  // 1/(2 sigma_x^2), 1/m^2 (sigma >= 0.5 m)
  uint32_t inv_2sy2_q30;  // 1/(2 sigma_y^2), 1/m^2
  Q16 lam_num;            // lambda0 * e^kappa, s^2
  Q16 kappa;
};
ApfShape apf_shape(const Params& p, const VehicleObs& nv);
// TTC (SPEC 4): longitudinal centre gap / closing speed when closing, else capped at ttc_max.
Seconds apf_ttc(const Params& p, Meters x_host, MetersPerSecond v_host, Meters x_nv,
                MetersPerSecond v_nv);
// The field of the NV at the host's position (Eq. 22), Q16.
Q16 apf_field(const Params& p, const ApfShape& s, Meters dx, Meters dy, Seconds ttc);
// Eq. 25: field > Y_sf, with the TTC from the longitudinal gap and the closing speed computed
// only where the answer depends on it. Same arithmetic as apf_field where it is not certain.
bool apf_fires(const Params& p, const ApfShape& s, Meters dx, Meters dy, Meters gap,
               MetersPerSecond closing);
// Convenience: field of nv at the host (both states).
Q16 apf_risk(const Params& p, const VehicleObs& host, const VehicleObs& nv);

// ---- the abort rule's kinematic check (SPEC 4 refined [choice], see decision.cpp) ----
// true when the host can still stop behind the origin-lane leader: no leader, not closing, or the
// bumper gap exceeds v_c * abort_t_react + v_c^2 / (2 abort_decel) + abort_margin, v_c the closing
// speed (leader at constant speed).
bool can_stop_behind(const Params& p, const VehicleObs& host, const VehicleObs& leader);
// Its kernel on a bumper gap and a closing speed (no division; also used along the game's rows).
bool stop_check(const Params& p, Meters gap, MetersPerSecond closing);

// ---- scene interpretation ----
struct SideScene {
  // NV: nearest (|dx|) target-lane vehicle whose rear bumper is behind the host's front bumper
  // (behind or alongside); index into the object list, -1: none.
  int8_t nv_index;
  // The NV's leader (nearest ahead of the NV); with no NV, the target-lane leader (the nearest
  // vehicle entirely ahead of the host). -1: none.
  int8_t nv_leader_index;
};
struct Scene {
  int8_t lane;              // reference lane index (0 = rightmost), -1 if off the lanes
  int8_t leader_index;      // -1: none
  SideScene left, right;
};
// Lane index of a lateral position (nearest centre), -1 when outside the lanes.
int lane_of(const Params& p, Meters y);
Meters lane_centre(const Params& p, int lane);
Scene interpret_scene(const Params& p, const vehicle::State& ego, int ref_lane,
                      const VehicleObs (&objects)[kMaxObjects]);

// ---- the public face for the cycle ----
enum class LcState : uint8_t { kLaneKeeping = 0, kLaneChange = 1, kAbort = 2 };

struct Inputs {
  vehicle::State ego;
  Q16 ego_kappa;
  VehicleObs objects[kMaxObjects];
  bool lane_change_inhibited;   // degraded mode: no new lane change starts
};

struct Outputs {
  Meters y_target;              // Y_N for the steering (target lane centre)
  MetersPerSecond2 a_x;         // for the longitudinal control
  int8_t alpha;                 // the lane change in progress (0: none), for the status frame
  uint8_t lc_state;             // LcState
  Q16 apf_risk;                 // field of the target-side neighbour at the host
  bool trigger;                 // Eq. 25 fires now
  SolutionKind solution;        // kind of the last applied solve
};

}  // namespace hlad::decision

#include "firmware/decision/game.hpp"

namespace hlad::decision {

class Decider {
 public:
  void configure(const Params& p);
  void reset();
  // One slice of the game per call (every 10 ms); a new decision every kCyclesPerSolve calls.
  Outputs step(const Inputs& in);
  const GameSolver& solver() const { return solver_; }

 private:
  Situation build_situation(const Inputs& in, const Scene& sc, int ref_lane, int8_t side,
                            bool allow_change) const;
  Params params_{};
  GameSolver solver_{};
  LcState state_ = LcState::kLaneKeeping;
  int8_t lc_alpha_ = 0;
  int8_t origin_lane_ = -1;
  int8_t target_lane_ = -1;
  int cycle_ = 0;
  MetersPerSecond2 a_x_ = MetersPerSecond2::zero();
  SolutionKind last_kind_ = SolutionKind::kNone;
  bool configured_ = false;
};

}  // namespace hlad::decision
