#include "host_sim/hmi/inputs.hpp"

#include <SDL2/SDL.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "host_sim/loop/parse.hpp"

namespace hlad::sim {
namespace {

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

// Normalised pedal travel in [0, 1] with a dead zone at rest.
double pedal(const AxisMap& a, double raw) {
  if (a.index < 0 || a.to == a.from) return 0.0;
  const double p = std::clamp((raw - a.from) / (a.to - a.from), 0.0, 1.0);
  if (p <= a.deadzone) return 0.0;
  return (p - a.deadzone) / (1.0 - a.deadzone);
}

// Normalised steering in [-1, 1] (+1 at a.from = full left) with a dead zone around the centre.
double steering(const AxisMap& a, double raw) {
  if (a.index < 0 || a.to == a.from) return 0.0;
  const double u = std::clamp((raw - a.from) / (a.to - a.from), 0.0, 1.0);
  const double s = 1.0 - 2.0 * u;
  const double m = std::fabs(s);
  if (m <= a.deadzone) return 0.0;
  return std::copysign((m - a.deadzone) / (1.0 - a.deadzone), s);
}

double ramp(double value, double target, double rate, double dt) {
  const double step = rate * dt;
  if (value < target) return std::min(target, value + step);
  return std::max(target, value - step);
}

// The axis of `a` on the device: a game-controller axis name or a joystick axis index.
bool resolve_axis(bool joystick_api, AxisMap* a, std::string* why) {
  if (joystick_api) {
    double idx = -1.0;
    if (!parse_double(a->axis, &idx) || idx < 0 || idx > 63 || idx != std::floor(idx)) {
      *why = "joystick axis '" + a->axis + "' is not an index 0..63";
      return false;
    }
    a->index = static_cast<int>(idx);
    return true;
  }
  const SDL_GameControllerAxis ax = SDL_GameControllerGetAxisFromString(a->axis.c_str());
  if (ax == SDL_CONTROLLER_AXIS_INVALID) {
    *why =
        "'" + a->axis + "' is no game-controller axis (leftx lefty rightx righty lefttrigger righttrigger)";
    return false;
  }
  a->index = static_cast<int>(ax);
  return true;
}

}  // namespace

const char* input_source_name(InputSource s) {
  switch (s) {
    case InputSource::kKeyboard:
      return "keyboard";
    case InputSource::kController:
      return "controller";
    case InputSource::kScript:
      return "script";
  }
  return "?";
}

bool parse_input_source(const std::string& text, InputSource* out) {
  for (InputSource s : {InputSource::kKeyboard, InputSource::kController, InputSource::kScript}) {
    if (text == input_source_name(s)) {
      *out = s;
      return true;
    }
  }
  return false;
}

namespace {

// steer.* / throttle.* / brake.*: "" when taken, else what is wrong.
std::string set_axis_key(const std::string& key, const std::string& value, Mapping* m) {
  const size_t dot = key.find('.');
  const std::string part = key.substr(0, dot), field = key.substr(dot + 1);
  AxisMap* a = part == "steer"      ? &m->steer
               : part == "throttle" ? &m->throttle
               : part == "brake"    ? &m->brake
                                    : nullptr;
  if (a == nullptr) return "unknown key '" + key + "'";
  if (field == "axis") {
    a->axis = value;
    return "";
  }
  const bool is_steer = part == "steer";
  if (is_steer && field == "max_rad") {
    if (!parse_double(value, &m->steer_max_rad) || !(m->steer_max_rad > 0.0) || m->steer_max_rad > 0.6) {
      return "steer.max_rad must be in (0, 0.6] rad (the plant's end stop)";
    }
    return "";
  }
  const bool is_from = is_steer ? field == "left" : field == "released";
  const bool is_to = is_steer ? field == "right" : field == "pressed";
  if (!is_from && !is_to && field != "deadzone") return "unknown key '" + key + "'";
  double v = 0.0;
  if (!parse_double(value, &v)) return "'" + key + "' needs a number (got '" + value + "')";
  if (is_from) {
    a->from = v;
  } else if (is_to) {
    a->to = v;
  } else {
    if (!(v >= 0.0 && v < 0.5)) return "'" + key + "' must be in [0, 0.5)";
    a->deadzone = v;
  }
  return "";
}

// One `key = value`: "" when taken, else what is wrong.
std::string set_key(const std::string& key, const std::string& value, Mapping* m, bool* have_api) {
  if (key == "name") {
    m->name = value;
  } else if (key == "api") {
    if (value != "controller" && value != "joystick") return "api must be controller or joystick";
    m->joystick_api = value == "joystick";
    *have_api = true;
  } else if (key == "device") {
    m->device = value;
  } else if (key.find('.') != std::string::npos) {
    return set_axis_key(key, value, m);
  } else if (key == "accel_max" || key == "brake_max") {
    double v = 0.0;
    if (!parse_double(value, &v) || !(v > 0.0) || v > 12.0) return "'" + key + "' must be in (0, 12] m/s^2";
    (key == "accel_max" ? m->accel_max : m->brake_max) = v;
  } else {
    return "unknown key '" + key + "'";
  }
  return "";
}

// What a complete mapping needs: "" when it has it, else what is missing.
std::string check_complete(Mapping* m, bool have_api) {
  if (!have_api) return "'api = controller|joystick' is missing";
  struct Need {
    AxisMap* a;
    const char* name;
  } needs[] = {{&m->steer, "steer"}, {&m->throttle, "throttle"}, {&m->brake, "brake"}};
  for (const Need& n : needs) {
    std::string why;
    if (n.a->axis.empty()) return std::string(n.name) + ".axis is missing";
    if (!resolve_axis(m->joystick_api, n.a, &why)) return std::string(n.name) + ".axis: " + why;
    if (n.a->from == n.a->to) {
      return std::string(n.name) + (n.a == &m->steer ? ".left and .right" : ".released and .pressed") +
             " must differ";
    }
  }
  if (m->steer_max_rad <= 0.0) return "steer.max_rad is missing";
  if (m->accel_max <= 0.0) return "accel_max is missing";
  if (m->brake_max <= 0.0) return "brake_max is missing";
  return "";
}

}  // namespace

bool parse_mapping(const std::string& text, const std::string& origin, Mapping* out, std::string* err) {
  Mapping m;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool have_api = false;
  const auto fail = [&](const std::string& what) {
    *err = origin + ":" + std::to_string(line_no) + ": " + what;
    return false;
  };
  while (std::getline(in, line)) {
    ++line_no;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    line = trim(line);
    if (line.empty()) continue;
    const size_t eq = line.find('=');
    if (eq == std::string::npos) return fail("expected 'key = value'");
    const std::string key = trim(line.substr(0, eq));
    const std::string value = trim(line.substr(eq + 1));
    if (value.empty()) return fail("'" + key + "' has no value");
    const std::string why = set_key(key, value, &m, &have_api);
    if (!why.empty()) return fail(why);
  }
  line_no = 0;
  const std::string missing = check_complete(&m, have_api);
  if (!missing.empty()) return fail(missing);
  *out = m;
  return true;
}

bool load_mapping(const std::string& path, Mapping* out, std::string* err) {
  std::ifstream in(path);
  if (!in) {
    *err = path + ": cannot open (" + std::strerror(errno) + ")";
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_mapping(ss.str(), path, out, err);
}

Mapping default_gamepad_mapping() {
  // Keep identical to host_sim/hmi/mappings/gamepad.map (tests/hmi checks it).
  static const char* kText =
      "name = standard gamepad\n"
      "api = controller\n"
      "steer.axis = leftx\n"
      "steer.left = -32768\n"
      "steer.right = 32767\n"
      "steer.deadzone = 0.08\n"
      "steer.max_rad = 0.1\n"
      "throttle.axis = righttrigger\n"
      "throttle.released = 0\n"
      "throttle.pressed = 32767\n"
      "throttle.deadzone = 0.03\n"
      "brake.axis = lefttrigger\n"
      "brake.released = 0\n"
      "brake.pressed = 32767\n"
      "brake.deadzone = 0.03\n"
      "accel_max = 2.5\n"
      "brake_max = 8\n";
  Mapping m;
  std::string err;
  parse_mapping(kText, "built-in gamepad mapping", &m, &err);
  return m;
}

MappedInput map_axes(const Mapping& m, double raw_steer, double raw_throttle, double raw_brake) {
  MappedInput r;
  r.steer = steering(m.steer, raw_steer);
  r.throttle = pedal(m.throttle, raw_throttle);
  r.brake = pedal(m.brake, raw_brake);
  return r;
}

DriveGains gains_of(const Mapping& m) {
  DriveGains g;
  g.steer_max_rad = m.steer_max_rad;
  g.accel_max = m.accel_max;
  g.brake_max = m.brake_max;
  return g;
}

MappedInput KeyboardInput::update(unsigned keys, double dt) {
  const bool left = (keys & kKeyLeft) != 0U, right = (keys & kKeyRight) != 0U;
  const double steer_target = left == right ? 0.0 : (left ? 1.0 : -1.0);
  // Towards a held direction at kSteerRate; back to the centre (or through it) faster.
  const bool centring = steer_target == 0.0 || steer_target * state_.steer < 0.0;
  state_.steer = ramp(state_.steer, steer_target, centring ? kCentreRate : kSteerRate, dt);
  const bool up = (keys & kKeyUp) != 0U, down = (keys & kKeyDown) != 0U;
  state_.throttle = ramp(state_.throttle, up ? 1.0 : 0.0, up ? kPedalRate : kReleaseRate, dt);
  state_.brake = ramp(state_.brake, down ? 1.0 : 0.0, down ? kPedalRate : kReleaseRate, dt);
  return state_;
}

void apply_gains(const DriveGains& g, InputRow* row) {
  row->delta_cmd = row->mapped.steer * g.steer_max_rad;
  row->ax_cmd = row->mapped.throttle * g.accel_max - row->mapped.brake * g.brake_max;
}

std::string input_row_csv(const InputRow& r) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%.2f,%s,%.17g,%.17g,%.17g,%u,%.17g,%.17g,%.17g,%.17g,%.17g", r.t,
                input_source_name(r.source), r.raw_steer, r.raw_throttle, r.raw_brake, r.keys, r.mapped.steer,
                r.mapped.throttle, r.mapped.brake, r.delta_cmd, r.ax_cmd);
  return buf;
}

