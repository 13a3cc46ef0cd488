// hlad-sim watch DIR [--follow V1|V2|V3] [--speed X] [--screenshot FILE.bmp --at T]: replays a
// recorded run in the top-down view (host_sim/hmi/watch.hpp).
#include <cstdio>
#include <string>
#include <vector>

#include "host_sim/cli/args.hpp"
#include "host_sim/hmi/watch.hpp"

namespace hlad::sim {
namespace {

int usage(FILE* out, int code) {
  std::fprintf(
      out,
      "usage: hlad-sim watch DIR [--follow V1|V2|V3] [--speed X] [--screenshot FILE.bmp --at T]\n"
      "  replays DIR/trajectory.csv; keys: space pause, right step, up/down speed, 1/2/3 follow, q quit\n");
  return code;
}

struct WatchArgs {
  std::string dir, screenshot;
  double at = -1.0;
  double speed = 1.0;
  int follow = 0;
};

// One flag (and its value) of argv[*i]; false with *err.
bool take_flag(int argc, const char* const* argv, int* i, WatchArgs* w, std::string* err) {
  const std::string a = argv[*i];
  if (a != "--follow" && a != "--speed" && a != "--screenshot" && a != "--at") {
    if (a.empty() || a[0] == '-' || !w->dir.empty()) {
      *err = "unknown or extra argument '" + a + "'";
      return false;
    }
    w->dir = a;
    return true;
  }
  std::string v;
  if (!cli::take_value(argc, argv, i, &v, err)) return false;
  if (a == "--follow") {
    w->follow = v == "V1" ? 0 : v == "V2" ? 1 : v == "V3" ? 2 : -1;
    if (w->follow < 0) *err = "--follow takes V1, V2 or V3, not '" + v + "'";
    return w->follow >= 0;
  }
  if (a == "--speed")
    return cli::number_flag("--speed", v, 1e-9, 64.0, &w->speed, err, "a factor in (0, 64]");
  if (a == "--at") return cli::number_flag("--at", v, 0.0, 1e9, &w->at, err, "a time >= 0 s");
  w->screenshot = v;
  return true;
}

}  // namespace

int cmd_watch(int argc, char** argv) {
  WatchArgs w;
  std::string err;
  for (int i = 1; i < argc; ++i) {
    if (cli::is_help(argv[i])) return usage(stdout, 0);
    if (!take_flag(argc, argv, &i, &w, &err)) {
      cli::usage_error("watch", err);
      return usage(stderr, cli::kUsage);
    }
  }
  if (w.dir.empty()) return usage(stderr, cli::kUsage);
  if (!w.screenshot.empty() && w.at < 0.0) w.at = 0.0;
  std::vector<ViewFrame> frames;
  if (!load_frames(w.dir + "/trajectory.csv", &frames, &err)) {
    std::fprintf(stderr, "hlad-sim watch: %s\n", err.c_str());
    return 1;
  }
  attach_drive_inputs(w.dir, &frames);
  Viewer viewer;
  if (!viewer.open("hlad-sim watch " + w.dir, &err)) {
    std::fprintf(stderr, "hlad-sim watch: %s\n", err.c_str());
    return 1;
  }
  if (!w.screenshot.empty()) {
    if (screenshot(viewer, frames, w.follow, w.at, w.screenshot, &err)) return 0;
    std::fprintf(stderr, "hlad-sim watch: %s\n", err.c_str());
    return 1;
  }
  play(viewer, frames, w.follow, w.speed);
  return 0;
}

}  // namespace hlad::sim
