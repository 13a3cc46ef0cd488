// hlad-sim plot --out DIR: the paper-like figures from the runs of `hlad-sim tables --out DIR`.
#include <cstdio>
#include <cstring>
#include <string>

#include "host_sim/cli/args.hpp"
#include "host_sim/experiments/plot.hpp"

namespace hlad::sim {

int cmd_plot(int argc, char** argv) {
  std::string out;
  for (int i = 1; i < argc; ++i) {
    if (cli::is_help(argv[i])) {
      std::printf(
          "usage: hlad-sim plot --out DIR\n  PNG figures like the paper's Figs. 11-18 "
          "(gnuplot) into DIR/plots from DIR/runs/*/trajectory.csv\n");
      return 0;
    }
    std::string err;
    if (std::strcmp(argv[i], "--out") != 0)
      return cli::usage_error("plot", std::string("unknown argument '") + argv[i] + "'");
    if (!cli::take_value(argc, argv, &i, &out, &err)) return cli::usage_error("plot", err);
  }
  if (out.empty()) return cli::usage_error("plot", "--out DIR is required");
  std::string err;
  const int n = write_plots(out, &err);
  if (n < 0) {
    std::fprintf(stderr, "hlad-sim plot: %s\n", err.c_str());
    return 1;
  }
  std::printf("plots: %d PNG files in %s/plots\n", n, out.c_str());
  return 0;
}

}  // namespace hlad::sim
