// hlad-sim run --scenario constant-speed|interaction|curve|three-lane|highway|lanes --case N
//              --model HLM-A|HLM-B [--competitor 1|2|3] [--lanes N] [--lane-width W]
//              [--can IFACE [--realtime] [--ecu PATH]] [--duration S] --out DIR
#include <unistd.h>

#include <chrono>
#include <climits>
#include <cstdio>
#include <cstring>
#include <string>

#include "host_sim/cli/args.hpp"
#include "host_sim/cli/run_args.hpp"
#include "host_sim/loop/faults.hpp"
#include "host_sim/loop/simulation.hpp"

namespace hlad::sim {
namespace {

void usage(FILE* f) {
  std::fprintf(f,
               "usage: hlad-sim run --scenario constant-speed|interaction|curve|three-lane|highway|lanes\n"
               "                    --case N --model HLM-A|HLM-B [--competitor 1|2|3] --out DIR\n"
               "                    [--lanes N] [--lane-width W]\n"
               "                    [--can IFACE [--realtime] [--ecu PATH]] [--duration S]\n"
               "  one closed-loop run; writes DIR/trajectory.csv (100 Hz), DIR/metrics.json,\n"
               "  DIR/can.log (candump -l) and prints the metrics.\n"
               "  --lanes N (1..8), --lane-width W (2.5..5 m): the real-road scenes' lanes (curve 2 of 4 m,\n"
               "  three-lane and highway 3 of 4 m, lanes 5 of 3.5 m); the sensors put them on the bus.\n"
               "  default: the ECU cycle in this process on the loopback bus (lock-step).\n"
               "  --can IFACE: HIL, build/bin/hlad-ecu --can IFACE --sync as a separate process over\n"
               "  SocketCAN, lock-stepped by SIM_Sync; --realtime: both sides on the 10 ms clock.\n"
               "  --fault SPEC (repeatable): KIND[:MSG]@START[+DURATION][,key=value]..., e.g.\n"
               "    drop:VEH_EgoMotion@5.0+1.0  corrupt:VEH_EgoPose@4+2,share=0.5  freeze:MSG@T+D\n"
               "    range:MSG@T+D[,signal=NAME][,value=V]  delay:MSG@T+D[,by=S]\n"
               "    flood@T+D[,id=ID][,rate=R]  spoof:ECU_SteeringCmd@T+D[,value=V]  reset@T\n"
               "    actuator@T+D  forge:MSG@T+D[,value=V]  replay:MSG@T+D[,by=S]  silence+forge:MSG@T+D\n"
               "    (host_sim/loop/faults.hpp; hlad-sim faults runs the matrix)\n");
}

// hlad-ecu next to this executable (build/bin).
std::string default_ecu_path() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "hlad-ecu";
  buf[n] = '\0';
  std::string p(buf);
  const size_t slash = p.rfind('/');
  return (slash == std::string::npos ? std::string(".") : p.substr(0, slash)) + "/hlad-ecu";
}

}  // namespace

int cmd_run(int argc, char** argv) {
  // One parser for the command line, the one the fuzzer exercises (host_sim/run_args.hpp).
  RunArgs args;
  std::string why;
  if (parse_run_args(argc, argv, &args, &why) != 0) {
    std::fprintf(stderr, "hlad-sim run: %s\n", why.c_str());
    usage(stderr);
    return cli::kUsage;
  }
  if (args.help) {
    usage(stdout);
    return 0;
  }
  RunOptions opt;
  opt.id = args.id;
  opt.duration_s = args.duration_s;
  opt.out_dir = args.out_dir;
  const std::string& can_iface = args.can_iface;
  const std::string& ecu_path = args.ecu_path;
  const bool realtime = args.realtime;
  const std::vector<FaultSpec>& faults = args.faults;
  if (!make_dirs(opt.out_dir)) {
    std::fprintf(stderr, "hlad-sim run: --out %s: cannot create the directory\n", opt.out_dir.c_str());
    return 1;
  }
  std::unique_ptr<EcuLink> link =
      can_iface.empty()
          ? make_scene_link(args.id.set, args.id.model)
          : make_hil_link(can_iface, ecu_path.empty() ? default_ecu_path() : ecu_path, realtime);
  if (link == nullptr) {
    std::fprintf(stderr, "hlad-sim run: --model %s: no such parameter set\n", args.id.model.c_str());
    return cli::kUsage;
  }
  opt.progress = ::isatty(2) != 0 || !can_iface.empty();
  FaultInjector injector(faults);
  if (!faults.empty()) opt.faults = &injector;
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult r = run_scenario(opt, *link);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r.error.empty()) {
    std::fprintf(stderr, "hlad-sim run: %s\n", r.error.c_str());
    return 1;
  }
  std::string err;
  if (!write_run_files(opt, r, &err)) {
    std::fprintf(stderr, "hlad-sim run: %s\n", err.c_str());
    return 1;
  }
  std::printf("%s", metrics_text(opt.id, r.metrics, r.facts).c_str());
  std::fprintf(stderr, "run: %.2f simulated s in %.3f s wall (%.4f s per simulated s); files in %s\n",
               opt.duration_s, wall, wall / opt.duration_s, opt.out_dir.c_str());
  return r.facts.missed_cycles == 0 ? 0 : 1;
}

}  // namespace hlad::sim
