// The person's inputs (host_sim/hmi/inputs.hpp): mapping files, axis mapping by hand-worked numbers,
// the keyboard's ramps, the keyboard fallback through real SDL events (SDL_PushEvent), a virtual
// game controller and a virtual G29 (SDL's virtual joysticks) driving and then unplugged (the
// device-removed events SDL sends, and a synthetic one) without a crash. No display needed.
#include <SDL2/SDL.h>

#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "host_sim/hmi/inputs.hpp"
#include "tests/cmocka_cxx.hpp"

using namespace hlad::sim;

namespace {

const std::string kMappings = std::string(HLAD_SOURCE_DIR) + "/host_sim/hmi/mappings/";

void pump(LiveInput* li) {
  SDL_Event e;
  while (SDL_PollEvent(&e)) li->handle_event(e);
}

void push_key(SDL_Keycode key, bool down) {
  SDL_Event e{};
  e.type = down ? SDL_KEYDOWN : SDL_KEYUP;
  e.key.state = down ? SDL_PRESSED : SDL_RELEASED;
  e.key.keysym.sym = key;
  assert_int_equal(SDL_PushEvent(&e), 1);
}

int setup_sdl(void** /*state*/) {
  if (SDL_Init(SDL_INIT_EVENTS | SDL_INIT_JOYSTICK | SDL_INIT_GAMECONTROLLER) != 0) {
    std::printf("SDL_Init: %s\n", SDL_GetError());
    return -1;
  }
  return 0;
}

int teardown_sdl(void** /*state*/) {
  SDL_Quit();
  return 0;
}

// A virtual device: a game controller (SDL maps it by its axis order) or a joystick named `name`.
int attach_virtual(bool controller, const char* name, int axes) {
  SDL_VirtualJoystickDesc d{};
  d.version = SDL_VIRTUAL_JOYSTICK_DESC_VERSION;
  d.type = controller ? SDL_JOYSTICK_TYPE_GAMECONTROLLER : SDL_JOYSTICK_TYPE_WHEEL;
  d.naxes = static_cast<Uint16>(axes);
  d.nbuttons = controller ? SDL_CONTROLLER_BUTTON_MAX : 8;
  d.name = name;
  return SDL_JoystickAttachVirtualEx(&d);
}

void test_shipped_mappings_parse_and_gamepad_map_is_the_builtin_default(void** /*state*/) {
  Mapping pad, g29;
  std::string err;
  assert_true(load_mapping(kMappings + "gamepad.map", &pad, &err));
  assert_true(load_mapping(kMappings + "g29.map", &g29, &err));
  const Mapping d = default_gamepad_mapping();
  assert_false(pad.joystick_api);
  assert_string_equal(pad.name.c_str(), d.name.c_str());
  const AxisMap* a[3] = {&pad.steer, &pad.throttle, &pad.brake};
  const AxisMap* b[3] = {&d.steer, &d.throttle, &d.brake};
  for (int i = 0; i < 3; ++i) {
    assert_string_equal(a[i]->axis.c_str(), b[i]->axis.c_str());
    assert_int_equal(a[i]->index, b[i]->index);
    assert_true(a[i]->from == b[i]->from && a[i]->to == b[i]->to && a[i]->deadzone == b[i]->deadzone);
  }
  assert_true(pad.steer_max_rad == d.steer_max_rad && pad.accel_max == d.accel_max &&
              pad.brake_max == d.brake_max);
  assert_int_equal(pad.steer.index, SDL_CONTROLLER_AXIS_LEFTX);
  assert_int_equal(pad.throttle.index, SDL_CONTROLLER_AXIS_TRIGGERRIGHT);
  assert_int_equal(pad.brake.index, SDL_CONTROLLER_AXIS_TRIGGERLEFT);
  // G29 on Linux: wheel ABS_X (0), throttle ABS_Z (2), brake ABS_RZ (3).
  assert_true(g29.joystick_api);
  assert_string_equal(g29.device.c_str(), "G29");
  assert_int_equal(g29.steer.index, 0);
  assert_int_equal(g29.throttle.index, 2);
  assert_int_equal(g29.brake.index, 3);
  HLAD_ASSERT_NEAR(g29.steer_max_rad, 0.49, 0.0);
}

void test_mapping_errors_name_the_file_and_line(void** /*state*/) {
  Mapping m;
  std::string err;
  assert_false(parse_mapping("api = controller\nsteer.axs = leftx\n", "m.map", &m, &err));
  assert_string_equal(err.c_str(), "m.map:2: unknown key 'steer.axs'");
  assert_false(parse_mapping("api = wheel\n", "m.map", &m, &err));
  assert_string_equal(err.c_str(), "m.map:1: api must be controller or joystick");
  assert_false(parse_mapping("# nothing\nname = x\n", "m.map", &m, &err));
  assert_string_equal(err.c_str(), "m.map:0: 'api = controller|joystick' is missing");
  const std::string base =
      "api = controller\nsteer.axis = leftx\nsteer.left = -32768\nsteer.right = 32767\nsteer.max_rad = 0.1\n"
      "throttle.axis = righttrigger\nthrottle.released = 0\nthrottle.pressed = 32767\n"
      "brake.released = 0\nbrake.pressed = 32767\naccel_max = 2\nbrake_max = 8\n";
  assert_false(parse_mapping(base + "brake.axis = trigger\n", "m.map", &m, &err));
  assert_non_null(std::strstr(err.c_str(), "brake.axis: 'trigger' is no game-controller axis"));
  assert_false(parse_mapping(base, "m.map", &m, &err));
  assert_string_equal(err.c_str(), "m.map:0: brake.axis is missing");
  assert_false(parse_mapping(base + "brake.axis = lefttrigger\nsteer.deadzone = 0.7\n", "m.map", &m, &err));
  assert_string_equal(err.c_str(), "m.map:14: 'steer.deadzone' must be in [0, 0.5)");
  assert_true(parse_mapping(base + "brake.axis = lefttrigger\n", "m.map", &m, &err));
}

// Hand-worked: steering u = (raw - left)/(right - left), s = 1 - 2u; pedal p = (raw - rel)/(pr - rel),
// dead zone dz: (p - dz)/(1 - dz).
void test_g29_axes_map_by_hand_worked_numbers(void** /*state*/) {
  Mapping g;
  std::string err;
  assert_true(load_mapping(kMappings + "g29.map", &g, &err));
  MappedInput m = map_axes(g, -32768, 32767, 32767);  // full left, pedals up
  HLAD_ASSERT_NEAR(m.steer, 1.0, 0.0);
  HLAD_ASSERT_NEAR(m.throttle, 0.0, 0.0);
  HLAD_ASSERT_NEAR(m.brake, 0.0, 0.0);
  m = map_axes(g, 32767, -32768, -32768);  // full right, pedals down
  HLAD_ASSERT_NEAR(m.steer, -1.0, 0.0);
  HLAD_ASSERT_NEAR(m.throttle, 1.0, 0.0);
  HLAD_ASSERT_NEAR(m.brake, 1.0, 0.0);
  // raw 16384: u = 49152/65535 = 0.750011, s = -0.500023; pedal raw 0: p = 32767/65535 = 0.4999924,
  // (p - 0.02)/0.98 = 0.4897882.
  m = map_axes(g, 16384, 0, 0);
  HLAD_ASSERT_NEAR(m.steer, -0.500023, 1e-6);
  HLAD_ASSERT_NEAR(m.throttle, 0.4897882, 1e-6);
  HLAD_ASSERT_NEAR(m.brake, 0.4897882, 1e-6);
  // Pedal noise at rest (1 % of the travel) is inside the 2 % dead zone.
  m = map_axes(g, 0, 32767 - 655, 32767 - 655);
  HLAD_ASSERT_NEAR(m.throttle, 0.0, 0.0);
  // Gamepad stick dead zone 0.08: raw 2000 -> |s| = 0.0610 < 0.08 -> 0.
  const Mapping pad = default_gamepad_mapping();
  HLAD_ASSERT_NEAR(map_axes(pad, 2000, 0, 0).steer, 0.0, 0.0);
  // raw -16384 (half left): s = 1 - 2 * 16384/65535 = 0.4999924, (0.4999924 - 0.08)/0.92 = 0.4565135.
  HLAD_ASSERT_NEAR(map_axes(pad, -16384, 0, 0).steer, 0.4565135, 1e-6);
  InputRow r;
  r.mapped = map_axes(g, 32767, -32768, 32767);
  apply_gains(gains_of(g), &r);
  HLAD_ASSERT_NEAR(r.delta_cmd, -0.49, 1e-12);
  HLAD_ASSERT_NEAR(r.ax_cmd, 3.0, 1e-12);
}

// Rates: steer 2/s towards a held key, 4/s back to the centre; pedals 4/s down, 8/s up.
void test_keyboard_ramps_hand_worked(void** /*state*/) {
  KeyboardInput k;
  MappedInput m;
  for (int i = 0; i < 25; ++i) m = k.update(kKeyLeft, 0.01);
  HLAD_ASSERT_NEAR(m.steer, 0.5, 1e-12);
  for (int i = 0; i < 10; ++i) m = k.update(0, 0.01);
  HLAD_ASSERT_NEAR(m.steer, 0.1, 1e-12);
  for (int i = 0; i < 5; ++i) m = k.update(0, 0.01);
  HLAD_ASSERT_NEAR(m.steer, 0.0, 0.0);
  for (int i = 0; i < 100; ++i) m = k.update(kKeyRight, 0.01);
  HLAD_ASSERT_NEAR(m.steer, -1.0, 0.0);                                   // saturates at full lock
  for (int i = 0; i < 10; ++i) m = k.update(kKeyLeft | kKeyRight, 0.01);  // both: centre
  HLAD_ASSERT_NEAR(m.steer, -0.6, 1e-12);
  for (int i = 0; i < 10; ++i) m = k.update(kKeyUp, 0.01);
  HLAD_ASSERT_NEAR(m.throttle, 0.4, 1e-12);
  for (int i = 0; i < 5; ++i) m = k.update(kKeyDown, 0.01);
  HLAD_ASSERT_NEAR(m.throttle, 0.0, 1e-12);
  HLAD_ASSERT_NEAR(m.brake, 0.2, 1e-12);
  InputRow r;
  r.mapped = m;
  apply_gains(kKeyboardGains, &r);
  HLAD_ASSERT_NEAR(r.ax_cmd, -0.2 * 8.0, 1e-12);
}

void test_keyboard_fallback_from_sdl_key_events(void** /*state*/) {
  LiveInput li(nullptr);
  li.open_first();
  assert_false(li.controller_connected());
  assert_non_null(std::strstr(li.message().c_str(), "keyboard"));
  push_key(SDLK_LEFT, true);
  push_key(SDLK_UP, true);
  push_key(SDLK_a, true);  // not an input key
  pump(&li);
  assert_int_equal(li.keys(), kKeyLeft | kKeyUp);
  InputRow r;
  for (int i = 0; i < 10; ++i) r = li.sample(i * 0.01, 0.01);
  assert_int_equal(static_cast<int>(r.source), static_cast<int>(InputSource::kKeyboard));
  assert_int_equal(r.keys, kKeyLeft | kKeyUp);
  HLAD_ASSERT_NEAR(r.mapped.steer, 0.2, 1e-12);
  HLAD_ASSERT_NEAR(r.mapped.throttle, 0.4, 1e-12);
  HLAD_ASSERT_NEAR(r.delta_cmd, 0.2 * kKeyboardGains.steer_max_rad, 1e-12);
  HLAD_ASSERT_NEAR(r.ax_cmd, 0.4 * kKeyboardGains.accel_max, 1e-12);
  push_key(SDLK_LEFT, false);
  push_key(SDLK_UP, false);
  push_key(SDLK_DOWN, true);
  pump(&li);
  assert_int_equal(li.keys(), kKeyDown);
  r = li.sample(0.1, 0.01);
  HLAD_ASSERT_NEAR(r.mapped.steer, 0.16, 1e-12);
  HLAD_ASSERT_NEAR(r.mapped.brake, 0.04, 1e-12);
  push_key(SDLK_DOWN, false);
  pump(&li);
}

void test_virtual_gamepad_drives_then_unplugged_keyboard_takes_over(void** /*state*/) {
  LiveInput li(nullptr);  // the built-in gamepad mapping
  li.open_first();
  assert_false(li.controller_connected());
  const int dev = attach_virtual(true, "hlad virtual pad", SDL_CONTROLLER_AXIS_MAX);
  assert_true(dev >= 0);
  assert_true(SDL_IsGameController(dev));
  SDL_Joystick* j = SDL_JoystickOpen(dev);  // the test's handle to move the virtual axes
  assert_non_null(j);
  pump(&li);  // SDL_CONTROLLERDEVICEADDED opens it
  assert_true(li.controller_connected());
  assert_non_null(std::strstr(li.message().c_str(), "hlad virtual pad"));
  // Both triggers released first (raw -32768 reads 0): the pedals count once seen released.
  SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_TRIGGERRIGHT, -32768);
  SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_TRIGGERLEFT, -32768);
  pump(&li);
  li.sample(0.0, 0.01);
  // Stick full left, right trigger fully pressed, left trigger released.
  SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_LEFTX, -32768);
  SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_TRIGGERRIGHT, 32767);
  SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_TRIGGERLEFT, -32768);
  pump(&li);
  push_key(SDLK_RIGHT, true);  // the controller drives while it is connected
  pump(&li);
  InputRow r = li.sample(0.0, 0.01);
  assert_int_equal(static_cast<int>(r.source), static_cast<int>(InputSource::kController));
  HLAD_ASSERT_NEAR(r.raw_steer, -32768, 0.0);
  HLAD_ASSERT_NEAR(r.mapped.steer, 1.0, 0.0);
  HLAD_ASSERT_NEAR(r.mapped.throttle, 1.0, 0.0);
  HLAD_ASSERT_NEAR(r.mapped.brake, 0.0, 0.0);
  HLAD_ASSERT_NEAR(r.delta_cmd, 0.1, 1e-12);
  HLAD_ASSERT_NEAR(r.ax_cmd, 2.5, 1e-12);
  // Unplugged: SDL sends SDL_CONTROLLERDEVICEREMOVED and SDL_JOYDEVICEREMOVED.
  SDL_JoystickClose(j);
  assert_int_equal(SDL_JoystickDetachVirtual(dev), 0);
  pump(&li);
  assert_false(li.controller_connected());
  assert_int_equal(li.removals(), 1);
  std::printf("notice after unplug: %s\n", li.message().c_str());
  assert_non_null(std::strstr(li.message().c_str(), "unplugged: keyboard (arrows) drives"));
  r = li.sample(0.01, 0.01);
  assert_int_equal(static_cast<int>(r.source), static_cast<int>(InputSource::kKeyboard));
  HLAD_ASSERT_NEAR(r.mapped.steer, -0.02, 1e-12);  // the held right arrow, ramping from 0
  push_key(SDLK_RIGHT, false);
  pump(&li);
  // Plugged in again: it takes over again (pedals re-armed: released first).
  const int again = attach_virtual(true, "hlad virtual pad", SDL_CONTROLLER_AXIS_MAX);
  assert_true(again >= 0);
  SDL_Joystick* j2 = SDL_JoystickOpen(again);
  assert_non_null(j2);
  SDL_JoystickSetVirtualAxis(j2, SDL_CONTROLLER_AXIS_TRIGGERRIGHT, -32768);
  SDL_JoystickSetVirtualAxis(j2, SDL_CONTROLLER_AXIS_TRIGGERLEFT, -32768);
  SDL_JoystickSetVirtualAxis(j2, SDL_CONTROLLER_AXIS_LEFTX, 32767);
  pump(&li);
  assert_true(li.controller_connected());
  r = li.sample(0.02, 0.01);
  assert_int_equal(static_cast<int>(r.source), static_cast<int>(InputSource::kController));
  HLAD_ASSERT_NEAR(r.mapped.steer, -1.0, 0.0);
  SDL_JoystickClose(j2);
  SDL_JoystickDetachVirtual(again);
  pump(&li);
  assert_int_equal(li.removals(), 2);
}

