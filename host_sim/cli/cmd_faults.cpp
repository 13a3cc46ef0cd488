// hlad-sim faults [--out DIR] [--threads N]: the fault matrix (host_sim/fault_matrix.hpp) in the
// embedded default, printed as a table; exit 1 when a check fails (make faults).
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "host_sim/cli/args.hpp"
#include "host_sim/experiments/fault_matrix.hpp"
#include "host_sim/loop/run_files.hpp"

namespace hlad::sim {

int cmd_faults(int argc, char** argv) {
  std::string out;
  int threads = 2;
  for (int i = 1; i < argc; ++i) {
    std::string v, err;
    if (cli::is_help(argv[i])) {
      std::printf(
          "usage: hlad-sim faults [--out DIR] [--threads N]\n"
          "  every fault kind x a lane change in progress (at the lane line) and lane keeping\n"
          "  (2 s after it) x HLM-A/HLM-B, constant-speed case 5, faults lasting %.1f s;\n"
          "  --out DIR: each run's trajectory.csv (mode column), metrics.json, can.log.\n"
          "  Fault SPECs: hlad-sim run --help, host_sim/faults.hpp.\n",
          kFaultDuration);
      return 0;
    }
    if (std::strcmp(argv[i], "--out") == 0) {
      if (!cli::take_value(argc, argv, &i, &out, &err)) return cli::usage_error("faults", err);
      if (!make_dirs(out)) {
        std::fprintf(stderr, "hlad-sim faults: --out %s: cannot create the directory\n", out.c_str());
        return 1;
      }
    } else if (std::strcmp(argv[i], "--threads") == 0) {
      if (!cli::take_value(argc, argv, &i, &v, &err) ||
          !cli::number_flag("--threads", v, 1, 64, &threads, &err)) {
        return cli::usage_error("faults", err);
      }
    } else {
      return cli::usage_error("faults", std::string("unknown argument '") + argv[i] + "'");
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<FaultRow> rows = run_fault_matrix(threads, out);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s", fault_table(rows).c_str());
  int failed = 0;
  for (const FaultRow& r : rows) failed += r.pass ? 0 : 1;
  std::printf("faults: %zu runs, %d failed, %.1f s wall\n", rows.size(), failed, wall);
  return failed == 0 ? 0 : 1;
}

}  // namespace hlad::sim
