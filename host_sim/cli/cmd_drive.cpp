// hlad-sim drive --scenario interaction|constant-speed --case N --model HLM-A|HLM-B [--as V2|V1]
//                [--competitor 1|2|3] [--out DIR] [--inputs FILE.csv] [--mapping FILE] ...
// A person drives V2 (against the host's controller) or V1 (a human reference drive) in a window,
// in real time at 100 Hz, with a game controller, a wheel or the keyboard; the drive is recorded
// like `hlad-sim run` plus inputs.csv and drive.json, which `hlad-sim replay DIR` re-runs exactly.
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>

#include "host_sim/cli/args.hpp"
#include "host_sim/cli/scenario_args.hpp"
#include "host_sim/hmi/drive.hpp"

namespace hlad::sim {
namespace {

void usage(FILE* f) {
  std::fprintf(
      f,
      "usage: hlad-sim drive --scenario interaction|constant-speed --case N --model HLM-A|HLM-B\n"
      "                      [--as V2|V1] [--competitor 1|2|3] [--out DIR] [--duration S]\n"
      "                      [--mapping FILE] [--inputs FILE.csv [--fast] [--no-window]]\n"
      "                      [--screenshot FILE.bmp --at T]\n"
      "  you drive V2 (default; the competitor, against the host's controller) or V1 (the host:\n"
      "  a human reference drive; V2 is then the IDM --competitor, default 2). A window follows\n"
      "  your car in real time at 100 Hz.\n"
      "  inputs: a game controller (SDL game-controller API, built-in gamepad mapping) or a wheel\n"
      "  (--mapping host_sim/hmi/mappings/g29.map); the keyboard's arrows when none is plugged in or\n"
      "  it is unplugged (left/right steer, up throttle, down brake). q or Esc ends the drive,\n"
      "  space pauses.\n"
      "  --inputs FILE.csv: scripted inputs (columns t,steer,throttle,brake; each row holds until\n"
      "  the next) instead of live ones; --fast: not paced; --no-window: no window at all.\n"
      "  writes DIR/trajectory.csv, metrics.json, can.log (as `run`), inputs.csv (every 10 ms\n"
      "  step: source, raw axes/keys, mapped steer/throttle/brake, commands) and drive.json;\n"
      "  DIR defaults to drives/<case>_<as>_<model>_<UTC time>.\n");
}

// The drive's own flags: --as, --inputs, --mapping, --screenshot, --at, --fast, --no-window.
struct DriveArgs {
  cli::ScenarioArgs scene;
  DriveOptions opt;
  bool have_at = false;
};

bool take_drive_flag(int argc, const char* const* argv, int* i, DriveArgs* d, std::string* err) {
  const std::string a = argv[*i];
  if (a == "--fast") {
    d->opt.realtime = false;
    return true;
  }
  if (a == "--no-window") {
    d->opt.window = false;
    return true;
  }
  if (a != "--as" && a != "--inputs" && a != "--mapping" && a != "--screenshot" && a != "--at") {
    *err = "unknown argument '" + a + "'";
    return false;
  }
  std::string v;
  if (!cli::take_value(argc, argv, i, &v, err)) return false;
  if (a == "--as") {
    if (v != "V1" && v != "V2") {
      *err = "--as must be V2 or V1 (got '" + v + "')";
      return false;
    }
    d->opt.driven = v == "V1" ? kDrivenHost : kDrivenNeighbour;
  } else if (a == "--inputs") {
    d->opt.inputs_path = v;
  } else if (a == "--mapping") {
    d->opt.mapping_path = v;
  } else if (a == "--screenshot") {
    d->opt.screenshot = v;
  } else {
    d->have_at = true;
    return cli::number_flag("--at", v, 0.0, 1e9, &d->opt.screenshot_at, err, "a time >= 0 s");
  }
  return true;
}

// What no single flag can check; "" when the drive can start.
std::string check(DriveArgs* d) {
  DriveOptions& opt = d->opt;
  const std::string missing = cli::missing_scenario_flag(d->scene);
  if (!missing.empty()) return missing;
  opt.id = d->scene.id;
  opt.duration_s = d->scene.duration_s;
  opt.out_dir = d->scene.out_dir;
  const bool interaction = opt.id.set == ScenarioSet::kInteraction;
  if (d->scene.have_competitor && !(interaction && opt.driven == kDrivenHost)) {
    return "--competitor applies to --as V1 in the interaction set only";
  }
  if (interaction && opt.driven == kDrivenHost && !d->scene.have_competitor) opt.id.competitor = 2;
  if (opt.id.lanes != 0 || opt.id.lane_width != 0.0) {
    return "--lanes and --lane-width apply to run only (the viewer draws [road]'s lanes)";
  }
  ScenarioId check = opt.id;
  if (interaction && opt.driven == kDrivenNeighbour) check.competitor = 2;
  const std::string bad = validate(check);
  if (!bad.empty()) return bad;
  if (opt.inputs_path.empty() && !opt.window)
    return "--no-window needs --inputs FILE.csv (live input needs the window)";
  if (opt.inputs_path.empty() && !opt.realtime) return "--fast applies to scripted drives (--inputs) only";
  if (!opt.screenshot.empty() && !opt.window) return "--screenshot needs the window";
  if (d->have_at && opt.screenshot.empty()) return "--at goes with --screenshot FILE.bmp";
  return "";
}

// drives/<set>_case<N>_<V1|V2>_<model>_<UTC time>
std::string default_out_dir(const DriveOptions& opt) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::gmtime(&now));
  return std::string("drives/") + (opt.id.set == ScenarioSet::kInteraction ? "ia" : "cs") + "_case" +
         std::to_string(opt.id.case_no) + (opt.driven == kDrivenHost ? "_V1_" : "_V2_") + opt.id.model + "_" +
         stamp;
}

