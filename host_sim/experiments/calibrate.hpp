// Calibration of the parameters the paper does not give (docs/model.md, "Calibration") against its
// Table V, and the
// paper's figures as data. Host only (double precision, NLopt).
//
//   - kTableV: the paper's Table V (HD-A, HLM-A, HD-B, HLM-B x 3 cases x 3 competitors), copied
//     cell by cell from Hang, Zhang, Lv, "Brain-Inspired Modelling and Decision-making for
//     Human-Like Autonomous Driving in Mixed Traffic Environment", Sec. V, Table V.
//   - run_interaction_set: the 9 interaction runs of one model with a run-time params::Model
//     (the firmware's ecu::make_config folded at run time, on the embedded loopback link).
//   - calibrate: NLopt (Nelder-Mead or BOBYQA, bounds) on the knobs of kKnobs, from a seed.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "firmware/cycle/ecu.hpp"
#include "hlad/params.hpp"
#include "host_sim/experiments/calib_properties.hpp"
#include "host_sim/experiments/tables.hpp"
#include "host_sim/loop/simulation.hpp"

namespace hlad::sim::calib {

// One cell column of Table V: a driver (HD-A, HLM-A, HD-B, HLM-B) in one case against one
// competitor. NaN where the paper writes "--".
struct PaperCell {
  int competitor;  // 1..3
  int case_no;     // 1..3
  const char* driver;
  double ttl_s, lct_s, sy_m, vx_max_mps, vx_avg_mps, kappa_avg;
};
inline constexpr double kNone = NAN;  // the paper's "--"

// Table V of the paper, row by row (Competitor-1, -2, -3), each case's HD-A HLM-A HD-B HLM-B.
inline const PaperCell kTableV[] = {
    // Competitor-1
    {1, 1, "HD-A", 4.33, 6.57, 0.61, 16.98, 15.06, 0.53},
    {1, 1, "HLM-A", 4.20, 6.60, 1.00, 16.66, 15.30, 0.53},
    {1, 1, "HD-B", 3.42, 5.88, 0.78, 16.82, 15.55, 0.52},
    {1, 1, "HLM-B", 3.45, 5.38, 1.00, 16.66, 15.62, 0.54},
    {1, 2, "HD-A", 3.28, 5.10, 0.76, 17.11, 15.95, 0.54},
    {1, 2, "HLM-A", 3.19, 5.15, 1.00, 16.67, 15.93, 0.54},
    {1, 2, "HD-B", 3.19, 5.08, 0.64, 17.08, 15.94, 0.53},
    {1, 2, "HLM-B", 3.16, 5.12, 1.00, 16.67, 15.94, 0.51},
    {1, 3, "HD-A", 7.91, kNone, kNone, 17.22, 12.29, 0.46},
    {1, 3, "HLM-A", 7.48, kNone, kNone, 16.61, 12.29, 0.47},
    {1, 3, "HD-B", 3.07, 5.21, 0.77, 17.23, 16.20, 0.55},
    {1, 3, "HLM-B", 3.02, 5.18, 1.00, 16.68, 16.12, 0.56},
    // Competitor-2
    {2, 1, "HD-A", 4.21, 6.69, 1.39, 17.19, 15.72, 0.57},
    {2, 1, "HLM-A", 4.00, 6.63, 1.00, 16.66, 15.81, 0.57},
    {2, 1, "HD-B", 3.19, 6.35, 0.79, 16.72, 15.93, 0.57},
    {2, 1, "HLM-B", 3.22, 5.12, 1.00, 16.66, 15.84, 0.56},
    {2, 2, "HD-A", 4.33, 6.80, 0.99, 17.26, 15.98, 0.56},
    {2, 2, "HLM-A", 4.03, 6.88, 1.00, 16.67, 15.97, 0.57},
    {2, 2, "HD-B", 3.33, 5.67, 0.84, 17.03, 16.05, 0.55},
    {2, 2, "HLM-B", 3.26, 5.37, 1.00, 16.67, 15.98, 0.55},
    {2, 3, "HD-A", 7.95, kNone, kNone, 15.76, 13.13, 0.49},
    {2, 3, "HLM-A", 7.44, kNone, kNone, 16.61, 12.56, 0.50},
    {2, 3, "HD-B", 3.37, 6.09, 0.96, 17.18, 16.19, 0.61},
    {2, 3, "HLM-B", 3.10, 5.35, 1.00, 16.68, 16.12, 0.60},
    // Competitor-3
    {3, 1, "HD-A", 3.56, 6.35, 0.98, 16.89, 15.70, 0.55},
    {3, 1, "HLM-A", 3.85, 6.19, 1.00, 16.66, 15.69, 0.54},
    {3, 1, "HD-B", 3.22, 4.92, 0.96, 16.99, 15.99, 0.60},
    {3, 1, "HLM-B", 3.21, 5.18, 1.00, 16.67, 15.90, 0.60},
    {3, 2, "HD-A", 3.18, 5.21, 0.99, 17.10, 16.09, 0.54},
    {3, 2, "HLM-A", 3.04, 5.00, 1.00, 16.66, 16.01, 0.51},
    {3, 2, "HD-B", 3.34, 5.74, 1.00, 17.14, 16.12, 0.60},
    {3, 2, "HLM-B", 3.29, 5.54, 1.00, 16.67, 16.06, 0.61},
    {3, 3, "HD-A", 3.56, 5.66, 1.35, 16.87, 15.79, 0.57},
    {3, 3, "HLM-A", 3.37, 5.63, 1.00, 16.63, 15.78, 0.56},
    {3, 3, "HD-B", 3.28, 5.49, 1.12, 17.23, 16.67, 0.55},
    {3, 3, "HLM-B", 2.90, 5.00, 1.00, 16.68, 16.15, 0.54},
};
inline constexpr const char* kTableVCitation =
    "Hang, Zhang, Lv, \"Brain-Inspired Modelling and Decision-making for Human-Like Autonomous "
    "Driving in Mixed Traffic Environment\", Sec. V, Table V";

// The cell of `driver` ("HD-A", "HLM-B", ...) in case_no against competitor; nullptr if none.
const PaperCell* paper_cell(int competitor, int case_no, const std::string& driver);
// "HD-A" for "HLM-A", "HD-B" for "HLM-B".
std::string human_of(const std::string& model);

// The paper's yielding pattern (Sec. V): HLM-A yields to Competitors 1 and 2 in case 3 (a late
// lane change after the competitor has passed); nowhere else does a model yield.
bool paper_yields(const std::string& model, int competitor, int case_no);

// ---- run-time parameter sets ----
// A model's run-time parameter set (a copy of a params::Model with its name).
struct ModelSet {
  std::string name;
  params::Model m{};
};
// The set of the compile-time file for `model`; false if there is no such model.
bool shipped_model(const std::string& model, ModelSet* out);

// The firmware Config of a run-time set ("" if valid, else why the firmware would refuse it).
std::string config_of(const ModelSet& s, ecu::Config* out);

// The embedded default (the firmware Ecu on the loopback bus) with a run-time Config.
std::unique_ptr<EcuLink> make_config_link(const ecu::Config& c);

// The 9 interaction runs (competitor 1..3 x case 1..3) of one set, on `jobs` threads.
std::vector<CaseResult> run_interaction_set(const ModelSet& s, int jobs);

// The trigger's anchors (docs/model.md, "Collision risk and trigger") on the fixed-point trigger of
// a parameter set: fires for a same-size neighbour
// alongside (|dx| <= one car length, equal speed, kappa 0.2..1, and kappa 0..1 at dx = 0), never
// 20 m behind at equal speed (kappa 0..1); and the decision's design anchors 10 m behind (HLM-A
// fires for kappa >= 0.6, HLM-B not up to 0.7). Returns the number of violated points.
int anchor_violations(const ecu::Config& c);

// The two-point model's order (docs/model.md, "Calibration"): the far point at least
// kFarPointLead further ahead in time than the near point, tau_F >= tau_N + kFarPointLead.
inline constexpr double kFarPointLead = 0.1;  // s | choice: 1.7 m apart at 16.67 m/s, a third of a car
bool preview_order_holds(const params::Model& m);

// ---- the error against Table V ----
struct CellError {
  int competitor = 0, case_no = 0;
  // Relative errors |sim - paper| / paper against the model's HLM column (NaN: not comparable).
  double ttl = 0, lct = 0, vx_avg = 0, kappa = 0;
  double sy_abs = 0;              // |SY_sim - SY_paper|, m
  bool crossed_mismatch = false;  // one of sim / paper has a value where the other has "--"
  bool collision = false;
};
struct ErrorSummary {
  std::vector<CellError> cells;
  double mean_ttl = 0, mean_lct = 0, mean_vx_avg = 0, mean_kappa = 0;  // over comparable cells
  double max_sy_abs = 0;
  int yield_mismatches = 0;
  int collisions = 0;
  double objective = 0;  // what the optimiser minimises (see calibrate.cpp)
  // The properties of the pair the candidate makes with the other model (calib_properties.hpp);
  // their penalty is part of the objective. Empty when not checked.
  PairCheck properties;
};
ErrorSummary table_v_error(const std::string& model, const std::vector<CaseResult>& runs);

// ---- the knobs ----
struct Knob {
  const char* name;  // entry in the [model] sections
  double lo, hi;     // documented bounds (calibrate.cpp says why)
  bool log_scale;    // searched on log(value)
  const char* why;
};
const std::vector<Knob>& knobs();
double get_knob(const params::Model& m, const std::string& name);
void set_knob(params::Model* m, const std::string& name, double v);

struct Options {
  std::string model = "HLM-A";
  uint32_t seed = 1;
  int max_evals = 200;
  int jobs = 2;
  bool bobyqa = false;  // default Nelder-Mead (the objective is piecewise constant in places)
  bool progress = true;
  // Start values instead of the file's (knob names or [model] fields), e.g. {"k_c", 1.0}.
  std::vector<std::pair<std::string, double>> start;
  // Fit only these knobs (empty: all of knobs()); the others stay at their start values.
  std::vector<std::string> only;
  // The properties the tests check of the pair (calib_properties.hpp) in the objective.
  bool properties = true;
  // The other model's set (the pair's partner): the file's with these values.
  std::vector<std::pair<std::string, double>> partner_start;
};
struct Result {
  ModelSet before, after;
  ErrorSummary error_before, error_after;
  int evals = 0;
  double wall_s = 0.0;
  std::string nlopt_status;
  std::string error;  // non-empty: failed
};
Result calibrate(const Options& o);

// The set of `model` from the file with `start` applied (knob names or [model] fields; the weights
// a gain moved rounded as a fit's are); "" or what is wrong.
std::string start_set(const std::string& model, const std::vector<std::pair<std::string, double>>& start,
                      ModelSet* out);
// The other model of the pair ("HLM-B" for "HLM-A" and the reverse).
std::string partner_of(const std::string& model);

// The [model] section's calibration note: how its "calibrated" entries were fitted (the command
// with o's model, seed, budget and options, and the date).
std::vector<std::string> calibration_note(const Options& o, const std::string& date);

// Writes the fitted knobs (and the W bounds they scale) into the parameter file at `path`, keeping
// its layout: each changed entry gets the source "calibrated" and its section the calibration
// note. Nothing is written when no value changed.
bool write_fitted(const std::string& path, const Result& r, const Options& o, const std::string& date,
                  std::string* err);

// The source of every entry the calibration writes (its section's note says how it was fitted).
inline constexpr const char* kCalibratedSource = "calibrated";

// The parameter file in the source tree (HLAD_PARAMS_FILE, set by the build).
std::string params_file_path();

}  // namespace hlad::sim::calib