void test_virtual_g29_through_the_joystick_api_and_a_synthetic_removal(void** /*state*/) {
  Mapping g;
  std::string err;
  assert_true(load_mapping(kMappings + "g29.map", &g, &err));
  const int other = attach_virtual(false, "Some Other Wheel", 4);  // not a G29: not opened
  const int dev = attach_virtual(false, "Logitech G29 Driving Force Racing Wheel (virtual)", 4);
  assert_true(other >= 0 && dev >= 0);
  SDL_Joystick* j = SDL_JoystickOpen(dev);
  assert_non_null(j);
  SDL_JoystickSetVirtualAxis(j, 0, 16384);  // a quarter turn of the range to the right
  SDL_JoystickSetVirtualAxis(j, 2, 0);      // throttle reads half down before it ever moved
  SDL_JoystickSetVirtualAxis(j, 3, 32767);  // brake up
  LiveInput li(&g);
  li.open_first();
  pump(&li);
  assert_true(li.controller_connected());
  assert_non_null(std::strstr(li.device_name().c_str(), "G29"));
  // Not yet seen released: the throttle counts as 0 and the notice asks for a press and release.
  InputRow r = li.sample(0.0, 0.01);
  HLAD_ASSERT_NEAR(r.raw_throttle, 0.0, 0.0);
  HLAD_ASSERT_NEAR(r.mapped.throttle, 0.0, 0.0);
  std::printf("notice before the throttle moved: %s\n", li.message().c_str());
  assert_non_null(std::strstr(li.message().c_str(), "press and release the throttle once"));
  SDL_JoystickSetVirtualAxis(j, 2, 32767);  // released once
  pump(&li);
  r = li.sample(0.0, 0.01);
  assert_non_null(std::strstr(li.message().c_str(), "drives"));
  SDL_JoystickSetVirtualAxis(j, 2, 0);  // now half down counts
  pump(&li);
  r = li.sample(0.0, 0.01);
  assert_int_equal(static_cast<int>(r.source), static_cast<int>(InputSource::kController));
  HLAD_ASSERT_NEAR(r.mapped.steer, -0.500023, 1e-6);
  HLAD_ASSERT_NEAR(r.mapped.throttle, 0.4897882, 1e-6);
  HLAD_ASSERT_NEAR(r.mapped.brake, 0.0, 0.0);
  HLAD_ASSERT_NEAR(r.delta_cmd, -0.500023 * 0.49, 1e-6);
  // A device-removed event for another instance changes nothing; ours falls back to the keyboard.
  SDL_Event e{};
  e.type = SDL_JOYDEVICEREMOVED;
  e.jdevice.which = SDL_JoystickInstanceID(j) + 1000;
  assert_int_equal(SDL_PushEvent(&e), 1);
  pump(&li);
  assert_true(li.controller_connected());
  e.jdevice.which = SDL_JoystickInstanceID(j);
  assert_int_equal(SDL_PushEvent(&e), 1);
  assert_int_equal(SDL_PushEvent(&e), 1);  // twice: counted once
  pump(&li);
  assert_false(li.controller_connected());
  assert_int_equal(li.removals(), 1);
  r = li.sample(0.01, 0.01);
  assert_int_equal(static_cast<int>(r.source), static_cast<int>(InputSource::kKeyboard));
  HLAD_ASSERT_NEAR(r.ax_cmd, 0.0, 0.0);
  SDL_JoystickClose(j);
  SDL_JoystickDetachVirtual(dev);
  SDL_JoystickDetachVirtual(other);
  pump(&li);
}

