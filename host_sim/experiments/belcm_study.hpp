// What the BELCM learns (docs/belcm.md): the firmware's lateral controller and lane path in
// closed loop with the host plant at a held speed, learning on, frozen at the initial weights, and
// with Table IV's rule, under the disturbances a real car meets (crosswind, bank, steering offset,
// steering-ratio error, a heavier car), at 12, 16.67 and 25 m/s, lane keeping and lane changes.
// Not the ECU cycle: the ECU's speed limit (16.67 m/s) would hold the car below 25 m/s, so the
// study drives the steering module directly and commands a_x = 0 (the plant has no drag).
#pragma once

#include <string>
#include <vector>

#include "host_sim/loop/plant.hpp"

namespace hlad::sim {

// One disturbance of the study (the plant's parameters; the controller's stay as shipped).
struct StudyDisturbance {
  const char* tag;   // file-name tag
  const char* name;  // table label
  PlantDisturbance plant;
  bool biased;  // a steady side force or offset: the steady error is the goal's measure
};
// The study's disturbances, each on the compliant-tyre plant (nominal: no force, 1500 kg).
std::vector<StudyDisturbance> study_disturbances();

enum class Manoeuvre { kKeep, kChange };
// kNoGate, kNoTrim: the shipped rule with learn_hold = 0 / without the trim limit (the ablation).
enum class Variant { kFrozen, kLearning, kTableIV, kNoGate, kNoTrim };
const char* variant_name(Variant v);

// The metrics of one run (docs/belcm.md, "Metrics").
struct StudyRow {
  std::string model, disturbance;
  double speed = 0.0;
  Manoeuvre manoeuvre = Manoeuvre::kKeep;
  Variant variant = Variant::kFrozen;
  double rms = 0.0;            // m, keep: RMS of Y - Y_lane after the first 10 s
  double steady = 0.0;         // m, mean Y - Y_lane over the last 10 s (keep) / before the change (change)
  double steady_target = 0.0;  // m, change: mean Y - Y_lane over the 5 s before the return
  double invisible = 0.0;      // m, the part of `steady` the near point cannot see: -tau_N v_x phi
  double peak = 0.0;           // m, largest |Y - Y_lane| (keep)
  double settle = -1.0;        // s, keep: until |Y - Y_lane - steady| <= 0.1 |steady| + 0.01 m for good;
                               // change: the worse lane change, until within 0.1 m of the steady offset
  double overshoot = 0.0;      // m, change: the larger overshoot beyond the target lane centre
  double a_lat = 0.0;          // m/s^2, largest |v_x r| (change: from the first lane change on)
  double xi_end[3] = {1.0, 1.0, 1.0};  // xi_i at the end over its initial value
  double projected = 0.0;              // share of the steps in which a bound changed a weight
  double trim_limited = 0.0;           // share of the steps with the learned trim at learn_trim_max
};

struct BelcmStudyOptions {
  std::string out;  // DIR: belcm_study.csv, belcm.md, traces/, plots/ ("" writes nothing)
  int threads = 2;
};

// Every model x speed x disturbance x manoeuvre x variant; the traces (10 Hz) and, with an out
// directory, the files. Deterministic (no noise, no threads' order in the results).
std::vector<StudyRow> run_belcm_study(const BelcmStudyOptions& o);

// The Markdown document (docs/belcm.md): how it was made, the goal table, every metric.
std::string belcm_study_markdown(const std::vector<StudyRow>& rows);
std::string belcm_study_csv(const std::vector<StudyRow>& rows);

// gnuplot pages of the traces under DIR/traces into DIR/plots; the number written or -1 (*err).
int write_belcm_plots(const std::string& dir, std::string* err);

}  // namespace hlad::sim
