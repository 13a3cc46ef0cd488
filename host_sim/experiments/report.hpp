// The human-likeness report: the simulated interaction set beside the paper's Table V, cell by
// cell with relative errors, the means per metric and model, the TS of each lane change against
// the other model's, and the paper's qualitative findings checked one by one; and docs/results.md,
// the same comparison after the table of all 36 runs, free of anything that depends on where the
// runs were written (a test compares it with the checked-in file).
//
// Its numbers come from DIR/metrics.csv (as `hlad-sim tables` writes it), the yielding flags from
// DIR/runs/<run>/metrics.json, the trajectories for TS from DIR/runs/<run>/trajectory.csv.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace hlad::sim::report {

// One metrics.csv row.
struct CsvRow {
  std::string set, model;
  int case_no = 0, competitor = 0;
  std::optional<double> ttl_s, lct_s, sy_m;
  double vx_max_mps = 0, vx_avg_mps = 0, kappa_avg = 0, min_gap_m = 0;
};
// "" on success, else the error (file:line).
std::string read_metrics_csv(const std::string& path, std::vector<CsvRow>* out);

// The summary per model.
struct ModelSummary {
  std::string model;
  double mean_ttl = 0, mean_lct = 0, mean_vx_avg = 0, mean_kappa = 0;              // vs the HLM column
  double mean_ttl_hd = 0, mean_lct_hd = 0, mean_vx_avg_hd = 0, mean_kappa_hd = 0;  // vs HD
  double max_sy_abs = 0;
  int yield_ok = 0, yield_cells = 0;
  bool target_met = false;  // the four means <= 10 %, SY within 0.1 m, the yielding pattern
};

struct Report {
  std::string markdown;  // report.md (with the figures of DIR/plots)
  std::string summary;   // the summary section alone (summary.md)
  std::string results;   // results.md (docs/results.md)
  std::vector<ModelSummary> models;
  int findings_passed = 0, findings_total = 0;
};

// Builds the report from DIR (see above); params_path is the parameter file it cites.
// "" on success, else the error.
std::string build(const std::string& dir, const std::string& params_path, Report* out);

}  // namespace hlad::sim::report
