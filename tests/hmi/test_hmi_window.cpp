// The window (under Xvfb): a scripted drive's screenshot and `hlad-sim watch`'s screenshot of the
// recorded drive show the road (grass, surface, edges, dashed lane line), the three vehicles in
// their colours (host_sim/hmi/viewer.hpp kColour*) at the screen positions Viewer::to_screen gives for
// the recorded states, and the dashboard; a live keyboard drive through the real window (SDL key
// events pushed while it runs, q to end) is recorded and replays exactly.
#include <SDL2/SDL.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>

#include "host_sim/hmi/drive.hpp"
#include "host_sim/hmi/viewer.hpp"
#include "tests/cmocka_cxx.hpp"

using namespace hlad::sim;

namespace {
// Waits until the drive has recorded at least n rows of a kind (counted by its on_input hook), or
// 30 s of wall time have passed (a drive that never sees the input then fails its assertions).
void wait_for_rows(const std::atomic<int>& rows, int n) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (rows < n && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

const std::string kTmp = HLAD_TEST_TMP;

struct Image {
  SDL_Surface* s = nullptr;
  ~Image() {
    if (s) SDL_FreeSurface(s);
  }
  Rgb at(int x, int y) const {
    const uint8_t* p = static_cast<const uint8_t*>(s->pixels) + y * s->pitch + x * 4;
    uint32_t v = 0;
    std::memcpy(&v, p, 4);
    Rgb c;
    SDL_GetRGB(v, s->format, &c.r, &c.g, &c.b);
    return c;
  }
};

bool load(const std::string& path, Image* img) {
  SDL_Surface* raw = SDL_LoadBMP(path.c_str());
  if (!raw) return false;
  img->s = SDL_ConvertSurfaceFormat(raw, SDL_PIXELFORMAT_RGB888, 0);
  SDL_FreeSurface(raw);
  return img->s != nullptr;
}

bool near(Rgb a, Rgb b, int tol = 6) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

ViewFrame frame_of(const Sample& s) {
  ViewFrame f;
  const VehicleState* st[3] = {&s.host, &s.v2, &s.v3};
  for (int i = 0; i < 3; ++i) {
    f.vehicles[i].present = true;
    f.vehicles[i].x = st[i]->x;
    f.vehicles[i].y = st[i]->y;
    f.vehicles[i].yaw = st[i]->yaw;
  }
  return f;
}

// Checks a screenshot against the recorded sample: where Viewer::to_screen puts each vehicle, its
// colour fills most of its 4.5 m x 1.8 m footprint; the road's rows have their colours.
void check_screenshot(const std::string& bmp, const Sample& s, int follow, bool all_visible = true) {
  Image img;
  if (!load(bmp, &img)) fail_msg("%s: cannot load (%s)", bmp.c_str(), SDL_GetError());
  assert_int_equal(img.s->w, Viewer::kWidth);
  assert_int_equal(img.s->h, Viewer::kHeight);
  Viewer v;  // only for the projection of the frame the screenshot shows
  std::string err;
  if (!v.open("projection", &err)) fail_msg("%s", err.c_str());
  const ViewFrame f = frame_of(s);
  v.draw(f, follow);
  for (int i = 0; i < 3; ++i) {
    int px = 0, py = 0;
    v.to_screen(f.vehicles[i].x, f.vehicles[i].y, &px, &py);
    std::printf("%s: V%d at screen (%d, %d): ", bmp.c_str(), i + 1, px, py);
    if (px < 40 || px >= Viewer::kWidth - 40 || py < 10 || py >= 240) {
      if (all_visible || i == follow) fail_msg("V%d is off screen", i + 1);
      std::printf("off screen (expected: the view follows V%d)\n", follow + 1);
      continue;
    }
    const Rgb c = img.at(px, py);
    std::printf("centre (%d, %d, %d)", c.r, c.g, c.b);
    assert_true(near(c, kColourVehicle[i]));
    // Its footprint (yaw is small here): count its colour in the axis-aligned box of the car.
    const int hl = static_cast<int>(2.25 * Viewer::kPixelsPerMetre),
              hw = static_cast<int>(0.9 * Viewer::kPixelsPerMetre);
    int n = 0, total = 0;
    for (int y = py - hw + 2; y <= py + hw - 2; ++y) {
      for (int x = px - hl + 2; x <= px + hl - 2; ++x, ++total)
        n += near(img.at(x, y), kColourVehicle[i]) ? 1 : 0;
    }
    std::printf(", %d of %d footprint pixels in its colour\n", n, total);
    assert_true(n * 10 >= total * 8);
  }
  // The road: grass beyond the edges, the surface in both lanes, solid edges, a dashed lane line.
  int x0 = 0, y_left = 0, y_right = 0, y_line = 0, y_rl = 0, y_ll = 0, y_grass_l = 0, y_grass_r = 0;
  v.to_screen(0, hlad::params::kRoad.left_road_edge, &x0, &y_left);
  v.to_screen(0, hlad::params::kRoad.right_road_edge, &x0, &y_right);
  v.to_screen(0, hlad::params::kRoad.lane_line, &x0, &y_line);
  v.to_screen(0, hlad::params::kRoad.right_lane_centre - 1.5, &x0, &y_rl);  // clear of the cars' centres
  v.to_screen(0, hlad::params::kRoad.left_lane_centre + 1.5, &x0, &y_ll);
  v.to_screen(0, hlad::params::kRoad.left_road_edge + 2.0, &x0, &y_grass_l);
  v.to_screen(0, hlad::params::kRoad.right_road_edge - 2.0, &x0, &y_grass_r);
  int grass = 0, road = 0, edge = 0, line = 0;
  for (int x = 0; x < Viewer::kWidth; ++x) {
    grass += near(img.at(x, y_grass_l), kColourGrass) + near(img.at(x, y_grass_r), kColourGrass);
    road += near(img.at(x, y_rl), kColourRoad) + near(img.at(x, y_ll), kColourRoad);
    edge += near(img.at(x, y_left + 1), kColourLine) + near(img.at(x, y_right - 2), kColourLine);
    line += near(img.at(x, y_line), kColourLine);
  }
  std::printf(
      "road rows: grass %d/2560, surface %d/2560, edges %d/2560, lane line %d/1280 (3 m dash per 9 m)\n",
      grass, road, edge, line);
  assert_int_equal(grass, 2 * Viewer::kWidth);
  assert_true(road >= 2 * Viewer::kWidth - 200);  // a car's edge may cross a row
  assert_int_equal(edge, 2 * Viewer::kWidth);
  assert_true(line >= 300 && line <= 560);  // 1/3 of the width, give or take a dash
  // The dashboard: dark background with text.
  int dark = 0, text = 0;
  for (int y = 255; y < 340; ++y) {
    for (int x = 0; x < 700; ++x) {
      const Rgb c = img.at(x, y);
      dark += near(c, Rgb{20, 20, 24}, 2);
      text += c.r > 200 && c.g > 200 && c.b > 200;
    }
  }
  std::printf("dashboard: %d dark, %d text pixels\n", dark, text);
  assert_true(dark > 30000 && text > 500);
}

DriveOptions scripted(const std::string& out) {
  const std::string script = kTmp + "/window_v2.csv";
  std::ofstream(script) << "t,steer,throttle,brake\n0,0,0.5,0\n2,0.1,0.2,0\n";
  DriveOptions o;
  o.id.set = ScenarioSet::kInteraction;
  o.id.case_no = 1;
  o.id.model = "HLM-A";
  o.driven = kDrivenNeighbour;
  o.duration_s = 4.0;
  o.out_dir = out;
  o.inputs_path = script;
  o.window = true;
  o.realtime = false;
  o.screenshot = out + "/drive.bmp";
  o.screenshot_at = 3.0;
  return o;
}

void test_drive_screenshot_shows_road_and_three_vehicles(void** /*state*/) {
  const DriveOptions o = scripted(kTmp + "/win_drive");
  make_dirs(o.out_dir);
  const DriveResult r = run_drive(o);
  if (!r.error.empty()) fail_msg("%s", r.error.c_str());
  std::string err;
  assert_true(write_drive_files(o, r, &err));
  check_screenshot(o.screenshot, r.run.samples[300], 1);  // the drive follows V2
  // The window does not change the drive: the same script without it gives the same files.
  DriveOptions h = o;
  h.window = false;
  h.screenshot.clear();
  h.out_dir = kTmp + "/win_drive_headless";
  const DriveResult r2 = run_drive(h);
  assert_true(write_drive_files(h, r2, &err));
  for (const char* f : {"trajectory.csv", "can.log", "inputs.csv"}) {
    const std::string d = compare_files(o.out_dir + "/" + f, h.out_dir + "/" + f);
    if (!d.empty()) fail_msg("%s", d.c_str());
  }
}

void test_watch_plays_a_recorded_drive(void** /*state*/) {
  const DriveOptions o = scripted(kTmp + "/win_watch");
  DriveOptions h = o;
  h.window = false;
  h.screenshot.clear();
  make_dirs(h.out_dir);
  const DriveResult r = run_drive(h);
  std::string err;
  assert_true(write_drive_files(h, r, &err));
  const std::string bmp = kTmp + "/win_watch/watch.bmp";
  const std::string cmd =
      std::string(HLAD_SIM_BIN) + " watch " + h.out_dir + " --follow V2 --screenshot " + bmp + " --at 3";
  assert_int_equal(std::system(cmd.c_str()), 0);
  check_screenshot(bmp, r.run.samples[300], 1);
  const std::string cmd1 =
      std::string(HLAD_SIM_BIN) + " watch " + h.out_dir + " --screenshot " + bmp + " --at 3";
  assert_int_equal(std::system(cmd1.c_str()), 0);
  check_screenshot(bmp, r.run.samples[300], 0, false);  // following the host: V2 is behind
}

void test_live_keyboard_drive_in_the_window_is_recorded_and_replays(void** /*state*/) {
  const std::string out = kTmp + "/win_live";
  const std::string map = kTmp + "/no_device.map";
  // A mapping no device matches, so the keyboard drives even on a machine with a gamepad.
  std::ofstream(map)
      << "api = controller\ndevice = no-such-device-hlad-test\nsteer.axis = leftx\nsteer.left = -32768\n"
         "steer.right = 32767\nsteer.max_rad = 0.1\nthrottle.axis = righttrigger\nthrottle.released = 0\n"
         "throttle.pressed = 32767\nbrake.axis = lefttrigger\nbrake.released = 0\nbrake.pressed = 32767\n"
         "accel_max = 2.5\nbrake_max = 8\n";
  DriveOptions o;
  o.id.set = ScenarioSet::kInteraction;
  o.id.case_no = 3;
  o.id.model = "HLM-B";
  o.driven = kDrivenNeighbour;
  o.out_dir = out;
  o.mapping_path = map;
  make_dirs(out);
  std::atomic<int> left_rows{0};  // rows the drive recorded with the left arrow held
  o.on_input = [&left_rows](const InputRow& row) { left_rows += (row.keys & kKeyLeft) != 0U; };
  std::thread person([&left_rows] {
    while (!SDL_WasInit(SDL_INIT_VIDEO)) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const auto key = [](SDL_Keycode k, bool down) {
      SDL_Event e{};
      e.type = down ? SDL_KEYDOWN : SDL_KEYUP;
      e.key.keysym.sym = k;
      SDL_PushEvent(&e);
    };
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    key(SDLK_LEFT, true);
    key(SDLK_UP, true);
    wait_for_rows(left_rows, 10);  // the drive has seen the keys, however loaded the machine
    key(SDLK_SPACE, true);         // pause, then resume: wall time that the drive does not see
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    key(SDLK_SPACE, true);
    wait_for_rows(left_rows, 20);
    key(SDLK_LEFT, false);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    key(SDLK_q, true);  // the person ends the drive
  });
  const auto t0 = std::chrono::steady_clock::now();
  const DriveResult r = run_drive(o);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  person.join();
  if (!r.error.empty()) fail_msg("%s", r.error.c_str());
  std::printf("live drive: %zu steps (%.2f s simulated) in %.2f s wall\n", r.inputs.size(),
              r.run.samples.back().t, wall);
  assert_true(r.stopped_early);
  int left_held = 0, steered = 0;
  for (const InputRow& row : r.inputs) {
    assert_int_equal(static_cast<int>(row.source), static_cast<int>(InputSource::kKeyboard));
    left_held += (row.keys & kKeyLeft) != 0U;
    steered += row.mapped.steer > 0.0 && row.delta_cmd > 0.0;
  }
  std::printf("steps with the left arrow held: %d, steering left: %d\n", left_held, steered);
  assert_true(left_held > 0 && steered >= left_held);
  assert_true(r.inputs.back().mapped.throttle > 0.0);  // up still held at q
  std::string err;
  assert_true(write_drive_files(o, r, &err));
  DriveOptions p;
  assert_true(read_drive_json(out + "/drive.json", &p, &err));
  p.inputs_path = out + "/inputs.csv";
  p.exact_inputs = true;
  p.window = false;
  p.realtime = false;
  p.out_dir = out + "/replay";
  const DriveResult rr = run_drive(p);
  assert_true(write_drive_files(p, rr, &err));
  for (const char* f : {"trajectory.csv", "can.log", "metrics.json", "inputs.csv"}) {
    const std::string d = compare_files(out + "/" + f, p.out_dir + "/" + f);
    if (!d.empty()) fail_msg("%s", d.c_str());
  }
}

// A gamepad plugged in during a live drive drives; unplugged mid-drive, the keyboard takes over
// with the notice; the recording replays exactly.
void test_gamepad_unplugged_mid_drive_hands_over_to_the_keyboard(void** /*state*/) {
  const std::string out = kTmp + "/win_unplug";
  const std::string map = kTmp + "/virtual_pad.map";
  std::ofstream(map)
      << "api = controller\ndevice = hlad virtual pad\nsteer.axis = leftx\nsteer.left = -32768\n"
         "steer.right = 32767\nsteer.max_rad = 0.1\nthrottle.axis = righttrigger\n"
         "throttle.released = 0\nthrottle.pressed = 32767\nbrake.axis = lefttrigger\n"
         "brake.released = 0\nbrake.pressed = 32767\naccel_max = 2.5\nbrake_max = 8\n";
  DriveOptions o;
  o.id.set = ScenarioSet::kInteraction;
  o.id.case_no = 2;
  o.id.model = "HLM-A";
  o.driven = kDrivenNeighbour;
  o.out_dir = out;
  o.mapping_path = map;
  make_dirs(out);
  std::atomic<bool> attached{false};
  std::atomic<int> pad_rows{0};   // rows the drive recorded from the controller
  std::atomic<int> full_rows{0};  // of those, at full throttle
  o.on_input = [&pad_rows, &full_rows](const InputRow& row) {
    pad_rows += row.source == InputSource::kController;
    full_rows += row.source == InputSource::kController && row.mapped.throttle == 1.0;
  };
  std::thread person([&attached, &pad_rows, &full_rows] {
    while (!SDL_WasInit(SDL_INIT_GAMECONTROLLER)) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    SDL_VirtualJoystickDesc d{};
    d.version = SDL_VIRTUAL_JOYSTICK_DESC_VERSION;
    d.type = SDL_JOYSTICK_TYPE_GAMECONTROLLER;
    d.naxes = SDL_CONTROLLER_AXIS_MAX;
    d.nbuttons = SDL_CONTROLLER_BUTTON_MAX;
    d.name = "hlad virtual pad";
    const int dev = SDL_JoystickAttachVirtualEx(&d);
    if (dev < 0) return;
    SDL_Joystick* j = SDL_JoystickOpen(dev);
    if (j == nullptr) return;
    attached = true;
    SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_TRIGGERRIGHT, -32768);  // pedals released
    SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_TRIGGERLEFT, -32768);
    wait_for_rows(pad_rows, 10);  // the drive has seen the released pedals (they arm the controller)
    SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_TRIGGERRIGHT, 32767);  // full throttle
    SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_LEFTX, -16384);        // half left
    wait_for_rows(full_rows, 20);  // held until the drive has used it, however loaded the machine
    SDL_JoystickClose(j);
    SDL_JoystickDetachVirtual(dev);  // unplugged mid-drive
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    SDL_Event e{};
    e.type = SDL_KEYDOWN;
    e.key.keysym.sym = SDLK_DOWN;
    SDL_PushEvent(&e);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    e.key.keysym.sym = SDLK_q;
    SDL_PushEvent(&e);
  });
  const DriveResult r = run_drive(o);
  person.join();
  if (!r.error.empty()) fail_msg("%s", r.error.c_str());
  assert_true(attached);
  int ctrl = 0, kb_after = 0, braking = 0, full = 0;
  size_t last_ctrl = 0;
  for (size_t k = 0; k < r.inputs.size(); ++k) {
    const InputRow& row = r.inputs[k];
    if (row.source == InputSource::kController) {
      ++ctrl;
      last_ctrl = k;
      full += row.mapped.throttle == 1.0 && row.mapped.steer > 0.4;
    }
  }
  for (size_t k = last_ctrl + 1; k < r.inputs.size(); ++k) {
    kb_after += r.inputs[k].source == InputSource::kKeyboard;
    braking += (r.inputs[k].keys & kKeyDown) != 0U && r.inputs[k].mapped.brake > 0.0;
  }
  std::printf(
      "unplug drive: %zu steps, %d by the controller (%d at full throttle, half left), then %d by the "
      "keyboard "
      "(%d braking); notice: %s\n",
      r.inputs.size(), ctrl, full, kb_after, braking, r.message.c_str());
  assert_true(ctrl > 0 && full > 0);
  assert_int_equal(kb_after, static_cast<int>(r.inputs.size() - last_ctrl - 1));
  assert_true(kb_after > 0 && braking > 0);
  assert_int_equal(r.controller_removals, 1);
  assert_non_null(std::strstr(r.message.c_str(), "unplugged: keyboard (arrows) drives"));
  std::string err;
  assert_true(write_drive_files(o, r, &err));
  DriveOptions p;
  assert_true(read_drive_json(out + "/drive.json", &p, &err));
  p.inputs_path = out + "/inputs.csv";
  p.exact_inputs = true;
  p.window = false;
  p.realtime = false;
  p.out_dir = out + "/replay";
  const DriveResult rr = run_drive(p);
  assert_true(write_drive_files(p, rr, &err));
  for (const char* f : {"trajectory.csv", "can.log", "metrics.json", "inputs.csv"}) {
    const std::string d = compare_files(out + "/" + f, p.out_dir + "/" + f);
    if (!d.empty()) fail_msg("%s", d.c_str());
  }
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_drive_screenshot_shows_road_and_three_vehicles),
      cmocka_unit_test(test_watch_plays_a_recorded_drive),
      cmocka_unit_test(test_live_keyboard_drive_in_the_window_is_recorded_and_replays),
      cmocka_unit_test(test_gamepad_unplugged_mid_drive_hands_over_to_the_keyboard),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
