// hlad-sim kappa: the firmware's instantaneous aggressiveness kappa_lookup(v, r) (docs/model.md,
// "Aggressiveness").
//   hlad-sim kappa V R            one kappa for speed V (m/s), yaw rate R (rad/s)
//   hlad-sim kappa -              "V R" pairs from stdin, one kappa per line
//   hlad-sim kappa --map FILE.png the map over the universe (the paper's Fig. 5), with gnuplot
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "firmware/aggressiveness/aggressiveness.hpp"
#include "host_sim/cli/args.hpp"

namespace hlad::sim {

namespace {

void usage(FILE* out) {
  std::fprintf(
      out,
      "usage: hlad-sim kappa V R             kappa for speed V (m/s) and yaw rate R (rad/s)\n"
      "       hlad-sim kappa -               read \"V R\" pairs from stdin, one kappa per line\n"
      "       hlad-sim kappa --map FILE.png  plot kappa over v in [0, 20], |r| in [0, 0.24] (gnuplot)\n"
      "The value is the firmware's fixed-point table lookup (negative V is standstill, |R| is used,\n"
      "kappa = 1 at V >= 20 m/s or |R| >= 0.24 rad/s).\n");
}

double kappa_of(double v, double r) {
  return aggressiveness::kappa_lookup(MetersPerSecond::from_double(v), RadiansPerSecond::from_double(r))
      .to_double();
}

// "V R" with optional surrounding blanks; nothing else on the line.
bool parse_pair(const char* line, double* v, double* r) {
  char a[64], b[64], rest[2];
  const int n = std::sscanf(line, " %63s %63s %1s", a, b, rest);
  return n == 2 && cli::parse_double(a, v) && cli::parse_double(b, r);
}

int run_stdin() {
  char line[256];
  long number = 0;
  while (std::fgets(line, sizeof line, stdin)) {
    ++number;
    const size_t len = std::strlen(line);
    if (len == sizeof line - 1 && line[len - 1] != '\n') {
      std::fprintf(stderr, "hlad-sim kappa: line %ld: too long\n", number);
      return 1;
    }
    if (len > 0 && line[len - 1] == '\n') line[len - 1] = '\0';
    double v = 0.0, r = 0.0;
    if (!parse_pair(line, &v, &r)) {
      std::fprintf(stderr, "hlad-sim kappa: line %ld: expected \"V R\" (two numbers), got \"%s\"\n", number,
                   line);
      return 1;
    }
    std::printf("%.6f\n", kappa_of(v, r));
  }
  return 0;
}

int run_map(const char* png) {
  const std::string data = std::string(png) + ".dat";
  FILE* f = std::fopen(data.c_str(), "w");
  if (!f) {
    std::fprintf(stderr, "hlad-sim kappa: cannot write %s\n", data.c_str());
    return 1;
  }
  constexpr int kNv = 200, kNr = 120;  // the plot's grid (inside the universe: the override is the edge)
  for (int i = 0; i <= kNv; ++i) {
    for (int j = 0; j <= kNr; ++j) {
      const double v = 20.0 * i / kNv * (i == kNv ? 0.9999 : 1.0);
      const double r = 0.24 * j / kNr * (j == kNr ? 0.9999 : 1.0);
      std::fprintf(f, "%.5f %.6f %.6f\n", v, r, kappa_of(v, r));
    }
    std::fprintf(f, "\n");
  }
  std::fclose(f);
  const std::string cmd = "gnuplot";
  FILE* gp = popen(cmd.c_str(), "w");
  if (!gp) {
    std::fprintf(stderr, "hlad-sim kappa: cannot run gnuplot\n");
    return 1;
  }
  std::fprintf(gp,
               "set terminal pngcairo size 900,700 enhanced font 'sans,11'\n"
               "set output '%s'\n"
               "set title 'Aggressiveness {/Symbol k}(v, |r|): firmware table (cf. the paper, Fig. 5)'\n"
               "set xlabel 'v (m/s)'\nset ylabel '|r| (rad/s)'\nset zlabel '{/Symbol k}' rotate\n"
               "set xrange [0:20]\nset yrange [0:0.24]\nset zrange [0:1]\nset cbrange [0:1]\n"
               "set palette rgb 33,13,10\nset pm3d depthorder\nset hidden3d\nset view 60,30\n"
               "set ticslevel 0\nunset key\n"
               "splot '%s' using 1:2:3 with pm3d\n",
               png, data.c_str());
  const int rc = pclose(gp);
  std::remove(data.c_str());
  if (rc != 0) {
    std::fprintf(stderr, "hlad-sim kappa: gnuplot failed (exit %d)\n", rc);
    return 1;
  }
  std::printf("%s\n", png);
  return 0;
}

}  // namespace

int cmd_kappa(int argc, char** argv) {
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    usage(stdout);
    return 0;
  }
  if (argc == 2 && std::strcmp(argv[1], "-") == 0) return run_stdin();
  if (argc == 3 && std::strcmp(argv[1], "--map") == 0) return run_map(argv[2]);
  double v = 0.0, r = 0.0;
  if (argc == 3 && cli::parse_double(argv[1], &v) && cli::parse_double(argv[2], &r)) {
    std::printf("%.6f\n", kappa_of(v, r));
    return 0;
  }
  usage(stderr);
  return 2;
}

}  // namespace hlad::sim
