// hlad-sim watch DIR: replay a recorded run (DIR/trajectory.csv) in the top-down view.
// Keys: space pause/resume, right arrow one step (paused), up/down speed x2 / /2, 1/2/3 follow
// V1/V2/V3, q or Esc quit. --screenshot FILE.bmp --at T draws the frame at time T, saves it, exits.
#include <SDL2/SDL.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "hlad/params.hpp"
#include "host_sim/drive.hpp"
#include "host_sim/viewer.hpp"

namespace hlad::sim {
namespace {

int usage(FILE* out, int code) {
  std::fprintf(out,
               "usage: hlad-sim watch DIR [--follow V1|V2|V3] [--speed X] [--screenshot FILE.bmp --at T]\n"
               "  replays DIR/trajectory.csv; keys: space pause, right step, up/down speed, 1/2/3 follow, q quit\n");
  return code;
}

// Reads DIR/trajectory.csv into view frames; the required columns are the leading columns of
// `hlad-sim run`; v2_kappa and apf_risk are shown when present.
bool load_frames(const std::string& path, std::vector<ViewFrame>* frames, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  std::string header;
  if (!std::getline(in, header)) {
    *error = path + ": empty file";
    return false;
  }
  std::map<std::string, int> col;
  {
    std::stringstream ss(header);
    std::string name;
    int i = 0;
    while (std::getline(ss, name, ',')) col[name] = i++;
  }
  const char* required[] = {"t", "host_x", "host_y", "host_vx", "host_yaw", "host_kappa", "host_mode",
                            "host_decision", "v2_x", "v2_y", "v2_vx", "v2_yaw", "v3_x", "v3_y", "v3_yaw"};
  for (const char* r : required) {
    if (!col.count(r)) {
      *error = path + ": missing column '" + r + "'";
      return false;
    }
  }
  const auto optional = [&](const char* name) { return col.count(name) ? col[name] : -1; };
  const int c_kn = optional("v2_kappa");
  const int c_risk = optional("apf_risk");
  const int c_lc = optional("host_lc_state");
  std::string line;
  int line_no = 1;
  std::vector<double> v;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    v.clear();
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double d = std::strtod(cell.c_str(), &end);
      v.push_back((end == cell.c_str()) ? 0.0 : d);
    }
    if (v.size() < col.size()) {
      *error = path + ":" + std::to_string(line_no) + ": " + std::to_string(v.size()) + " fields, expected " +
               std::to_string(col.size());
      return false;
    }
    ViewFrame f;
    f.t = v[col["t"]];
    const char* names[3] = {"host", "v2", "v3"};
    for (int k = 0; k < 3; ++k) {
      const std::string n = names[k];
      f.vehicles[k].present = true;
      f.vehicles[k].x = v[col[n + "_x"]];
      f.vehicles[k].y = v[col[n + "_y"]];
      f.vehicles[k].yaw = v[col[n + "_yaw"]];
      f.vehicles[k].length = params::kVehicle.length;
      f.vehicles[k].width = params::kVehicle.width;
    }
    f.host_vx = v[col["host_vx"]];
    f.v2_vx = v[col["v2_vx"]];
    f.kappa_host = v[col["host_kappa"]];
    f.mode = static_cast<int>(v[col["host_mode"]]);
    f.decision = static_cast<int>(v[col["host_decision"]]);
    if (c_kn >= 0) f.kappa_neighbour = v[static_cast<size_t>(c_kn)];
    if (c_risk >= 0) f.apf_risk = v[static_cast<size_t>(c_risk)];
    if (c_lc >= 0) f.lc_state = static_cast<int>(v[static_cast<size_t>(c_lc)]);
    frames->push_back(f);
  }
  if (frames->empty()) {
    *error = path + ": no samples";
    return false;
  }
  return true;
}

// A recorded drive (hlad-sim drive: DIR/drive.json and DIR/inputs.csv): the person's inputs of
// each frame as its notice line.
void attach_drive_inputs(const std::string& dir, std::vector<ViewFrame>* frames) {
  DriveOptions d;
  std::string err;
  std::vector<InputRow> rows;
  if (!read_drive_json(dir + "/drive.json", &d, &err) || !read_inputs_csv(dir + "/inputs.csv", kKeyboardGains, &rows, &err)) {
    return;
  }
  for (size_t k = 0; k < frames->size(); ++k) {
    const InputRow& r = rows[k < rows.size() ? k : rows.size() - 1];
    char line[160];
    std::snprintf(line, sizeof line, "a person drove %s | %s | steer %+.2f  throttle %.2f  brake %.2f",
                  d.driven == kDrivenHost ? "V1 (host)" : "V2", input_source_name(r.source), r.mapped.steer,
                  r.mapped.throttle, r.mapped.brake);
    (*frames)[k].notice = line;
  }
}

}  // namespace

