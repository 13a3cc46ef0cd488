// Top-down view of the two-lane road with the vehicles to scale and a small dashboard (SDL2).
// Used by `hlad-sim watch DIR` (replaying a recorded run) and `hlad-sim drive` (a person in the loop).
#pragma once

#include <cstdint>
#include <string>

struct SDL_Window;
struct SDL_Renderer;
typedef struct _TTF_Font TTF_Font;

namespace hlad::sim {

struct ViewVehicle {
  bool present = false;
  double x = 0.0, y = 0.0, yaw = 0.0;  // ground frame, m and rad (ISO 8855: Y left)
  double length = 4.5, width = 1.8;
};

struct ViewFrame {
  double t = 0.0;
  ViewVehicle vehicles[3];  // V1 host, V2 neighbour, V3 leader
  double host_vx = 0.0;
  double v2_vx = 0.0;
  int mode = 0;      // supervisor mode (README: 0 init, 1 active, 2 degraded, 3 fault)
  int decision = 0;  // alpha: -1 left, 0 keep, +1 right
  int lc_state = 0;  // ECU_Status LC_STATE: 0 keep, 1 changing, 2 aborting
  double kappa_host = 0.0;
  double kappa_neighbour = -1.0;  // < 0: not recorded
  double apf_risk = -1.0;         // < 0: not recorded
  std::string status;             // a free line (e.g. "paused x1.0", "keyboard")
  std::string notice;             // a highlighted line (e.g. "controller unplugged: keyboard drives")
};

// Colours of the vehicles and the road, public so tests can look for them in a screenshot.
struct Rgb {
  uint8_t r, g, b;
};
inline constexpr Rgb kColourGrass{46, 110, 52};
inline constexpr Rgb kColourRoad{70, 70, 74};
inline constexpr Rgb kColourLine{235, 235, 235};
inline constexpr Rgb kColourVehicle[3] = {{215, 38, 38}, {40, 96, 224}, {236, 200, 30}};

class Viewer {
 public:
  static constexpr int kWidth = 1280;
  static constexpr int kHeight = 400;
  static constexpr double kPixelsPerMetre = 14.0;

  Viewer() = default;
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  // Opens the window; false with a message when there is no display or SDL fails.
  bool open(const std::string& title, std::string* error);
  // Draws the frame centred on vehicle `follow` (0..2) into the back buffer; present() shows it.
  void draw(const ViewFrame& frame, int follow);
  void present();
  // Saves what draw() drew (call before present()) as a BMP; false with a message on failure.
  bool save_bmp(const std::string& path, std::string* error);
  // The screen position of a ground point for the last drawn frame (tests use it).
  void to_screen(double x, double y, int* px, int* py) const;

 private:
  void text(int x, int y, const std::string& s, Rgb colour = Rgb{240, 240, 240});
  SDL_Window* window_ = nullptr;
  SDL_Renderer* renderer_ = nullptr;
  TTF_Font* font_ = nullptr;
  double centre_x_ = 0.0;
};

}  // namespace hlad::sim
