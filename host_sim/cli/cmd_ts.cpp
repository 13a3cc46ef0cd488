// hlad-sim ts A.csv B.csv: trajectory similarity (Eq. 40-41) of two trajectory files' host paths,
// resampled to 10 Hz, eps = 0.5 m (docs/model.md, "Metrics").
#include <cstdio>
#include <cstring>
#include <string>

#include "host_sim/cli/args.hpp"
#include "host_sim/loop/metrics.hpp"
#include "host_sim/loop/run_files.hpp"

namespace hlad::sim {

int cmd_ts(int argc, char** argv) {
  std::string files[2];
  int n = 0;
  double eps = kLcssEps;
  for (int i = 1; i < argc; ++i) {
    if (cli::is_help(argv[i])) {
      std::printf(
          "usage: hlad-sim ts A.csv B.csv [--eps M]\n  TS = LCSS / min(m, n) of the host's "
          "(X, Y) in two trajectory.csv files, 10 Hz, eps 0.5 m\n");
      return 0;
    }
    if (std::strcmp(argv[i], "--eps") == 0) {
      std::string v, err;
      if (!cli::take_value(argc, argv, &i, &v, &err) ||
          !cli::number_flag("--eps", v, 1e-9, 1e9, &eps, &err, "a positive number")) {
        return cli::usage_error("ts", err);
      }
    } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
      std::fprintf(stderr, "hlad-sim ts: unknown flag '%s'\n", argv[i]);
      return cli::kUsage;
    } else if (n < 2) {
      files[n++] = argv[i];
    } else {
      std::fprintf(stderr, "hlad-sim ts: one file too many ('%s')\n", argv[i]);
      return cli::kUsage;
    }
  }
  if (n != 2) {
    std::fprintf(stderr, "usage: hlad-sim ts A.csv B.csv [--eps M]\n");
    return cli::kUsage;
  }
  std::vector<Point> p[2];
  for (int k = 0; k < 2; ++k) {
    Table t;
    const std::string err = read_csv(files[k], &t);
    if (!err.empty()) {
      std::fprintf(stderr, "hlad-sim ts: %s\n", err.c_str());
      return 1;
    }
    const auto* tc = t.col("t");
    const auto* xc = t.col("host_x");
    const auto* yc = t.col("host_y");
    if (tc == nullptr || xc == nullptr || yc == nullptr) {
      std::fprintf(stderr, "hlad-sim ts: %s: needs the columns t, host_x, host_y\n", files[k].c_str());
      return 1;
    }
    p[k] = resample(*tc, *xc, *yc, kLcssRateHz);
  }
  const int l = lcss(p[0], p[1], eps);
  const double ts = trajectory_similarity(p[0], p[1], eps);
  std::printf("TS %.4f (LCSS %d of min(%zu, %zu) points at 10 Hz, eps %.2f m)\n", ts, l, p[0].size(),
              p[1].size(), eps);
  return 0;
}

}  // namespace hlad::sim
