#include "host_sim/cli/scenario_args.hpp"

#include <cstring>

#include "host_sim/cli/args.hpp"

namespace hlad::sim::cli {
namespace {

constexpr double kMaxDuration = 3600.0;  // s, the longest run the simulator accepts

bool parse_flag(const char* flag, const std::string& v, ScenarioArgs* a, std::string* err) {
  if (std::strcmp(flag, "--scenario") == 0) {
    a->have_set = parse_set(v, &a->id.set);
    if (!a->have_set)
      *err = "--scenario must be constant-speed, interaction, curve, three-lane, highway or lanes (got '" +
             v + "')";
    return a->have_set;
  }
  if (std::strcmp(flag, "--case") == 0) {
    a->have_case = parse_int(v, &a->id.case_no);
    if (!a->have_case) *err = "--case needs a number (got '" + v + "')";
    return a->have_case;
  }
  if (std::strcmp(flag, "--lanes") == 0) {
    if (!parse_int(v, &a->id.lanes) || a->id.lanes < 1 || a->id.lanes > 8) {
      *err = "--lanes must be 1..8 (got '" + v + "')";
      return false;
    }
    return true;
  }
  if (std::strcmp(flag, "--lane-width") == 0) {
    if (!parse_double(v, &a->id.lane_width) || !(a->id.lane_width >= kSceneLaneWidthMin) ||
        !(a->id.lane_width <= kSceneLaneWidthMax)) {
      *err = "--lane-width must be in [2.5, 5] m (got '" + v + "')";
      return false;
    }
    return true;
  }
  if (std::strcmp(flag, "--model") == 0) {
    a->id.model = v;
    a->have_model = true;
    return true;
  }
  if (std::strcmp(flag, "--competitor") == 0) {
    a->have_competitor = parse_int(v, &a->id.competitor) && a->id.competitor >= 1 && a->id.competitor <= 3;
    if (!a->have_competitor) *err = "--competitor must be 1, 2 or 3 (got '" + v + "')";
    return a->have_competitor;
  }
  if (std::strcmp(flag, "--duration") == 0) {
    if (!parse_double(v, &a->duration_s) || !(a->duration_s > 0.0) || a->duration_s > kMaxDuration) {
      *err = "--duration must be in (0, 3600] s (got '" + v + "')";
      return false;
    }
    a->have_duration = true;
    return true;
  }
  a->out_dir = v;  // --out
  return true;
}

}  // namespace

Taken take_scenario_flag(int argc, const char* const* argv, int* i, ScenarioArgs* a, std::string* err) {
  static const char* const kFlags[] = {"--scenario", "--case",  "--model",      "--competitor",
                                       "--duration", "--lanes", "--lane-width", "--out"};
  const char* flag = argv[*i];
  bool mine = false;
  for (const char* f : kFlags) mine = mine || std::strcmp(flag, f) == 0;
  if (!mine) return Taken::kNo;
  std::string v;
  if (!take_value(argc, argv, i, &v, err)) return Taken::kError;
  return parse_flag(flag, v, a, err) ? Taken::kYes : Taken::kError;
}

std::string missing_scenario_flag(const ScenarioArgs& a) {
  if (!a.have_set) return "--scenario is required";
  if (!a.have_case) return "--case is required";
  if (!a.have_model) return "--model is required";
  return "";
}

}  // namespace hlad::sim::cli
