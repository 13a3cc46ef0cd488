// hlad-sim report --out DIR [--run] [--jobs N] [--no-plots] [--params FILE]: the human-likeness
// report DIR/report.md, its summary DIR/summary.md and DIR/results.md (what docs/results.md
// holds) from DIR/metrics.csv and DIR/runs/ as
// `hlad-sim tables` writes them; with --run, or when DIR/metrics.csv is missing, it runs every
// case first (embedded default) and draws the figures (DIR/plots/*.png).
#include <cstdio>
#include <cstring>
#include <string>

#include <sys/stat.h>

#include "host_sim/cli/args.hpp"
#include "host_sim/experiments/calibrate.hpp"
#include "host_sim/experiments/plot.hpp"
#include "host_sim/experiments/report.hpp"
#include "host_sim/experiments/tables.hpp"

namespace hlad::sim {

namespace {

// Every case of both sets (embedded default) into DIR, metrics.csv, and the figures.
bool run_all(const std::string& out, int jobs, bool plots) {
  const std::vector<CaseResult> r = run_cases(all_cases(), jobs, make_embedded_link, out, true);
  for (const auto& x : r) {
    if (!x.error.empty()) {
      std::fprintf(stderr, "hlad-sim report: %s: %s\n", run_name(x.id).c_str(), x.error.c_str());
      return false;
    }
  }
  if (!write_text(out + "/metrics.csv", metrics_csv(r))) {
    std::fprintf(stderr, "hlad-sim report: %s/metrics.csv: cannot write\n", out.c_str());
    return false;
  }
  std::string err;
  if (plots && write_plots(out, &err) < 0) {
    std::fprintf(stderr, "hlad-sim report: plots: %s\n", err.c_str());
    return false;
  }
  return true;
}

}  // namespace

int cmd_report(int argc, char** argv) {
  std::string out;
  std::string params_path = calib::params_file_path();
  int jobs = 2;
  bool run = false;
  bool plots = true;
  for (int i = 1; i < argc; ++i) {
    std::string v, err;
    if (cli::is_help(argv[i])) {
      std::printf(
          "usage: hlad-sim report --out DIR [--run] [--jobs N] [--no-plots] [--params FILE]\n"
          "  writes DIR/report.md: the simulated interaction set beside the paper's Table V cell by\n"
          "  cell with relative errors, the means per metric and model, TS(HLM-A, HLM-B) of each\n"
          "  lane change, the paper's findings checked one by one, the figures; DIR/summary.md is\n"
          "  its summary table; DIR/results.md the table of the 36 runs and the comparison (what\n"
          "  docs/results.md holds: make results). Reads DIR/metrics.csv and DIR/runs/ (hlad-sim\n"
          "  tables); --run (or\n"
          "  no DIR/metrics.csv) runs every case first and draws the figures.\n");
      return 0;
    }
    if (std::strcmp(argv[i], "--out") == 0) {
      if (!cli::take_value(argc, argv, &i, &out, &err)) return cli::usage_error("report", err);
    } else if (std::strcmp(argv[i], "--params") == 0) {
      if (!cli::take_value(argc, argv, &i, &params_path, &err)) return cli::usage_error("report", err);
    } else if (std::strcmp(argv[i], "--jobs") == 0) {
      if (!cli::take_value(argc, argv, &i, &v, &err) || !cli::number_flag("--jobs", v, 1, 64, &jobs, &err)) {
        return cli::usage_error("report", err);
      }
    } else if (std::strcmp(argv[i], "--run") == 0) {
      run = true;
    } else if (std::strcmp(argv[i], "--no-plots") == 0) {
      plots = false;
    } else {
      return cli::usage_error("report", std::string("unknown argument '") + argv[i] + "'");
    }
  }
  if (out.empty()) return cli::usage_error("report", "--out DIR is required");
  if (!make_dirs(out)) {
    std::fprintf(stderr, "hlad-sim report: %s: cannot create the directory\n", out.c_str());
    return 1;
  }
  struct stat st {};
  if ((run || ::stat((out + "/metrics.csv").c_str(), &st) != 0) && !run_all(out, jobs, plots)) return 1;
  report::Report rep;
  const std::string err = report::build(out, params_path, &rep);
  if (!err.empty()) {
    std::fprintf(stderr, "hlad-sim report: %s\n", err.c_str());
    return 1;
  }
  if (!write_text(out + "/report.md", rep.markdown) || !write_text(out + "/summary.md", rep.summary) ||
      !write_text(out + "/results.md", rep.results)) {
    std::fprintf(stderr, "hlad-sim report: %s: cannot write report.md/summary.md/results.md\n", out.c_str());
    return 1;
  }
  std::printf("%s", rep.summary.c_str());
  std::fprintf(stderr, "report: %s/report.md (findings %d/%d PASS)\n", out.c_str(), rep.findings_passed,
               rep.findings_total);
  return 0;
}

}  // namespace hlad::sim