bool write_inputs_csv(const std::string& path, const std::vector<InputRow>& rows, std::string* err) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    *err = path + ": cannot write (" + std::strerror(errno) + ")";
    return false;
  }
  std::fprintf(f, "%s\n", kInputsHeader);
  for (const InputRow& r : rows) std::fprintf(f, "%s\n", input_row_csv(r).c_str());
  if (std::fclose(f) != 0) {
    *err = path + ": cannot write (" + std::strerror(errno) + ")";
    return false;
  }
  return true;
}

namespace {

using Columns = std::map<std::string, size_t>;

// The header (comment lines may come before it): its columns by name; "" or what is wrong.
std::string read_header(std::istream& in, const std::string& path, int* line_no, Columns* col) {
  std::string line;
  bool have_header = false;
  while (std::getline(in, line)) {
    const std::string l = trim(line);
    if (!l.empty() && l[0] != '#') {
      have_header = true;
      break;
    }
    ++*line_no;
  }
  if (!have_header) return path + ": empty file";
  std::stringstream ss(trim(line));
  std::string name;
  size_t i = 0;
  while (std::getline(ss, name, ',')) (*col)[trim(name)] = i++;
  for (const char* r : {"t", "steer", "throttle", "brake"}) {
    if (!col->count(r)) {
      return path + ":" + std::to_string(*line_no) + ": missing column '" + r +
             "' (need t,steer,throttle,brake)";
    }
  }
  return "";
}

// One data row's cells into an InputRow; "" or what is wrong (without the file:line prefix).
std::string parse_row(const std::vector<std::string>& cells, const Columns& col, const DriveGains& g,
                      InputRow* r) {
  std::string bad;
  const auto num = [&](const char* name, double* out) {
    const auto it = col.find(name);
    if (it == col.end() || parse_double(cells[it->second], out)) return true;
    bad = std::string("column '") + name + "': not a number ('" + cells[it->second] + "')";
    return false;
  };
  r->source = InputSource::kScript;
  double keys = 0.0;
  if (!num("t", &r->t) || !num("steer", &r->mapped.steer) || !num("throttle", &r->mapped.throttle) ||
      !num("brake", &r->mapped.brake) || !num("raw_steer", &r->raw_steer) ||
      !num("raw_throttle", &r->raw_throttle) || !num("raw_brake", &r->raw_brake) || !num("keys", &keys)) {
    return bad;
  }
  if (r->mapped.steer < -1.0 || r->mapped.steer > 1.0 || r->mapped.throttle < 0.0 ||
      r->mapped.throttle > 1.0 || r->mapped.brake < 0.0 || r->mapped.brake > 1.0) {
    return "steer must be in [-1, 1], throttle and brake in [0, 1]";
  }
  r->keys = static_cast<unsigned>(keys);
  const auto source = col.find("source");
  if (source != col.end() && !parse_input_source(cells[source->second], &r->source)) {
    return "source must be keyboard, controller or script";
  }
  if (col.count("delta_cmd") && col.count("ax_cmd")) {
    if (!num("delta_cmd", &r->delta_cmd) || !num("ax_cmd", &r->ax_cmd)) return bad;
  } else {
    apply_gains(g, r);
  }
  return "";
}

}  // namespace

