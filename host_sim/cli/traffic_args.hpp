// The command line of `hlad-sim traffic` as a function (docs/traffic.md, "Command line"):
//   --model HLM-A|HLM-B --driver hlad|lc2013|sl2015 --density light|medium|dense
//   [--demand FILE.rou.xml] [--lc-model lc2013|sl2015] [--seeds A-B] [--duration S] [--jobs N]
//   [--traci HOST:PORT] [--can IFACE [--realtime] [--ecu PATH]] [--fault SPEC]... [--warmup S]
//   [--road straight|curve|motorway3] [--net FILE.net.xml] [--no-plots] --out DIR
//   --merge DIR... [--no-plots] --out DIR
#pragma once

#include <string>
#include <vector>

#include "host_sim/loop/faults.hpp"

namespace hlad::sim {

struct TrafficArgs {
  bool help = false;
  std::vector<std::string> merge;  // --merge DIR...: join shards instead of running
  std::string model;               // HLM-A | HLM-B (hlad only)
  std::string driver = "hlad";     // hlad | lc2013 | sl2015
  std::string density;             // light | medium | dense ("" with --demand)
  std::string demand;              // a user's .rou.xml on the default road
  std::string lc_model;            // lc2013 | sl2015 (default: the driver's, lc2013 for hlad)
  int seed_from = 1, seed_to = 20;
  double duration_s = 120.0;
  double warmup_s = -1.0;  // -1: the road's warm-up for the duration (host_sim/sumo/road.hpp)
  int jobs = 1;
  std::string traci_host;
  int traci_port = 0;
  std::string can_iface, ecu_path;
  bool realtime = false;
  bool plots = true;  // --no-plots: the table only
  std::vector<FaultSpec> faults;
  std::string road = "straight";  // --road: one of host_sim/sumo/road.hpp's kRoads
  std::string net;                // "" the build's net of the road
  std::string out_dir;
};

// argv[0] is "traffic". 0: parsed (args->help: print the usage); 2 (cli::kUsage): *err names the
// flag and the value. max_duration: the longest episode the default road holds (another --road
// checks its own).
int parse_traffic_args(int argc, const char* const* argv, double max_duration, TrafficArgs* args,
                       std::string* err);

}  // namespace hlad::sim