void test_inputs_csv_round_trips_exactly(void** /*state*/) {
  const std::string path = std::string(HLAD_TEST_TMP) + "/roundtrip_inputs.csv";
  std::vector<InputRow> rows(3);
  for (int i = 0; i < 3; ++i) {
    rows[i].t = i * 0.01;
    rows[i].source = static_cast<InputSource>(i);
    rows[i].raw_steer = -1234 * i;
    rows[i].keys = static_cast<unsigned>(i);
    rows[i].mapped.steer = 0.1 * i - 1.0 / 3.0;
    rows[i].mapped.throttle = 1.0 / 7.0;
    rows[i].mapped.brake = 0.0;
    apply_gains(kKeyboardGains, &rows[i]);
  }
  std::string err;
  assert_true(write_inputs_csv(path, rows, &err));
  std::vector<InputRow> back;
  assert_true(read_inputs_csv(path, DriveGains{1, 1, 1}, &back, &err));  // recorded commands win
  assert_int_equal(back.size(), 3);
  for (int i = 0; i < 3; ++i) {
    assert_true(back[i].mapped.steer == rows[i].mapped.steer);
    assert_true(back[i].delta_cmd == rows[i].delta_cmd && back[i].ax_cmd == rows[i].ax_cmd);
    assert_int_equal(static_cast<int>(back[i].source), i);
    assert_int_equal(back[i].keys, rows[i].keys);
  }
  // A script without commands gets them from the gains; errors name the line.
  {
    std::ofstream f(path);
    f << "# comment\nt,steer,throttle,brake\n0,0.5,0.2,0\n1,0,0,2\n";
  }
  assert_false(read_inputs_csv(path, kKeyboardGains, &back, &err));
  assert_string_equal(err.c_str(),
                      (path + ":4: steer must be in [-1, 1], throttle and brake in [0, 1]").c_str());
  {
    std::ofstream f(path);
    f << "t,steer,throttle\n0,0.5,0.2\n";
  }
  assert_false(read_inputs_csv(path, kKeyboardGains, &back, &err));
  assert_string_equal(err.c_str(),
                      (path + ":1: missing column 'brake' (need t,steer,throttle,brake)").c_str());
  {
    std::ofstream f(path);
    f << "t,steer,throttle,brake\n0,0.5,0.2,0\n";
  }
  assert_true(read_inputs_csv(path, kKeyboardGains, &back, &err));
  HLAD_ASSERT_NEAR(back[0].delta_cmd, 0.5 * 0.04, 1e-15);
  HLAD_ASSERT_NEAR(back[0].ax_cmd, 0.2 * 2.5, 1e-15);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_shipped_mappings_parse_and_gamepad_map_is_the_builtin_default),
      cmocka_unit_test(test_mapping_errors_name_the_file_and_line),
      cmocka_unit_test(test_g29_axes_map_by_hand_worked_numbers),
      cmocka_unit_test(test_keyboard_ramps_hand_worked),
      cmocka_unit_test(test_keyboard_fallback_from_sdl_key_events),
      cmocka_unit_test(test_virtual_gamepad_drives_then_unplugged_keyboard_takes_over),
      cmocka_unit_test(test_virtual_g29_through_the_joystick_api_and_a_synthetic_removal),
      cmocka_unit_test(test_inputs_csv_round_trips_exactly),
  };
  return cmocka_run_group_tests(tests, setup_sdl, teardown_sdl);
}