bool read_inputs_csv(const std::string& path, const DriveGains& g, std::vector<InputRow>* rows,
                     std::string* err) {
  std::ifstream in(path);
  if (!in) {
    *err = path + ": cannot open (" + std::strerror(errno) + ")";
    return false;
  }
  int line_no = 1;
  Columns col;
  *err = read_header(in, path, &line_no, &col);
  if (!err->empty()) return false;
  rows->clear();
  std::string line;
  std::vector<std::string> cells;
  double last_t = -1.0;
  while (std::getline(in, line)) {
    ++line_no;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    cells.clear();
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(trim(cell));
    if (cells.size() < col.size()) {
      *err = where + std::to_string(cells.size()) + " fields, expected " + std::to_string(col.size());
      return false;
    }
    InputRow r;
    const std::string why = parse_row(cells, col, g, &r);
    if (!why.empty()) {
      *err = where + why;
      return false;
    }
    if (r.t < last_t) {
      *err = where + "t goes backwards";
      return false;
    }
    last_t = r.t;
    rows->push_back(r);
  }
  if (rows->empty()) {
    *err = path + ": no rows";
    return false;
  }
  return true;
}

// ---- live inputs ----

LiveInput::LiveInput(const Mapping* mapping) : mapping_(mapping ? *mapping : default_gamepad_mapping()) {}

