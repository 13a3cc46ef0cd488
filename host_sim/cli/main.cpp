// hlad-sim: the host simulator's command line.
#include <cstdio>
#include <cstring>

#include "host_sim/cli/commands.hpp"

namespace hlad::sim {
int cmd_version(int argc, char** argv);
int cmd_kappa(int argc, char** argv);
int cmd_watch(int argc, char** argv);
int cmd_run(int argc, char** argv);
int cmd_tables(int argc, char** argv);
int cmd_plot(int argc, char** argv);
int cmd_ts(int argc, char** argv);
int cmd_decide(int argc, char** argv);
int cmd_drive(int argc, char** argv);
int cmd_replay(int argc, char** argv);
int cmd_calibrate(int argc, char** argv);
int cmd_report(int argc, char** argv);
int cmd_faults(int argc, char** argv);
int cmd_traffic(int argc, char** argv);
int cmd_belcm_study(int argc, char** argv);
}  // namespace hlad::sim

namespace {

using hlad::sim::Command;

// One row per subcommand (host_sim/cmd_*.cpp).
const Command kCommands[] = {
    {"version", "print the version and the model parameter sets", hlad::sim::cmd_version},
    {"kappa", "the aggressiveness kappa(v, r) of the firmware table; --map plots it", hlad::sim::cmd_kappa},
    {"watch", "replay a recorded run in the top-down view", hlad::sim::cmd_watch},
    {"run", "one closed-loop scenario run (embedded default or HIL --can IFACE)", hlad::sim::cmd_run},
    {"tables", "every case of both sets, both models: Tables III and V, metrics.csv, plots",
     hlad::sim::cmd_tables},
    {"plot", "figures like the paper's Figs. 11-18 from `tables` runs (gnuplot PNG)", hlad::sim::cmd_plot},
    {"ts", "trajectory similarity TS (LCSS, Eq. 40-41) of two trajectory.csv files", hlad::sim::cmd_ts},
    {"decide", "one lane-change game of the firmware (fixed point) for a given situation",
     hlad::sim::cmd_decide},
    {"drive", "drive V2 (or V1) yourself against the controller: keyboard, gamepad, wheel",
     hlad::sim::cmd_drive},
    {"replay", "re-run a recorded drive from its inputs.csv exactly and print its metrics",
     hlad::sim::cmd_replay},
    {"calibrate", "fit the parameters the paper does not give to its Table V (NLopt); --write",
     hlad::sim::cmd_calibrate},
    {"report", "Markdown report: simulated Table V beside the paper's, errors, TS, findings",
     hlad::sim::cmd_report},
    {"faults", "the fault-injection matrix (every --fault kind x phase x model): modes, timing, gaps",
     hlad::sim::cmd_faults},
    {"traffic", "the ECU (or SUMO's own driver) drives one host through SUMO's mixed traffic",
     hlad::sim::cmd_traffic},
    {"belcm-study", "what the BELCM learns: learning on vs frozen vs Table IV under disturbances",
     hlad::sim::cmd_belcm_study},
};

void usage(FILE* out) {
  std::fprintf(out, "usage: hlad-sim COMMAND [ARGS...]\n\ncommands:\n");
  for (const auto& c : kCommands) std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
  std::fprintf(out, "\n`hlad-sim COMMAND --help` describes one command.\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  if (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    usage(stdout);
    return 0;
  }
  for (const auto& c : kCommands) {
    if (std::strcmp(argv[1], c.name) == 0) return c.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "hlad-sim: unknown command '%s'\n", argv[1]);
  usage(stderr);
  return 2;
}
