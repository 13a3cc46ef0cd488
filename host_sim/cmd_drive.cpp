// hlad-sim drive --scenario interaction|constant-speed --case N --model HLM-A|HLM-B [--as V2|V1]
//                [--competitor 1|2|3] [--out DIR] [--inputs FILE.csv] [--mapping FILE] ...
// A person drives V2 (against the host's controller) or V1 (a human reference drive) in a window,
// in real time at 100 Hz, with a game controller, a wheel or the keyboard; the drive is recorded
// like `hlad-sim run` plus inputs.csv and drive.json, which `hlad-sim replay DIR` re-runs exactly.
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>

#include "host_sim/cli.hpp"
#include "host_sim/drive.hpp"

namespace hlad::sim {
namespace {

void usage(FILE* f) {
  std::fprintf(f,
               "usage: hlad-sim drive --scenario interaction|constant-speed --case N --model HLM-A|HLM-B\n"
               "                      [--as V2|V1] [--competitor 1|2|3] [--out DIR] [--duration S]\n"
               "                      [--mapping FILE] [--inputs FILE.csv [--fast] [--no-window]]\n"
               "                      [--screenshot FILE.bmp --at T]\n"
               "  you drive V2 (default; the competitor, against the host's controller) or V1 (the host:\n"
               "  a human reference drive; V2 is then the IDM --competitor, default 2). A window follows\n"
               "  your car in real time at 100 Hz.\n"
               "  inputs: a game controller (SDL game-controller API, built-in gamepad mapping) or a wheel\n"
               "  (--mapping host_sim/mappings/g29.map); the keyboard's arrows when none is plugged in or\n"
               "  it is unplugged (left/right steer, up throttle, down brake). q or Esc ends the drive,\n"
               "  space pauses.\n"
               "  --inputs FILE.csv: scripted inputs (columns t,steer,throttle,brake; each row holds until\n"
               "  the next) instead of live ones; --fast: not paced; --no-window: no window at all.\n"
               "  writes DIR/trajectory.csv, metrics.json, can.log (as `run`), inputs.csv (every 10 ms\n"
               "  step: source, raw axes/keys, mapped steer/throttle/brake, commands) and drive.json;\n"
               "  DIR defaults to drives/<case>_<as>_<model>_<UTC time>.\n");
}

}  // namespace

int cmd_drive(int argc, char** argv) {
  DriveOptions opt;
  std::string scenario;
  bool have_case = false, have_model = false, have_competitor = false, have_at = false;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    if (cli::is_help(a)) {
      usage(stdout);
      return 0;
    }
    if (std::strcmp(a, "--fast") == 0) {
      opt.realtime = false;
      continue;
    }
    if (std::strcmp(a, "--no-window") == 0) {
      opt.window = false;
      continue;
    }
    const char* valued[] = {"--scenario", "--case",    "--model",    "--as",         "--competitor", "--out",
                            "--inputs",   "--mapping", "--duration", "--screenshot", "--at"};
    bool known = false;
    for (const char* v : valued) known = known || std::strcmp(a, v) == 0;
    if (!known) {
      std::fprintf(stderr, "hlad-sim drive: unknown argument '%s'\n", a);
      usage(stderr);
      return cli::kUsage;
    }
    std::string v;
    if (!cli::take_value(argc, argv, &i, &v)) return cli::kUsage;
    if (std::strcmp(a, "--scenario") == 0) {
      scenario = v;
      if (!parse_set(v, &opt.id.set)) {
        std::fprintf(stderr, "hlad-sim drive: --scenario must be interaction or constant-speed (got '%s')\n",
                     v.c_str());
        return cli::kUsage;
      }
    } else if (std::strcmp(a, "--case") == 0) {
      if (!cli::parse_int(v, &opt.id.case_no)) {
        std::fprintf(stderr, "hlad-sim drive: --case needs a number (got '%s')\n", v.c_str());
        return cli::kUsage;
      }
      have_case = true;
    } else if (std::strcmp(a, "--model") == 0) {
      opt.id.model = v;
      have_model = true;
    } else if (std::strcmp(a, "--as") == 0) {
      if (v != "V1" && v != "V2") {
        std::fprintf(stderr, "hlad-sim drive: --as must be V2 or V1 (got '%s')\n", v.c_str());
        return cli::kUsage;
      }
      opt.driven = v == "V1" ? kDrivenHost : kDrivenNeighbour;
    } else if (std::strcmp(a, "--competitor") == 0) {
      if (!cli::parse_int(v, &opt.id.competitor) || opt.id.competitor < 1 || opt.id.competitor > 3) {
        std::fprintf(stderr, "hlad-sim drive: --competitor must be 1, 2 or 3 (got '%s')\n", v.c_str());
        return cli::kUsage;
      }
      have_competitor = true;
    } else if (std::strcmp(a, "--out") == 0) {
      opt.out_dir = v;
    } else if (std::strcmp(a, "--inputs") == 0) {
      opt.inputs_path = v;
    } else if (std::strcmp(a, "--mapping") == 0) {
      opt.mapping_path = v;
    } else if (std::strcmp(a, "--screenshot") == 0) {
      opt.screenshot = v;
    } else if (std::strcmp(a, "--duration") == 0 || std::strcmp(a, "--at") == 0) {
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      const bool dur = std::strcmp(a, "--duration") == 0;
      if (*end != '\0' || !(dur ? (d > 0.0 && d <= 3600.0) : d >= 0.0)) {
        std::fprintf(stderr, "hlad-sim drive: %s must be %s (got '%s')\n", a,
                     dur ? "in (0, 3600] s" : "a time >= 0 s", v.c_str());
        return cli::kUsage;
      }
      (dur ? opt.duration_s : opt.screenshot_at) = d;
      have_at = have_at || !dur;
    }
  }
  if (scenario.empty() || !have_case || !have_model) {
    std::fprintf(stderr, "hlad-sim drive: %s is required\n",
                 scenario.empty() ? "--scenario"
                 : !have_case     ? "--case"
                                  : "--model");
    usage(stderr);
    return cli::kUsage;
  }
  const bool interaction = opt.id.set == ScenarioSet::kInteraction;
  if (have_competitor && !(interaction && opt.driven == kDrivenHost)) {
    std::fprintf(stderr, "hlad-sim drive: --competitor applies to --as V1 in the interaction set only\n");
    return cli::kUsage;
  }
  if (interaction && opt.driven == kDrivenHost && !have_competitor) opt.id.competitor = 2;
  ScenarioId check = opt.id;
  if (interaction && opt.driven == kDrivenNeighbour) check.competitor = 2;
  const std::string bad = validate(check);
  if (!bad.empty()) {
    std::fprintf(stderr, "hlad-sim drive: %s\n", bad.c_str());
    return cli::kUsage;
  }
  if (opt.inputs_path.empty() && !opt.window) {
    std::fprintf(stderr,
                 "hlad-sim drive: --no-window needs --inputs FILE.csv (live input needs the window)\n");
    return cli::kUsage;
  }
  if (opt.inputs_path.empty() && !opt.realtime) {
    std::fprintf(stderr, "hlad-sim drive: --fast applies to scripted drives (--inputs) only\n");
    return cli::kUsage;
  }
  if (!opt.screenshot.empty() && !opt.window) {
    std::fprintf(stderr, "hlad-sim drive: --screenshot needs the window\n");
    return cli::kUsage;
  }
  if (have_at && opt.screenshot.empty()) {
    std::fprintf(stderr, "hlad-sim drive: --at goes with --screenshot FILE.bmp\n");
    return cli::kUsage;
  }
  if (opt.out_dir.empty()) {
    char stamp[32];
    const std::time_t now = std::time(nullptr);
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::gmtime(&now));
    opt.out_dir = std::string("drives/") + (interaction ? "ia" : "cs") + "_case" +
                  std::to_string(opt.id.case_no) + (opt.driven == kDrivenHost ? "_V1_" : "_V2_") +
                  opt.id.model + "_" + stamp;
  }
  if (!make_dirs(opt.out_dir)) {
    std::fprintf(stderr, "hlad-sim drive: --out %s: cannot create the directory\n", opt.out_dir.c_str());
    return 1;
  }
  const DriveResult r = run_drive(opt);
  if (!r.error.empty()) {
    std::fprintf(stderr, "hlad-sim drive: %s\n", r.error.c_str());
    return 1;
  }
  std::string err;
  if (!write_drive_files(opt, r, &err)) {
    std::fprintf(stderr, "hlad-sim drive: %s\n", err.c_str());
    return 1;
  }
  ScenarioId shown = opt.id;
  if (opt.driven == kDrivenNeighbour) shown.competitor = 0;
  std::printf("%s", metrics_text(shown, r.run.metrics, r.run.facts).c_str());
  std::printf("drive: you drove %s for %.2f s%s%s; %zu input steps; files in %s\n",
              opt.driven == kDrivenHost ? "V1" : "V2", r.run.samples.back().t,
              r.stopped_early ? " (ended early)" : "",
              r.controller_removals > 0 ? ", the controller was unplugged" : "", r.inputs.size(),
              opt.out_dir.c_str());
  if (!opt.screenshot.empty()) std::printf("screenshot written to %s\n", opt.screenshot.c_str());
  return 0;
}

}  // namespace hlad::sim
