// `hlad-sim run`'s argument parser (host_sim/cli/run_args.hpp).
#include "host_sim/cli/run_args.hpp"

#include <cstring>

#include "host_sim/cli/args.hpp"
#include "host_sim/cli/scenario_args.hpp"

namespace hlad::sim {
namespace {

// The run's own flags (after the scenario's): false with *err.
bool take_run_flag(int argc, const char* const* argv, int* i, RunArgs* a, std::string* err) {
  const char* f = argv[*i];
  if (std::strcmp(f, "--realtime") == 0) {
    a->realtime = true;
    return true;
  }
  const bool valued =
      std::strcmp(f, "--can") == 0 || std::strcmp(f, "--ecu") == 0 || std::strcmp(f, "--fault") == 0;
  if (!valued) {
    *err = std::string("unknown argument '") + f + "'";
    return false;
  }
  std::string v;
  if (!cli::take_value(argc, argv, i, &v, err)) return false;
  if (std::strcmp(f, "--can") == 0) {
    a->can_iface = v;
  } else if (std::strcmp(f, "--ecu") == 0) {
    a->ecu_path = v;
  } else {
    FaultSpec spec;
    if (!parse_fault_spec(v, &spec, err)) return false;
    a->faults.push_back(spec);
  }
  return true;
}

// What no single flag can check: the required ones, the scenario, HIL-only flags, fault times.
std::string check(const cli::ScenarioArgs& s, const RunArgs& a) {
  std::string missing = cli::missing_scenario_flag(s);
  if (missing.empty() && a.out_dir.empty()) missing = "--out is required";
  if (!missing.empty()) return missing;
  const std::string invalid = validate(a.id);
  if (!invalid.empty()) return invalid;
  if (a.realtime && a.can_iface.empty()) return "--realtime applies to HIL runs (--can IFACE) only";
  for (const FaultSpec& f : a.faults) {
    if (f.start_s >= a.duration_s) return "--fault '" + f.text + "': starts after the end of the run";
  }
  return "";
}

}  // namespace

int parse_run_args(int argc, const char* const* argv, RunArgs* args, std::string* err) {
  RunArgs a;
  cli::ScenarioArgs s;
  for (int i = 1; i < argc; ++i) {
    if (cli::is_help(argv[i])) {
      a.help = true;
      *args = a;
      return 0;
    }
    const cli::Taken taken = cli::take_scenario_flag(argc, argv, &i, &s, err);
    if (taken == cli::Taken::kError) return cli::kUsage;
    if (taken == cli::Taken::kNo && !take_run_flag(argc, argv, &i, &a, err)) return cli::kUsage;
  }
  a.id = s.id;
  a.duration_s = s.have_duration ? s.duration_s : run_duration(s.id);
  a.out_dir = s.out_dir;
  *err = check(s, a);
  if (!err->empty()) return cli::kUsage;
  *args = a;
  return 0;
}

}  // namespace hlad::sim
