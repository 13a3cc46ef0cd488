// `hlad-sim run`'s argument parser (host_sim/run_args.hpp).
#include "host_sim/run_args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "host_sim/cli.hpp"

namespace hlad::sim {

int parse_run_args(int argc, const char* const* argv, RunArgs* args, std::string* err) {
  RunArgs a;
  std::string scenario;
  bool have_case = false, have_model = false;
  const auto bad = [err](const std::string& m) {
    *err = m;
    return cli::kUsage;
  };
  for (int i = 1; i < argc; ++i) {
    const char* f = argv[i];
    if (cli::is_help(f)) {
      a.help = true;
      *args = a;
      return 0;
    }
    if (std::strcmp(f, "--realtime") == 0) {
      a.realtime = true;
      continue;
    }
    static const char* const kValued[] = {"--scenario", "--case", "--model", "--competitor", "--can",
                                          "--out", "--ecu", "--duration", "--fault"};
    bool known = false;
    for (const char* k : kValued) known = known || std::strcmp(f, k) == 0;
    if (!known) return bad(std::string("unknown argument '") + f + "'");
    if (i + 1 >= argc) return bad(std::string(f) + " needs a value");
    const std::string v = argv[++i];
    if (std::strcmp(f, "--scenario") == 0) {
      scenario = v;
      if (!parse_set(v, &a.id.set)) {
        return bad("--scenario must be constant-speed or interaction (got '" + v + "')");
      }
    } else if (std::strcmp(f, "--case") == 0) {
      if (!cli::parse_int(v, &a.id.case_no)) return bad("--case needs a number (got '" + v + "')");
      have_case = true;
    } else if (std::strcmp(f, "--model") == 0) {
      a.id.model = v;
      have_model = true;
    } else if (std::strcmp(f, "--competitor") == 0) {
      if (!cli::parse_int(v, &a.id.competitor) || a.id.competitor < 1 || a.id.competitor > 3) {
        return bad("--competitor must be 1, 2 or 3 (got '" + v + "')");
      }
    } else if (std::strcmp(f, "--can") == 0) {
      a.can_iface = v;
    } else if (std::strcmp(f, "--out") == 0) {
      a.out_dir = v;
    } else if (std::strcmp(f, "--ecu") == 0) {
      a.ecu_path = v;
    } else if (std::strcmp(f, "--duration") == 0) {
      char* end = nullptr;
      errno = 0;
      a.duration_s = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || errno == ERANGE || !(a.duration_s > 0.0) ||
          a.duration_s > 3600.0) {
        return bad("--duration must be in (0, 3600] s (got '" + v + "')");
      }
    } else {  // --fault
      FaultSpec spec;
      std::string why;
      if (!parse_fault_spec(v, &spec, &why)) return bad(why);
      a.faults.push_back(spec);
    }
  }
  if (scenario.empty() || !have_case || !have_model || a.out_dir.empty()) {
    return bad(std::string(scenario.empty() ? "--scenario" : !have_case ? "--case" : !have_model ? "--model" : "--out") +
               " is required");
  }
  const std::string invalid = validate(a.id);
  if (!invalid.empty()) return bad(invalid);
  if (a.realtime && a.can_iface.empty()) return bad("--realtime applies to HIL runs (--can IFACE) only");
  for (const FaultSpec& s : a.faults) {
    if (s.start_s >= a.duration_s) return bad("--fault '" + s.text + "': starts after the end of the run");
  }
  *args = a;
  return 0;
}

}  // namespace hlad::sim
