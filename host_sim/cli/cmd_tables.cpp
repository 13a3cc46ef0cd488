// hlad-sim tables --out DIR [--jobs N] [--no-plots]: every case of both sets for both models,
// printed as the paper's Tables III and V, DIR/metrics.csv, each run in DIR/runs/, the figures in
// DIR/plots.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "host_sim/cli/args.hpp"
#include "host_sim/experiments/plot.hpp"
#include "host_sim/experiments/tables.hpp"

namespace hlad::sim {

int cmd_tables(int argc, char** argv) {
  std::string out;
  int jobs = 2;
  bool plots = true;
  for (int i = 1; i < argc; ++i) {
    std::string v, err;
    if (cli::is_help(argv[i])) {
      std::printf(
          "usage: hlad-sim tables --out DIR [--jobs N] [--no-plots]\n"
          "  runs the constant-speed set (9 cases) and the interaction set (3 cases x 3\n"
          "  competitors) for HLM-A and HLM-B in the embedded default; prints Tables III and V;\n"
          "  writes DIR/metrics.csv, DIR/runs/<run>/{trajectory.csv,metrics.json}, DIR/plots/*.png\n");
      return 0;
    }
    if (std::strcmp(argv[i], "--out") == 0) {
      if (!cli::take_value(argc, argv, &i, &out, &err)) return cli::usage_error("tables", err);
    } else if (std::strcmp(argv[i], "--jobs") == 0) {
      if (!cli::take_value(argc, argv, &i, &v, &err) || !cli::number_flag("--jobs", v, 1, 64, &jobs, &err)) {
        return cli::usage_error("tables", err);
      }
    } else if (std::strcmp(argv[i], "--no-plots") == 0) {
      plots = false;
    } else {
      return cli::usage_error("tables", std::string("unknown argument '") + argv[i] + "'");
    }
  }
  if (out.empty()) return cli::usage_error("tables", "--out DIR is required");
  if (!make_dirs(out)) {
    std::fprintf(stderr, "hlad-sim tables: %s: cannot create the directory\n", out.c_str());
    return 1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<CaseResult> r = run_cases(all_cases(), jobs, make_embedded_link, out, true);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int failed = 0;
  for (const auto& x : r) {
    if (!x.error.empty()) {
      std::fprintf(stderr, "hlad-sim tables: %s: %s\n", run_name(x.id).c_str(), x.error.c_str());
      ++failed;
    }
  }
  std::printf("%s\n%s", format_table_iii(r).c_str(), format_table_v(r).c_str());
  const std::string csv = out + "/metrics.csv";
  if (!write_text(csv, metrics_csv(r))) {
    std::fprintf(stderr, "hlad-sim tables: %s: cannot write\n", csv.c_str());
    return 1;
  }
  std::fprintf(stderr, "tables: %zu runs (%.0f simulated s) in %.2f s wall on %d threads; %s\n", r.size(),
               static_cast<double>(r.size()) * kRunDuration, wall, jobs, csv.c_str());
  if (plots) {
    std::string err;
    const int n = write_plots(out, &err);
    if (n < 0) {
      std::fprintf(stderr, "hlad-sim tables: plots: %s\n", err.c_str());
      return 1;
    }
    std::fprintf(stderr, "tables: %d figures in %s/plots\n", n, out.c_str());
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace hlad::sim
