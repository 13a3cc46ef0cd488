// `hlad-sim traffic`'s argument parser (host_sim/cli/traffic_args.hpp).
#include "host_sim/cli/traffic_args.hpp"

#include <cstring>

#include "host_sim/cli/args.hpp"
#include "host_sim/sumo/road.hpp"

namespace hlad::sim {
namespace {

constexpr int kMaxSeed = 1000000;
constexpr int kMaxJobs = 64;
constexpr double kMaxWarmup = 3600.0;  // s: the default demand's flows end at 3600 s

bool one_of(const std::string& v, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    if (v == n) return true;
  }
  return false;
}

// "A-B" or "A", 0 <= A <= B.
bool parse_seeds(const std::string& v, TrafficArgs* a, std::string* err) {
  const size_t dash = v.find('-');
  const std::string lo = v.substr(0, dash), hi = dash == std::string::npos ? lo : v.substr(dash + 1);
  if (!parse_int(lo, &a->seed_from) || !parse_int(hi, &a->seed_to) || a->seed_from < 0 ||
      a->seed_to < a->seed_from || a->seed_to > kMaxSeed) {
    *err = "--seeds must be A-B with 0 <= A <= B <= " + std::to_string(kMaxSeed) + " (got '" + v + "')";
    return false;
  }
  return true;
}

bool parse_traci(const std::string& v, TrafficArgs* a, std::string* err) {
  const size_t colon = v.rfind(':');
  if (colon == std::string::npos || colon == 0 || !parse_int(v.substr(colon + 1), &a->traci_port) ||
      a->traci_port < 1 || a->traci_port > 65535) {
    *err = "--traci must be HOST:PORT with a port in 1..65535 (got '" + v + "')";
    return false;
  }
  a->traci_host = v.substr(0, colon);
  return true;
}

bool take_valued(const char* f, const std::string& v, double max_duration, TrafficArgs* a, std::string* err) {
  if (std::strcmp(f, "--model") == 0) {
    a->model = v;
    if (!one_of(v, {"HLM-A", "HLM-B"})) *err = "--model must be HLM-A or HLM-B (got '" + v + "')";
  } else if (std::strcmp(f, "--driver") == 0) {
    a->driver = v;
    if (!one_of(v, {"hlad", "lc2013", "sl2015"}))
      *err = "--driver must be hlad, lc2013 or sl2015 (got '" + v + "')";
  } else if (std::strcmp(f, "--density") == 0) {
    a->density = v;
    if (!one_of(v, {"light", "medium", "dense"}))
      *err = "--density must be light, medium or dense (got '" + v + "')";
  } else if (std::strcmp(f, "--lc-model") == 0) {
    a->lc_model = v;
    if (!one_of(v, {"lc2013", "sl2015"})) *err = "--lc-model must be lc2013 or sl2015 (got '" + v + "')";
  } else if (std::strcmp(f, "--demand") == 0) {
    a->demand = v;
  } else if (std::strcmp(f, "--seeds") == 0) {
    parse_seeds(v, a, err);
  } else if (std::strcmp(f, "--duration") == 0) {
    char range[64];
    std::snprintf(range, sizeof range, "in (0, %.0f] s (the default road's length)", max_duration);
    if (cli::number_flag("--duration", v, 0.0, max_duration, &a->duration_s, err, range) &&
        a->duration_s <= 0.0) {
      *err = std::string("--duration must be ") + range + " (got '" + v + "')";
    }
  } else if (std::strcmp(f, "--warmup") == 0) {
    cli::number_flag("--warmup", v, 0.0, kMaxWarmup, &a->warmup_s, err);
  } else if (std::strcmp(f, "--jobs") == 0) {
    cli::number_flag("--jobs", v, 1, kMaxJobs, &a->jobs, err);
  } else if (std::strcmp(f, "--traci") == 0) {
    parse_traci(v, a, err);
  } else if (std::strcmp(f, "--can") == 0) {
    a->can_iface = v;
  } else if (std::strcmp(f, "--ecu") == 0) {
    a->ecu_path = v;
  } else if (std::strcmp(f, "--fault") == 0) {
    FaultSpec spec;
    if (parse_fault_spec(v, &spec, err)) a->faults.push_back(spec);
  } else if (std::strcmp(f, "--net") == 0) {
    a->net = v;
  } else if (std::strcmp(f, "--road") == 0) {
    a->road = v;
    if (road::find_road(v) == nullptr) *err = "--road must be straight, curve or motorway3 (got '" + v + "')";
  } else {
    a->out_dir = v;  // --out
  }
  return err->empty();
}

// What no single flag can check.
std::string check(const TrafficArgs& a) {
  if (a.out_dir.empty()) return "--out DIR is required";
  if (!a.merge.empty()) return "";
  const bool hlad = a.driver == "hlad";
  if (hlad && a.model.empty()) return "--model HLM-A|HLM-B is required with --driver hlad";
  if (a.density.empty() == a.demand.empty())
    return "give one of --density light|medium|dense and --demand FILE";
  if (a.driver == "lc2013" && a.lc_model == "sl2015") {
    return "--driver lc2013 needs --lc-model lc2013 (the sublane model forces SL2015 on every vehicle type)";
  }
  if (a.driver == "sl2015" && a.lc_model == "lc2013") return "--driver sl2015 needs --lc-model sl2015";
  if (!hlad && (!a.can_iface.empty() || !a.faults.empty())) {
    return "--can and --fault apply to --driver hlad only (SUMO's drivers have no ECU)";
  }
  if (a.realtime && a.can_iface.empty()) return "--realtime applies to HIL runs (--can IFACE) only";
  if (!a.ecu_path.empty() && a.can_iface.empty()) return "--ecu applies to HIL runs (--can IFACE) only";
  if (a.jobs > 1 && a.traci_port > 0)
    return "--jobs applies to in-process runs (a TraCI server holds one simulation)";
  if (a.jobs > 1 && !a.can_iface.empty())
    return "--jobs applies to embedded runs (one ECU on one CAN interface)";
  for (const FaultSpec& f : a.faults) {
    if (f.start_s >= a.duration_s) return "--fault '" + f.text + "': starts after the end of the episode";
  }
  const road::TrafficRoad& r = *road::find_road(a.road);
  if (a.duration_s > road::max_duration(r)) {
    char b[128];
    std::snprintf(b, sizeof b, "--duration must be at most %.0f s on --road %s (the road's length)",
                  road::max_duration(r), r.name);
    return b;
  }
  return "";
}

}  // namespace

