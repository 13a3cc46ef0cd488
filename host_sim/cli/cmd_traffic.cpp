// hlad-sim traffic: hlad's ECU (or SUMO's own driver) drives one host through SUMO's mixed
// traffic on the paper's road, seed by seed (docs/traffic.md).
#include <limits.h>
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "host_sim/cli/args.hpp"
#include "host_sim/cli/traffic_args.hpp"
#include "host_sim/experiments/traffic_study.hpp"
#include "host_sim/sumo/road.hpp"

namespace hlad::sim {
namespace {

void usage(FILE* f) {
  std::fprintf(
      f,
      "usage: hlad-sim traffic --model HLM-A|HLM-B --driver hlad|lc2013|sl2015 --density light|medium|dense\n"
      "                        [--demand FILE.rou.xml] [--lc-model lc2013|sl2015] [--seeds A-B]\n"
      "                        [--duration S] [--jobs N] [--traci HOST:PORT] [--road NAME] --out DIR\n"
      "       hlad-sim traffic --merge DIR... --out DIR\n"
      "  One host among SUMO's traffic on the paper's road (two lanes of 4 m, 16.67 m/s; --road below), one "
      "episode\n"
      "  per seed: warm-up, the host inserted at x = %.0f m in the right lane, --duration S (default 120,\n"
      "  at most %.0f). --driver hlad: the ECU over CAN (--model); lc2013|sl2015: SUMO drives the host.\n"
      "  --lc-model: the traffic's lane changing (default lc2013; sl2015 = the sublane model, which\n"
      "  every vehicle type then uses). --density: 600 | 1200 | 2000 veh/h; --demand FILE: your own\n"
      "  vTypes and flows on route 'road' (edge 'road') in place of the density.\n"
      "  Writes DIR/<seed>/{trajectory.csv,metrics.json,can.log,sumo.log}, DIR/summary.csv,\n"
      "  DIR/lane_changes.csv, DIR/table.md and DIR/plots/ (summary.csv only when every episode ran).\n"
      "  --seeds A-B (default 1-20); --jobs N parallel processes (in-process SUMO only).\n"
      "  --traci HOST:PORT: a SUMO you started, e.g. sumo-gui --remote-port 8813 --start -c "
      "build/sumo/road.sumocfg\n"
      "  --can IFACE [--realtime] [--ecu PATH]: HIL, hlad-ecu as a separate process (as in hlad-sim run).\n"
      "  --fault SPEC (repeatable): on the bus path as in hlad-sim run (times from the host's entry).\n"
      "  --warmup S: SUMO time before the host enters (default: the road's for the duration).\n"
      "  --road straight|curve|motorway3: the road (default straight, the paper's); curve: two lanes at\n"
      "  16.67 m/s, a left and a right 250 m radius arc; motorway3: three lanes at 33 m/s, trucks kept\n"
      "  right, the ECU with the keep-right rule (docs/traffic.md, \"Roads\").\n"
      "  --net FILE.net.xml: another build of the road (default: the build's net of --road).\n"
      "  --no-plots: DIR/table.md without DIR/plots/ (gnuplot).\n"
      "  --merge DIR...: join shards (each a --seeds range run anywhere) into DIR.\n",
      road::kHostInsertX, road::max_duration(road::default_road()));
}

std::string exe_dir() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = '\0';
  const std::string p(buf);
  return p.substr(0, p.rfind('/'));
}

// An existing file's absolute path (a TraCI server resolves paths in its own directory).
bool absolute(const std::string& flag, const std::string& path, std::string* out) {
  char buf[PATH_MAX];
  if (::realpath(path.c_str(), buf) == nullptr || ::access(buf, R_OK) != 0) {
    std::fprintf(stderr, "hlad-sim traffic: %s %s: cannot read (%s)\n", flag.c_str(), path.c_str(),
                 std::strerror(errno));
    return false;
  }
  *out = buf;
  return true;
}

}  // namespace

int cmd_traffic(int argc, char** argv) {
  TrafficArgs a;
  std::string why;
  if (parse_traffic_args(argc, argv, road::max_duration(road::default_road()), &a, &why) != 0) {
    std::fprintf(stderr, "hlad-sim traffic: %s\n", why.c_str());
    return cli::kUsage;
  }
  if (a.help) {
    usage(stdout);
    return 0;
  }
  if (!a.merge.empty()) return merge_traffic_studies(a.merge, a.out_dir, a.plots);
  // An earlier run's summary must not outlive a failure of this one.
  std::remove((a.out_dir + "/summary.csv").c_str());
  ::signal(SIGPIPE, SIG_IGN);  // a SUMO server that goes away is an error, not a signal
  TrafficStudyOptions s;
  EpisodeOptions& e = s.episode;
  parse_driver(a.driver, &e.cell.driver);
  parse_lc_model(a.lc_model, &e.cell.lc_model);
  e.cell.model = e.cell.driver == TrafficDriver::kHlad ? a.model : "";
  e.duration_s = a.duration_s;
  e.road = road::find_road(a.road);
  e.warmup_s = a.warmup_s >= 0.0 ? a.warmup_s : road::warmup_for(*e.road, a.duration_s);
  const std::string data = HLAD_TRAFFIC_DATA;  // the build's nets and the demand sources
  if (!absolute("--net", a.net.empty() ? data + "/" + e.road->net : a.net, &e.net) ||
      !absolute("host", std::string(HLAD_TRAFFIC_DEMAND) + "/" + e.road->host_add, &e.host_add)) {
    return 1;
  }
  if (a.demand.empty()) {
    e.cell.density = a.density;
    if (!absolute("--density",
                  std::string(HLAD_TRAFFIC_DEMAND) + "/" + e.road->demand + a.density + ".rou.xml",
                  &e.routes) ||
        !absolute("traffic", std::string(HLAD_TRAFFIC_DEMAND) + "/traffic.add.xml", &e.traffic_add)) {
      return 1;
    }
  } else {
    if (!absolute("--demand", a.demand, &e.routes)) return 1;
    const size_t slash = e.routes.rfind('/');
    std::string name = e.routes.substr(slash + 1);
    if (name.size() > 8 && name.compare(name.size() - 8, 8, ".rou.xml") == 0) name.resize(name.size() - 8);
    e.cell.density = "file:" + name;
  }
  e.can_iface = a.can_iface;
  e.ecu_path = a.ecu_path.empty() ? exe_dir() + "/hlad-ecu" : a.ecu_path;
  e.realtime = a.realtime;
  e.faults = a.faults;
  s.seed_from = a.seed_from;
  s.seed_to = a.seed_to;
  s.jobs = a.jobs;
  s.traci_host = a.traci_host;
  s.traci_port = a.traci_port;
  s.out_dir = a.out_dir;
  s.plots = a.plots;
  return run_traffic_study(s);
}

}  // namespace hlad::sim
