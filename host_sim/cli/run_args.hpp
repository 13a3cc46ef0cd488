// The command line of `hlad-sim run` as a function (fuzzed by tests/fuzz/fuzz_cli.cpp):
//   --scenario constant-speed|interaction --case N --model HLM-A|HLM-B [--competitor 1|2|3]
//   --out DIR [--can IFACE [--realtime] [--ecu PATH]] [--duration S] [--fault SPEC]...
#pragma once

#include <string>
#include <vector>

#include "host_sim/loop/faults.hpp"
#include "host_sim/loop/scenario.hpp"

namespace hlad::sim {

struct RunArgs {
  ScenarioId id;
  double duration_s = kRunDuration;
  std::string out_dir;
  std::string can_iface;
  std::string ecu_path;
  bool realtime = false;
  bool help = false;
  std::vector<FaultSpec> faults;
};

// argv[0] is "run". 0: parsed (args->help: print the usage); 2 (cli::kUsage): *err says what is
// wrong. Faults must start before the end of the run.
int parse_run_args(int argc, const char* const* argv, RunArgs* args, std::string* err);

}  // namespace hlad::sim
