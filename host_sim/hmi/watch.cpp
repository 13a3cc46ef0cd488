// hlad-sim watch: a recorded run replayed in the top-down view (host_sim/hmi/watch.hpp).
#include "host_sim/hmi/watch.hpp"

#include <SDL2/SDL.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "hlad/params.hpp"
#include "host_sim/hmi/drive.hpp"
#include "host_sim/loop/parse.hpp"

namespace hlad::sim {
namespace {

// One trajectory.csv row into a view frame (col: the header's names to their indices).
ViewFrame frame_of_row(const std::vector<double>& v, std::map<std::string, int>& col) {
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
  if (col.count("v2_kappa")) f.kappa_neighbour = v[col["v2_kappa"]];
  if (col.count("apf_risk")) f.apf_risk = v[col["apf_risk"]];
  if (col.count("host_lc_state")) f.lc_state = static_cast<int>(v[col["host_lc_state"]]);
  return f;
}

// The fields of one line as numbers; false with the first field that is not one.
bool numbers_of(const std::string& line, std::vector<double>* v, std::string* bad) {
  v->clear();
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    double d = 0.0;
    if (!parse_double(cell, &d)) {
      *bad = cell;
      return false;
    }
    v->push_back(d);
  }
  return true;
}

}  // namespace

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
  const char* required[] = {"t",          "host_x",    "host_y",        "host_vx", "host_yaw",
                            "host_kappa", "host_mode", "host_decision", "v2_x",    "v2_y",
                            "v2_vx",      "v2_yaw",    "v3_x",          "v3_y",    "v3_yaw"};
  for (const char* r : required) {
    if (!col.count(r)) {
      *error = path + ": missing column '" + r + "'";
      return false;
    }
  }
  std::string line, bad;
  int line_no = 1;
  std::vector<double> v;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    if (!numbers_of(line, &v, &bad)) {
      *error = where + "'" + bad + "' is not a number";
      return false;
    }
    if (v.size() < col.size()) {
      *error = where + std::to_string(v.size()) + " fields, expected " + std::to_string(col.size());
      return false;
    }
    frames->push_back(frame_of_row(v, col));
  }
  if (frames->empty()) {
    *error = path + ": no samples";
    return false;
  }
  return true;
}

void attach_drive_inputs(const std::string& dir, std::vector<ViewFrame>* frames) {
  DriveOptions d;
  std::string err;
  std::vector<InputRow> rows;
  if (!read_drive_json(dir + "/drive.json", &d, &err) ||
      !read_inputs_csv(dir + "/inputs.csv", kKeyboardGains, &rows, &err) || rows.empty()) {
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

bool screenshot(Viewer& viewer, const std::vector<ViewFrame>& frames, int follow, double at,
                const std::string& path, std::string* error) {
  size_t k = 0;
  while (k + 1 < frames.size() && frames[k].t < at - 1e-9) ++k;
  viewer.draw(frames[k], follow);
  if (!viewer.save_bmp(path, error)) return false;
  viewer.present();
  std::printf("screenshot of t=%.2f s written to %s\n", frames[k].t, path.c_str());
  return true;
}

namespace {

// Keys: space pause, right step, up/down speed, 1/2/3 follow; false on q, Esc or window close.
bool handle_keys(bool* paused, bool* step, double* speed, int* follow) {
  SDL_Event e;
  while (SDL_PollEvent(&e)) {
    if (e.type == SDL_QUIT) return false;
    if (e.type != SDL_KEYDOWN) continue;
    switch (e.key.keysym.sym) {
      case SDLK_q:
      case SDLK_ESCAPE:
        return false;
      case SDLK_SPACE:
        *paused = !*paused;
        break;
      case SDLK_RIGHT:
        *step = true;
        break;
      case SDLK_UP:
        *speed = *speed * 2.0 > 64.0 ? 64.0 : *speed * 2.0;
        break;
      case SDLK_DOWN:
        *speed = *speed / 2.0 < 1.0 / 16.0 ? 1.0 / 16.0 : *speed / 2.0;
        break;
      case SDLK_1:
        *follow = 0;
        break;
      case SDLK_2:
        *follow = 1;
        break;
      case SDLK_3:
        *follow = 2;
        break;
      default:
        break;
    }
  }
  return true;
}

}  // namespace

void play(Viewer& viewer, const std::vector<ViewFrame>& frames, int follow, double speed) {
  bool paused = false;
  double t_play = frames.front().t;
  size_t k = 0;
  uint32_t last = SDL_GetTicks();
  for (;;) {
    bool step = false;
    if (!handle_keys(&paused, &step, &speed, &follow)) return;
    const uint32_t now = SDL_GetTicks();
    if (!paused) t_play += (now - last) / 1000.0 * speed;  // the index advances with wall time * speed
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