LiveInput::~LiveInput() {
  close();
}

void LiveInput::close() {
  if (controller_ != nullptr)
    SDL_GameControllerClose(controller_);
  else if (joystick_ != nullptr)
    SDL_JoystickClose(joystick_);
  controller_ = nullptr;
  joystick_ = nullptr;
  instance_ = -1;
}

bool LiveInput::try_open(int device_index) {
  if (controller_connected()) return false;
  const char* name = nullptr;
  if (mapping_.joystick_api) {
    name = SDL_JoystickNameForIndex(device_index);
  } else {
    if (!SDL_IsGameController(device_index)) return false;
    name = SDL_GameControllerNameForIndex(device_index);
  }
  const std::string n = name ? name : "unnamed device";
  if (!mapping_.device.empty() && n.find(mapping_.device) == std::string::npos) return false;
  if (mapping_.joystick_api) {
    joystick_ = SDL_JoystickOpen(device_index);
    if (joystick_ == nullptr) return false;
  } else {
    controller_ = SDL_GameControllerOpen(device_index);
    if (controller_ == nullptr) return false;
    joystick_ = SDL_GameControllerGetJoystick(controller_);
  }
  instance_ = SDL_JoystickInstanceID(joystick_);
  throttle_armed_ = brake_armed_ = false;
  device_name_ = n;
  message_ = "controller '" + n + "' (" + mapping_.name + ") drives";
  return true;
}

