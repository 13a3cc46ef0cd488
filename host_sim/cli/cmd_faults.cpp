// hlad-sim faults [--matrix full|ctest|classic|lanes] [--out DIR] [--threads N]: the fault matrix
// (host_sim/experiments/fault_matrix.hpp) in the embedded default, printed as a table with its
// counts; exit 1 when a check fails (make faults).
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "host_sim/cli/args.hpp"
#include "host_sim/experiments/fault_matrix.hpp"
#include "host_sim/loop/run_files.hpp"

namespace hlad::sim {

int cmd_faults(int argc, char** argv) {
  std::string out, which = "full";
  int threads = 2;
  for (int i = 1; i < argc; ++i) {
    std::string v, err;
    if (cli::is_help(argv[i])) {
      std::printf(
          "usage: hlad-sim faults [--matrix full|ctest|classic|lanes] [--out DIR] [--threads N]\n"
          "  every fault kind x when it starts (lane keeping, before the lane line, at it, after it)\n"
          "  x how long it lasts x HLM-A/HLM-B x the scenes:\n"
          "  full (default): every constant-speed case, every interaction case x competitor,\n"
          "    0.2, 1, 5 and 30 s, with the bad lane info rows;\n"
          "  ctest: constant-speed cases 5 and 9, interaction case 3 with Competitor-1, 0.2 and 5 s;\n"
          "  classic: constant-speed case 5, at the line and lane keeping, %.1f s (36 rows);\n"
          "  lanes: bad lane info (LANE_COUNT 0, LANE_INDEX beyond the count or of the other lane,\n"
          "    LANE_WIDTH 6 and 2 m, LANE_CURVATURE 12 1/km), constant-speed case 5 and interaction\n"
          "    case 3 with Competitor-1, 0.2 and 1 s.\n"
          "  --out DIR: each run's trajectory.csv (mode column), metrics.json, can.log.\n"
          "  Fault SPECs: hlad-sim run --help, host_sim/loop/faults.hpp.\n",
          kFaultDuration);
      return 0;
    }
    if (std::strcmp(argv[i], "--matrix") == 0) {
      if (!cli::take_value(argc, argv, &i, &which, &err)) return cli::usage_error("faults", err);
      if (which != "full" && which != "ctest" && which != "classic" && which != "lanes") {
        return cli::usage_error("faults",
                                "--matrix must be full, ctest, classic or lanes, not '" + which + "'");
      }
    } else if (std::strcmp(argv[i], "--out") == 0) {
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
  const FaultMatrixSpec m = which == "ctest"     ? ctest_fault_matrix()
                            : which == "classic" ? classic_fault_matrix()
                            : which == "lanes"   ? lane_fault_matrix()
                                                 : full_fault_matrix();
  const std::vector<FaultRow> rows = run_fault_matrix(m, threads, out);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s", fault_table(rows).c_str());
  int failed = 0;
  for (const FaultRow& r : rows) failed += r.pass ? 0 : 1;
  std::printf("%s", fault_summary(rows).c_str());
  std::printf("faults (%s): %zu runs, %d failed, %.1f s wall\n", which.c_str(), rows.size(), failed, wall);
  return failed == 0 ? 0 : 1;
}

}  // namespace hlad::sim