int parse_traffic_args(int argc, const char* const* argv, double max_duration, TrafficArgs* args,
                       std::string* err) {
  static const char* const kValued[] = {
      "--model", "--driver", "--density", "--lc-model", "--demand", "--seeds", "--duration", "--warmup",
      "--jobs",  "--traci",  "--can",     "--ecu",      "--fault",  "--net",   "--road",     "--out"};
  TrafficArgs a;
  err->clear();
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
    if (std::strcmp(f, "--no-plots") == 0) {
      a.plots = false;
      continue;
    }
    if (std::strcmp(f, "--merge") == 0) {
      while (i + 1 < argc && std::strncmp(argv[i + 1], "--", 2) != 0) a.merge.push_back(argv[++i]);
      if (a.merge.empty()) {
        *err = "--merge needs at least one DIR";
        return cli::kUsage;
      }
      continue;
    }
    bool valued = false;
    for (const char* v : kValued) valued = valued || std::strcmp(f, v) == 0;
    if (!valued) {
      *err = std::string("unknown argument '") + f + "'";
      return cli::kUsage;
    }
    std::string v;
    if (!cli::take_value(argc, argv, &i, &v, err) || !take_valued(f, v, max_duration, &a, err))
      return cli::kUsage;
  }
  *err = check(a);
  if (!err->empty()) return cli::kUsage;
  if (a.lc_model.empty()) a.lc_model = a.driver == "sl2015" ? "sl2015" : "lc2013";
  *args = a;
  return 0;
}

}  // namespace hlad::sim