int cmd_watch(int argc, char** argv) {
  std::string dir;
  std::string screenshot;
  double at = -1.0;
  double speed = 1.0;
  int follow = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--help" || a == "-h") return usage(stdout, 0);
    if (a == "--follow" && has_value) {
      const std::string v = argv[++i];
      if (v == "V1") follow = 0;
      else if (v == "V2") follow = 1;
      else if (v == "V3") follow = 2;
      else {
        std::fprintf(stderr, "hlad-sim watch: --follow takes V1, V2 or V3, not '%s'\n", v.c_str());
        return 2;
      }
    } else if (a == "--speed" && has_value) {
      speed = std::atof(argv[++i]);
      if (!(speed > 0.0 && speed <= 64.0)) {
        std::fprintf(stderr, "hlad-sim watch: --speed takes a factor in (0, 64]\n");
        return 2;
      }
    } else if (a == "--screenshot" && has_value) {
      screenshot = argv[++i];
    } else if (a == "--at" && has_value) {
      char* end = nullptr;
      at = std::strtod(argv[++i], &end);
      if (*end != '\0' || at < 0.0) {
        std::fprintf(stderr, "hlad-sim watch: --at takes a time in seconds\n");
        return 2;
      }
    } else if (!a.empty() && a[0] != '-' && dir.empty()) {
      dir = a;
    } else {
      std::fprintf(stderr, "hlad-sim watch: unknown or incomplete argument '%s'\n", a.c_str());
      return usage(stderr, 2);
    }
  }
  if (dir.empty()) return usage(stderr, 2);
  if (!screenshot.empty() && at < 0.0) at = 0.0;

  std::vector<ViewFrame> frames;
  std::string error;
  if (!load_frames(dir + "/trajectory.csv", &frames, &error)) {
    std::fprintf(stderr, "hlad-sim watch: %s\n", error.c_str());
    return 1;
  }
  attach_drive_inputs(dir, &frames);
  Viewer viewer;
  if (!viewer.open("hlad-sim watch " + dir, &error)) {
    std::fprintf(stderr, "hlad-sim watch: %s\n", error.c_str());
    return 1;
  }
  if (!screenshot.empty()) {
    size_t k = 0;
    while (k + 1 < frames.size() && frames[k].t < at - 1e-9) ++k;
    viewer.draw(frames[k], follow);
    if (!viewer.save_bmp(screenshot, &error)) {
      std::fprintf(stderr, "hlad-sim watch: %s\n", error.c_str());
      return 1;
    }
    viewer.present();
    std::printf("screenshot of t=%.2f s written to %s\n", frames[k].t, screenshot.c_str());
    return 0;
  }

  // Real-time replay: the index advances with wall time * speed.
  bool paused = false;
  double t_play = frames.front().t;
  size_t k = 0;
  uint32_t last = SDL_GetTicks();
  for (;;) {
    SDL_Event e;
    bool step = false;
    while (SDL_PollEvent(&e)) {
      if (e.type == SDL_QUIT) return 0;
      if (e.type != SDL_KEYDOWN) continue;
      switch (e.key.keysym.sym) {
        case SDLK_q:
        case SDLK_ESCAPE: return 0;
        case SDLK_SPACE: paused = !paused; break;
        case SDLK_RIGHT: step = true; break;
        case SDLK_UP: speed = speed * 2.0 > 64.0 ? 64.0 : speed * 2.0; break;
        case SDLK_DOWN: speed = speed / 2.0 < 1.0 / 16.0 ? 1.0 / 16.0 : speed / 2.0; break;
        case SDLK_1: follow = 0; break;
        case SDLK_2: follow = 1; break;
        case SDLK_3: follow = 2; break;
        default: break;
      }
    }
    const uint32_t now = SDL_GetTicks();
    if (!paused) t_play += (now - last) / 1000.0 * speed;
    if (paused && step && k + 1 < frames.size()) t_play = frames[k + 1].t;
    last = now;
    while (k + 1 < frames.size() && frames[k + 1].t <= t_play + 1e-9) ++k;
    ViewFrame f = frames[k];
    char status[96];
    std::snprintf(status, sizeof status, "%s  x%.3g  (space pause, right step, up/down speed, q quit)",
                  paused ? "paused" : (k + 1 == frames.size() ? "end" : "playing"), speed);
    f.status = status;
    viewer.draw(f, follow);
    viewer.present();
    SDL_Delay(10);
  }
}

}  // namespace hlad::sim
