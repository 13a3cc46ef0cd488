// A person's inputs for `hlad-sim drive`: a game controller or wheel through SDL2's game-controller
// and joystick API (axes mapped by a mapping file), the keyboard as the fallback, or a scripted
// input file. Everything ends in one normalised triple per 10 ms step:
//   steer in [-1, 1] (+1 = full lock to the left, ISO 8855), throttle and brake in [0, 1].
//
// Mapping file format (host_sim/hmi/mappings/*.map; docs/drive.md): one `key = value` a
// line, `#` starts a comment, unknown keys are errors (with the line number).
//   name = TEXT                 shown on screen
//   api = controller|joystick   controller: SDL game-controller axes by name (leftx, lefty, rightx,
//                               righty, lefttrigger, righttrigger; SDL's own device database gives
//                               the layout); joystick: raw joystick axes by index (wheels)
//   device = TEXT               optional: open only a device whose name contains TEXT
//   steer.axis = NAME|INDEX     the axis of the steering wheel / stick
//   steer.left = RAW            raw value at full lock to the left  (SDL raw axes: -32768..32767)
//   steer.right = RAW           raw value at full lock to the right (centre: their midpoint)
//   steer.deadzone = F          fraction of the half range around the centre read as 0
//   steer.max_rad = RAD         road-wheel angle at full lock (the car's steering ratio)
//   throttle.axis, brake.axis   the pedals (may be one axis: released 0, pressed -32768 / +32767)
//   throttle.released = RAW     raw value with the pedal up
//   throttle.pressed = RAW      raw value with the pedal fully down
//   throttle.deadzone = F       fraction of the travel read as 0 (pedal noise at rest)
//   brake.released, brake.pressed, brake.deadzone   the same for the brake
//   accel_max = M/S2            a_x command at full throttle
//   brake_max = M/S2            deceleration command at full brake (positive number)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

union SDL_Event;
struct _SDL_Joystick;
struct _SDL_GameController;

namespace hlad::sim {

enum class InputSource : uint8_t { kKeyboard, kController, kScript };
const char* input_source_name(InputSource s);  // "keyboard" | "controller" | "script"
bool parse_input_source(const std::string& text, InputSource* out);

struct AxisMap {
  std::string axis;       // controller axis name or joystick index (as text)
  int index = -1;         // resolved: SDL_GameControllerAxis or joystick axis index
  double from = 0.0;      // raw value at the "zero" end (pedal released; steering: full left)
  double to = 0.0;        // raw value at the "full" end (pedal pressed; steering: full right)
  double deadzone = 0.0;  // fraction
};

struct Mapping {
  std::string name = "unnamed";
  bool joystick_api = false;  // false: SDL game-controller API
  std::string device;         // substring of the device name, empty: any
  AxisMap steer, throttle, brake;
  double steer_max_rad = 0.0;
  double accel_max = 0.0;
  double brake_max = 0.0;
};

// Parses a mapping (see the format above); false with "ORIGIN:LINE: what" in *err.
bool parse_mapping(const std::string& text, const std::string& origin, Mapping* out, std::string* err);
bool load_mapping(const std::string& path, Mapping* out, std::string* err);
// The built-in mapping for a standard gamepad (identical to host_sim/hmi/mappings/gamepad.map).
Mapping default_gamepad_mapping();

struct MappedInput {
  double steer = 0.0;     // [-1, 1], +1 left
  double throttle = 0.0;  // [0, 1]
  double brake = 0.0;     // [0, 1]
};
// The raw axes of a controller through a mapping (deadzones, ranges, clamps).
MappedInput map_axes(const Mapping& m, double raw_steer, double raw_throttle, double raw_brake);

// The car the person drives: how the normalised inputs become commands. The keyboard has no
// travel, so it gets a smaller lock and ramps (below).
struct DriveGains {
  double steer_max_rad =
      0.04;                // rad | choice: keyboard full lock, a_y = v^2 tan(beta)/b_r ~ 2 m/s^2 at 12 m/s
  double accel_max = 2.5;  // m/s^2 | choice: brisk but ordinary acceleration
  double brake_max = 8.0;  // m/s^2 | choice: full braking, under the plant's 9 m/s^2 limit
};
inline constexpr DriveGains kKeyboardGains{};
DriveGains gains_of(const Mapping& m);

// The keyboard's arrows as inputs: holding a key ramps its input up, releasing ramps it back.
inline constexpr unsigned kKeyLeft = 1U, kKeyRight = 2U, kKeyUp = 4U, kKeyDown = 8U;
class KeyboardInput {
 public:
  static constexpr double kSteerRate = 2.0;    // 1/s | choice: full lock in 0.5 s
  static constexpr double kCentreRate = 4.0;   // 1/s | choice: self-centring in 0.25 s
  static constexpr double kPedalRate = 4.0;    // 1/s | choice: full pedal in 0.25 s
  static constexpr double kReleaseRate = 8.0;  // 1/s | choice: pedal up in 0.125 s
  void reset() { state_ = MappedInput{}; }
  // The keys held (kKey* bits) over the next dt seconds.
  MappedInput update(unsigned keys, double dt);

