// Every case of both sets for both models, run (in parallel, deterministic), and printed in the
// paper's layout: Table III (constant-speed set) and Table V (interaction set).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "host_sim/loop/simulation.hpp"

namespace hlad::sim {

struct CaseResult {
  ScenarioId id;
  Metrics metrics;
  RunFacts facts;
  std::string error;
};

// All 36 runs in a fixed order: constant-speed cases 1..9 x models, then interaction
// competitor 1..3 x cases 1..3 x models.
std::vector<ScenarioId> all_cases();

// Where each run's files go: DIR/runs/<run_name>.
std::string run_dir(const std::string& dir, const std::string& run_name);

// Runs ids on `jobs` threads, each with its own link from make_link; results in ids' order.
// out_dir non-empty: each run's files go to run_dir(out_dir, run_name(id)) (no can.log).
std::vector<CaseResult> run_cases(const std::vector<ScenarioId>& ids, int jobs,
                                  const std::function<std::unique_ptr<EcuLink>()>& make_link,
                                  const std::string& out_dir, bool progress);

std::string format_table_iii(const std::vector<CaseResult>& r);
std::string format_table_v(const std::vector<CaseResult>& r);
std::string metrics_csv(const std::vector<CaseResult>& r);

}  // namespace hlad::sim