void print_summary(const DriveOptions& opt, const DriveResult& r) {
  ScenarioId shown = opt.id;
  if (opt.driven == kDrivenNeighbour) shown.competitor = 0;
  std::printf("%s", metrics_text(shown, r.run.metrics, r.run.facts).c_str());
  std::printf("drive: you drove %s for %.2f s%s%s; %zu input steps; files in %s\n",
              opt.driven == kDrivenHost ? "V1" : "V2", r.run.samples.back().t,
              r.stopped_early ? " (ended early)" : "",
              r.controller_removals > 0 ? ", the controller was unplugged" : "", r.inputs.size(),
              opt.out_dir.c_str());
  if (!opt.screenshot.empty()) std::printf("screenshot written to %s\n", opt.screenshot.c_str());
}

}  // namespace

int cmd_drive(int argc, char** argv) {
  DriveArgs d;
  std::string err;
  for (int i = 1; i < argc; ++i) {
    if (cli::is_help(argv[i])) {
      usage(stdout);
      return 0;
    }
    const cli::Taken taken = cli::take_scenario_flag(argc, argv, &i, &d.scene, &err);
    if (taken == cli::Taken::kError ||
        (taken == cli::Taken::kNo && !take_drive_flag(argc, argv, &i, &d, &err))) {
      cli::usage_error("drive", err);
      usage(stderr);
      return cli::kUsage;
    }
  }
  err = check(&d);
  if (!err.empty()) return cli::usage_error("drive", err);
  DriveOptions& opt = d.opt;
  if (opt.out_dir.empty()) opt.out_dir = default_out_dir(opt);
  if (!make_dirs(opt.out_dir)) {
    std::fprintf(stderr, "hlad-sim drive: --out %s: cannot create the directory\n", opt.out_dir.c_str());
    return 1;
  }
  const DriveResult r = run_drive(opt);
  if (!r.error.empty()) {
    std::fprintf(stderr, "hlad-sim drive: %s\n", r.error.c_str());
    return 1;
  }
  if (!write_drive_files(opt, r, &err)) {
    std::fprintf(stderr, "hlad-sim drive: %s\n", err.c_str());
    return 1;
  }
  print_summary(opt, r);
  return 0;
}

}  // namespace hlad::sim
