// The scenario flags of every command that runs a scene (run, drive), parsed in one place:
//   --scenario constant-speed|interaction|curve|three-lane|highway|lanes --case N
//   --model HLM-A|HLM-B [--competitor 1|2|3] [--lanes N] [--lane-width W] [--duration S] [--out DIR]
#pragma once

#include <string>

#include "host_sim/loop/scenario.hpp"

namespace hlad::sim::cli {

struct ScenarioArgs {
  ScenarioId id;
  double duration_s = kRunDuration;
  std::string out_dir;
  bool have_set = false, have_case = false, have_model = false, have_competitor = false;
  bool have_duration = false;  // else the scene's own (run_duration)
};

enum class Taken { kNo, kYes, kError };

// When argv[*i] is one of the flags above, reads it and its value (advances *i) and returns kYes;
// kNo for any other argument; kError with *err naming the flag and the value.
Taken take_scenario_flag(int argc, const char* const* argv, int* i, ScenarioArgs* a, std::string* err);

// "" when --scenario, --case and --model were all given, else "FLAG is required".
std::string missing_scenario_flag(const ScenarioArgs& a);

}  // namespace hlad::sim::cli