void LiveInput::open_first() {
  const int n = SDL_NumJoysticks();
  for (int i = 0; i < n && !controller_connected(); ++i) try_open(i);
  if (!controller_connected()) message_ = "keyboard drives (arrows)";
}

bool LiveInput::handle_event(const SDL_Event& e) {
  switch (e.type) {
    case SDL_KEYDOWN:
    case SDL_KEYUP: {
      unsigned bit = 0;
      switch (e.key.keysym.sym) {
        case SDLK_LEFT:
          bit = kKeyLeft;
          break;
        case SDLK_RIGHT:
          bit = kKeyRight;
          break;
        case SDLK_UP:
          bit = kKeyUp;
          break;
        case SDLK_DOWN:
          bit = kKeyDown;
          break;
        default:
          return false;
      }
      if (e.type == SDL_KEYDOWN)
        keys_ |= bit;
      else
        keys_ &= ~bit;
      return true;
    }
    case SDL_JOYDEVICEADDED:
      if (mapping_.joystick_api) try_open(e.jdevice.which);
      return true;
    case SDL_CONTROLLERDEVICEADDED:
      if (!mapping_.joystick_api) try_open(e.cdevice.which);
      return true;
    case SDL_JOYDEVICEREMOVED:
    case SDL_CONTROLLERDEVICEREMOVED: {
      const int32_t which = e.type == SDL_JOYDEVICEREMOVED ? e.jdevice.which : e.cdevice.which;
      if (controller_connected() && which == instance_) {
        close();
        ++removals_;
        keyboard_.reset();
        message_ = "controller '" + device_name_ + "' unplugged: keyboard (arrows) drives";
      }
      return true;
    }
    default:
      return false;
  }
}

InputRow LiveInput::sample(double t, double dt) {
  InputRow r;
  r.t = t;
  r.keys = keys_;
  // A device can vanish between events: a closed handle reads as detached, so fall back here too.
  if (joystick_ != nullptr && !SDL_JoystickGetAttached(joystick_)) {
    close();
    ++removals_;
    keyboard_.reset();
    message_ = "controller '" + device_name_ + "' lost: keyboard (arrows) drives";
  }
  if (controller_connected()) {
    const auto raw = [&](const AxisMap& a) -> double {
      if (controller_ != nullptr) {
        return SDL_GameControllerGetAxis(controller_, static_cast<SDL_GameControllerAxis>(a.index));
      }
      return SDL_JoystickGetAxis(joystick_, a.index);
    };
    r.source = InputSource::kController;
    r.raw_steer = raw(mapping_.steer);
    r.raw_throttle = raw(mapping_.throttle);
    r.raw_brake = raw(mapping_.brake);
    r.mapped = map_axes(mapping_, r.raw_steer, r.raw_throttle, r.raw_brake);
    const bool was_armed = throttle_armed_ && brake_armed_;
    throttle_armed_ = throttle_armed_ || r.mapped.throttle == 0.0;
    brake_armed_ = brake_armed_ || r.mapped.brake == 0.0;
    if (!throttle_armed_) r.mapped.throttle = 0.0;
    if (!brake_armed_) r.mapped.brake = 0.0;
    if (!(throttle_armed_ && brake_armed_)) {
      message_ = "controller '" + device_name_ + "': press and release " +
                 (throttle_armed_ ? "the brake"
                  : brake_armed_  ? "the throttle"
                                  : "both pedals") +
                 " once";
    } else if (!was_armed) {
      message_ = "controller '" + device_name_ + "' (" + mapping_.name + ") drives";
    }
    apply_gains(gains_of(mapping_), &r);
  } else {
    r.source = InputSource::kKeyboard;
    r.mapped = keyboard_.update(keys_, dt);
    apply_gains(kKeyboardGains, &r);
  }
  return r;
}

}  // namespace hlad::sim
