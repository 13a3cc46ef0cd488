// The properties a calibrated pair of sets must keep beside Table V (docs/calibration.md, "What
// the tests require of a calibrated set"): what the steering, closed-loop and lane tests check of
// the parameters, measured on run-time sets and held to the tests' bounds less a margin, so that
// the fit stays away from the edges instead of landing on one. Host only.
//
//   - measure_model: one set's figures (the steering's closed-loop lane change through its lane
//     path, at 30 m/s, the weight-box corners, the fixed step against the double reference, the
//     halving of a steering offset; the constant-speed runs, the highway and the curve scenes).
//   - check_pair: the properties of HLM-A's and HLM-B's figures together (HLM-B faster than HLM-A
//     included), each with its test bound and the fit's bound.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hlad/params.hpp"

namespace hlad::sim::calib {

// A closed-loop lane change of the steering alone (the fixed-point controller on the fixed-point
// vehicle model, Y_N along the model's lane path).
struct LaneChangeFigures {
  double ttl = -1.0;     // s from the switch to crossing the middle of the move
  double settle = -1.0;  // s until |Y - Y_target| <= 0.1 m for good (-1: never)
  double overshoot = 0.0;
  double a_lat = 0.0;  // peak |v_x r|
};

struct ModelFigures {
  std::string name;
  bool ok = false;  // false: the set is refused (error says why)
  std::string error;
  LaneChangeFigures lane_change[3][2];  // 12 / 14 / 16 m/s, left / right, the shipped rule
  double a_lat_30 = 0.0;                // peak of the lane changes at 30 m/s (both directions)
  // The weight-box corners (learning off, Y_N jumps), worst over corners, speeds and directions.
  double corner_overshoot[2] = {0, 0}, corner_a_lat[2] = {0, 0};  // [shipped rule, Table IV's]
  bool corner_settled[2] = {true, true};
  // Fixed against double on recorded sequences, worst over the recordings, [rule]: delta*, delta_f,
  // ES, dtheta_F, xi (the shipped rule: relative to 1e-6 of the box), W_Ath (Table IV's rule).
  double fx_star[2] = {0, 0}, fx_out[2] = {0, 0}, fx_es[2] = {0, 0}, fx_dth[2] = {0, 0};
  double fx_xi_share[2] = {0, 0};  // worst |d xi| over its bound
  double fx_w_th = 0.0;            // Table IV's rule
  // A 0.2 deg steering offset, lane keeping 120 s: worst |learning / frozen| steady error ratio,
  // and whether a bound acted or the learner overcompensated.
  double offset_ratio = 0.0;
  bool offset_clean = true;
  // Closed-loop scenes (filled when measured with runs).
  bool runs = false;
  std::optional<double> cs_ttl[9], cs_lct[9];
  double cs_vx[9] = {};
  double cs_min_gap = 1e9;
  double highway_a_lat = 0.0, highway_min_gap = 1e9;
  // The curve scene at 16.67 and 25 m/s: the largest lane-keeping offset on the arc after the
  // entry transient (before the change), the end's offset from the target lane's centre (99 m:
  // not in lane 1), the peak lateral acceleration, the smallest gap.
  double curve_keep[2] = {0, 0}, curve_end[2] = {0, 0}, curve_a_lat[2] = {0, 0}, curve_min_gap = 1e9;
  // The SUMO study's curved road driven alone at its 16.67 m/s: the largest lane-keeping offset
  // with the curves' entries and exits counted, as test_traffic_roads counts it.
  double road_keep = 0.0;
};

// Measures one set. `runs`: also the 9 constant-speed runs and the highway scene (on `jobs`
// threads); without them the pair's run properties are skipped.
ModelFigures measure_model(const params::Model& m, bool runs, int jobs);

struct Property {
  std::string name;
  double value = 0.0;
  double test_bound = 0.0;  // the test's own bound
  double fit_bound = 0.0;   // the fit's: the test's with the margin
  bool upper = true;        // value must be <= the bound (else >=)
  double scale = 1.0;       // the margin: how far beyond the fit's bound counts as one unit
  bool fit_holds() const { return upper ? value <= fit_bound : value >= fit_bound; }
  bool test_holds() const { return upper ? value <= test_bound : value >= test_bound; }
  double excess() const {
    return fit_holds() ? 0.0 : (upper ? value - fit_bound : fit_bound - value) / scale;
  }
};

struct PairCheck {
  std::vector<Property> items;
  double penalty = 0.0;  // added to the objective
  int fit_violations = 0, test_violations = 0;
};

// The properties of the pair (HLM-A's figures, HLM-B's).
PairCheck check_pair(const ModelFigures& a, const ModelFigures& b);

// One line per property (or only the violated ones).
std::string format_check(const PairCheck& c, bool only_violations);

}  // namespace hlad::sim::calib
