// hlad-sim replay DIR [--out DIR2]: re-runs a recorded drive from DIR/inputs.csv (row k is step k,
// the commands as recorded, %.17g) with DIR/drive.json's scenario, without a window and not
// paced, writes the run's files into DIR2 (default DIR/replay), prints the metrics and checks that
// trajectory.csv, can.log, metrics.json and inputs.csv are byte-identical to the recording.
#include <cstdio>
#include <cstring>
#include <string>

#include "host_sim/cli/args.hpp"
#include "host_sim/hmi/drive.hpp"

namespace hlad::sim {

int cmd_replay(int argc, char** argv) {
  std::string dir, out;
  for (int i = 1; i < argc; ++i) {
    if (cli::is_help(argv[i])) {
      std::printf(
          "usage: hlad-sim replay DIR [--out DIR2]\n"
          "  re-runs the drive recorded in DIR (drive.json, inputs.csv) exactly, writes DIR2\n"
          "  (default DIR/replay), prints the metrics and compares the files with DIR's\n"
          "  (exit 0: trajectory.csv, can.log, metrics.json, inputs.csv identical)\n");
      return 0;
    }
    std::string e;
    if (std::strcmp(argv[i], "--out") == 0) {
      if (!cli::take_value(argc, argv, &i, &out, &e)) return cli::usage_error("replay", e);
    } else if (argv[i][0] != '-' && dir.empty()) {
      dir = argv[i];
    } else {
      return cli::usage_error("replay", std::string("unknown or extra argument '") + argv[i] + "'");
    }
  }
  if (dir.empty()) {
    std::fprintf(stderr, "usage: hlad-sim replay DIR [--out DIR2]\n");
    return cli::kUsage;
  }
  if (out.empty()) out = dir + "/replay";
  DriveOptions opt;
  std::string err;
  if (!read_drive_json(dir + "/drive.json", &opt, &err)) {
    std::fprintf(stderr, "hlad-sim replay: %s\n", err.c_str());
    return 1;
  }
  opt.inputs_path = dir + "/inputs.csv";
  opt.exact_inputs = true;
  opt.window = false;
  opt.realtime = false;
  opt.out_dir = out;
  if (!make_dirs(out)) {
    std::fprintf(stderr, "hlad-sim replay: --out %s: cannot create the directory\n", out.c_str());
    return 1;
  }
  const DriveResult r = run_drive(opt);
  if (!r.error.empty()) {
    std::fprintf(stderr, "hlad-sim replay: %s\n", r.error.c_str());
    return 1;
  }
  if (!write_drive_files(opt, r, &err)) {
    std::fprintf(stderr, "hlad-sim replay: %s\n", err.c_str());
    return 1;
  }
  ScenarioId shown = opt.id;
  if (opt.driven == kDrivenNeighbour) shown.competitor = 0;
  std::printf("%s", metrics_text(shown, r.run.metrics, r.run.facts).c_str());
  int differ = 0;
  for (const char* f : {"trajectory.csv", "can.log", "metrics.json", "inputs.csv"}) {
    const std::string d = compare_files(dir + "/" + f, out + "/" + f);
    if (d.empty()) {
      std::printf("replay: %-15s identical\n", f);
    } else {
      std::printf("replay: %-15s DIFFERS: %s\n", f, d.c_str());
      ++differ;
    }
  }
  std::printf("replay: %zu steps of %s driven by %s; files in %s\n", r.inputs.size(),
              opt.driven == kDrivenHost ? "V1" : "V2", "the recorded inputs", out.c_str());
  return differ == 0 ? 0 : 1;
}

}  // namespace hlad::sim
