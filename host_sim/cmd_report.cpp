// hlad-sim report --out DIR [--run] [--jobs N] [--no-plots] [--params FILE]: the human-likeness
// report DIR/report.md (and its summary DIR/summary.md) from DIR/metrics.csv and DIR/runs/ as
// `hlad-sim tables` writes them; with --run, or when DIR/metrics.csv is missing, it runs every
// case first (embedded default) and draws the figures (DIR/plots/*.png).
#include <cstdio>
#include <cstring>
#include <string>

#include <sys/stat.h>

#include "host_sim/calibrate.hpp"
#include "host_sim/cli.hpp"
#include "host_sim/plot.hpp"
#include "host_sim/report.hpp"
#include "host_sim/tables.hpp"

namespace hlad::sim {

int cmd_report(int argc, char** argv) {
  std::string out;
  std::string params_path = calib::params_file_path();
  int jobs = 2;
  bool run = false;
  bool plots = true;
  for (int i = 1; i < argc; ++i) {
    std::string v;
    if (cli::is_help(argv[i])) {
      std::printf(
          "usage: hlad-sim report --out DIR [--run] [--jobs N] [--no-plots] [--params FILE]\n"
          "  writes DIR/report.md: the simulated interaction set beside the paper's Table V cell by\n"
          "  cell with relative errors, the means per metric and model, TS(HLM-A, HLM-B) of each\n"
          "  lane change, the paper's findings checked one by one, the figures; DIR/summary.md is\n"
          "  its summary table. Reads DIR/metrics.csv and DIR/runs/ (hlad-sim tables); --run (or\n"
          "  no DIR/metrics.csv) runs every case first and draws the figures.\n");
      return 0;
    }
    if (std::strcmp(argv[i], "--out") == 0) {
      if (!cli::take_value(argc, argv, &i, &out)) return cli::kUsage;
    } else if (std::strcmp(argv[i], "--params") == 0) {
      if (!cli::take_value(argc, argv, &i, &params_path)) return cli::kUsage;
    } else if (std::strcmp(argv[i], "--jobs") == 0) {
      if (!cli::take_value(argc, argv, &i, &v)) return cli::kUsage;
      if (!cli::parse_int(v, &jobs) || jobs < 1 || jobs > 64) {
        std::fprintf(stderr, "hlad-sim report: --jobs must be 1..64 (got '%s')\n", v.c_str());
        return cli::kUsage;
      }
    } else if (std::strcmp(argv[i], "--run") == 0) {
      run = true;
    } else if (std::strcmp(argv[i], "--no-plots") == 0) {
      plots = false;
    } else {
      std::fprintf(stderr, "hlad-sim report: unknown argument '%s'\n", argv[i]);
      return cli::kUsage;
    }
  }
  if (out.empty()) {
    std::fprintf(stderr, "hlad-sim report: --out DIR is required\n");
    return cli::kUsage;
  }
  if (!make_dirs(out)) {
    std::fprintf(stderr, "hlad-sim report: %s: cannot create the directory\n", out.c_str());
    return 1;
  }
  struct stat st{};
  if (run || ::stat((out + "/metrics.csv").c_str(), &st) != 0) {
    const std::vector<CaseResult> r = run_cases(all_cases(), jobs, make_embedded_link, out, true);
    for (const auto& x : r) {
      if (!x.error.empty()) {
        std::fprintf(stderr, "hlad-sim report: %s: %s\n", run_name(x.id).c_str(), x.error.c_str());
        return 1;
      }
    }
    if (!write_text(out + "/metrics.csv", metrics_csv(r))) {
      std::fprintf(stderr, "hlad-sim report: %s/metrics.csv: cannot write\n", out.c_str());
      return 1;
    }
    if (plots) {
      std::string err;
      if (write_plots(out, &err) < 0) {
        std::fprintf(stderr, "hlad-sim report: plots: %s\n", err.c_str());
        return 1;
      }
    }
  }
  report::Report rep;
  const std::string err = report::build(out, params_path, &rep);
  if (!err.empty()) {
    std::fprintf(stderr, "hlad-sim report: %s\n", err.c_str());
    return 1;
  }
  if (!write_text(out + "/report.md", rep.markdown) || !write_text(out + "/summary.md", rep.summary)) {
    std::fprintf(stderr, "hlad-sim report: %s: cannot write report.md/summary.md\n", out.c_str());
    return 1;
  }
  std::printf("%s", rep.summary.c_str());
  std::fprintf(stderr, "report: %s/report.md (findings %d/%d PASS)\n", out.c_str(), rep.findings_passed,
               rep.findings_total);
  return 0;
}

}  // namespace hlad::sim
