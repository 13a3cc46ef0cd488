// hlad-sim belcm-study --out DIR [--threads N] [--no-plots]: what the BELCM learns
// (host_sim/experiments/belcm_study.hpp): DIR/belcm_study.csv, DIR/belcm.md (docs/belcm.md),
// DIR/traces/, DIR/plots/.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "host_sim/cli/args.hpp"
#include "host_sim/experiments/belcm_study.hpp"
#include "host_sim/loop/run_files.hpp"

namespace hlad::sim {

int cmd_belcm_study(int argc, char** argv) {
  BelcmStudyOptions o;
  bool plots = true;
  for (int i = 1; i < argc; ++i) {
    std::string v, err;
    if (cli::is_help(argv[i])) {
      std::printf(
          "usage: hlad-sim belcm-study --out DIR [--threads N] [--no-plots]\n"
          "  the lateral controller with learning on, frozen at its initial weights and with Table IV's\n"
          "  rule, on the plant at a held speed (12, 16.67, 25 m/s) under crosswind, bank, steering\n"
          "  offset, steering-ratio error and a heavier car; lane keeping and lane changes.\n"
          "  DIR/belcm.md (the tables of docs/belcm.md), DIR/belcm_study.csv, DIR/traces/*.csv (10 Hz),\n"
          "  DIR/plots/*.png (gnuplot; --no-plots skips them).\n");
      return 0;
    }
    if (std::strcmp(argv[i], "--out") == 0) {
      if (!cli::take_value(argc, argv, &i, &o.out, &err)) return cli::usage_error("belcm-study", err);
    } else if (std::strcmp(argv[i], "--threads") == 0) {
      if (!cli::take_value(argc, argv, &i, &v, &err) ||
          !cli::number_flag("--threads", v, 1, 64, &o.threads, &err)) {
        return cli::usage_error("belcm-study", err);
      }
    } else if (std::strcmp(argv[i], "--no-plots") == 0) {
      plots = false;
    } else {
      return cli::usage_error("belcm-study", std::string("unknown argument '") + argv[i] + "'");
    }
  }
  if (o.out.empty()) return cli::usage_error("belcm-study", "--out DIR is required");
  if (!make_dirs(o.out)) {
    std::fprintf(stderr, "hlad-sim belcm-study: --out %s: cannot create the directory\n", o.out.c_str());
    return 1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<StudyRow> rows = run_belcm_study(o);
  if (!write_text(o.out + "/belcm_study.csv", belcm_study_csv(rows)) ||
      !write_text(o.out + "/belcm.md", belcm_study_markdown(rows))) {
    std::fprintf(stderr, "hlad-sim belcm-study: cannot write into %s\n", o.out.c_str());
    return 1;
  }
  int n_plots = 0;
  if (plots) {
    std::string err;
    n_plots = write_belcm_plots(o.out, &err);
    if (n_plots < 0) {
      std::fprintf(stderr, "hlad-sim belcm-study: %s\n", err.c_str());
      return 1;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("belcm-study: %zu runs, %s/belcm.md, %s/belcm_study.csv, %d plots, %.1f s wall\n", rows.size(),
              o.out.c_str(), o.out.c_str(), n_plots, wall);
  return 0;
}

}  // namespace hlad::sim