 private:
  MappedInput state_;
};

// One 10 ms step of inputs.csv.
struct InputRow {
  double t = 0.0;
  InputSource source = InputSource::kKeyboard;
  double raw_steer = 0.0, raw_throttle = 0.0, raw_brake = 0.0;  // controller axes (raw) or script
  unsigned keys = 0;                                            // keyboard arrows held (kKey* bits)
  MappedInput mapped;
  double delta_cmd = 0.0;  // rad, the steering command given to the car
  double ax_cmd = 0.0;     // m/s^2, the a_x command given to the car
};
inline constexpr const char* kInputsHeader =
    "t,source,raw_steer,raw_throttle,raw_brake,keys,steer,throttle,brake,delta_cmd,ax_cmd";
// The commands from mapped inputs: delta = steer * max, a_x = throttle * accel - brake * brake_max.
void apply_gains(const DriveGains& g, InputRow* row);
std::string input_row_csv(const InputRow& r);  // one line without the newline (%.17g: exact)
bool write_inputs_csv(const std::string& path, const std::vector<InputRow>& rows, std::string* err);
// Reads an inputs file: columns by header name; t, steer, throttle, brake required; source, raw_*,
// keys, delta_cmd, ax_cmd optional (without delta_cmd/ax_cmd the commands come from `g`).
bool read_inputs_csv(const std::string& path, const DriveGains& g, std::vector<InputRow>* rows,
                     std::string* err);

// Live inputs from SDL: the controller while one is connected, else the keyboard. Feed it every
// SDL event (handle_event), then take one sample per step. SDL's joystick and game-controller
// subsystems must be initialised (Viewer::open does).
class LiveInput {
 public:
  // mapping == nullptr: the built-in gamepad mapping (game-controller API).
  explicit LiveInput(const Mapping* mapping);
  ~LiveInput();
  LiveInput(const LiveInput&) = delete;
  LiveInput& operator=(const LiveInput&) = delete;

  // Opens the first matching device already plugged in (device-added events also open one).
  void open_first();
  // Keys, device added/removed. Returns true when the event was an input event.
  bool handle_event(const SDL_Event& e);
  // The inputs over the next dt seconds at time t. A controller's pedal reads 0 until it has been
  // seen released once (the message asks for it).
  InputRow sample(double t, double dt);
  bool controller_connected() const { return joystick_ != nullptr || controller_ != nullptr; }
  const std::string& device_name() const { return device_name_; }
  // The latest notice for the screen ("controller X unplugged: keyboard (arrows) drives").
  const std::string& message() const { return message_; }
  unsigned keys() const { return keys_; }
  int removals() const { return removals_; }

 private:
  bool try_open(int device_index);
  void close();
  Mapping mapping_;
  _SDL_Joystick* joystick_ = nullptr;
  _SDL_GameController* controller_ = nullptr;
  int32_t instance_ = -1;
  std::string device_name_;
  std::string message_;
  unsigned keys_ = 0;
  int removals_ = 0;
  // A pedal counts only after it has been seen released once since the device was opened: some
  // wheels (and Linux drivers) report a pedal half pressed until it first moves.
  bool throttle_armed_ = false, brake_armed_ = false;
  KeyboardInput keyboard_;
};

}  // namespace hlad::sim
