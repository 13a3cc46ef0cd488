#include "host_sim/hmi/viewer.hpp"

#include <SDL2/SDL.h>
#include <SDL2/SDL_ttf.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "hlad/params.hpp"

namespace hlad::sim {
namespace {

// Debian's fonts-dejavu-core (tools/deps.sh).
constexpr const char* kFontPath = "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf";
constexpr int kRoadCentrePx = 150;    // screen row of the lane line
constexpr double kLookAheadM = 15.0;  // the view leads the followed car a little
constexpr int kDashboardTopPx = 250;

const char* mode_name(int mode) {
  switch (mode) {
    case 0:
      return "init";
    case 1:
      return "active";
    case 2:
      return "degraded";
    case 3:
      return "fault";
    default:
      return "?";
  }
}

const char* decision_name(int d) {
  return d < 0 ? "change left" : (d > 0 ? "change right" : "keep lane");
}

}  // namespace

Viewer::~Viewer() {
  if (font_) TTF_CloseFont(font_);
  if (renderer_) SDL_DestroyRenderer(renderer_);
  if (window_) SDL_DestroyWindow(window_);
  if (TTF_WasInit()) TTF_Quit();
  if (SDL_WasInit(0)) SDL_Quit();
}

bool Viewer::open(const std::string& title, std::string* error) {
  if (SDL_Init(SDL_INIT_VIDEO | SDL_INIT_GAMECONTROLLER | SDL_INIT_JOYSTICK) != 0) {
    *error = std::string("cannot start SDL video (is there a display? DISPLAY or Xvfb): ") + SDL_GetError();
    return false;
  }
  window_ =
      SDL_CreateWindow(title.c_str(), SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, kWidth, kHeight, 0);
  if (!window_) {
    *error = std::string("cannot open a window: ") + SDL_GetError();
    return false;
  }
  renderer_ = SDL_CreateRenderer(window_, -1, SDL_RENDERER_SOFTWARE);
  if (!renderer_) {
    *error = std::string("cannot create a renderer: ") + SDL_GetError();
    return false;
  }
  if (TTF_Init() != 0 || !(font_ = TTF_OpenFont(kFontPath, 16))) {
    *error = std::string("cannot load the dashboard font ") + kFontPath + ": " + TTF_GetError();
    return false;
  }
  return true;
}

void Viewer::to_screen(double x, double y, int* px, int* py) const {
  *px = static_cast<int>(std::lround(kWidth / 2.0 + (x - centre_x_) * kPixelsPerMetre));
  *py = static_cast<int>(std::lround(kRoadCentrePx - (y - params::kRoad.lane_line) * kPixelsPerMetre));
}

void Viewer::text(int x, int y, const std::string& s, Rgb colour) {
  SDL_Surface* surface =
      TTF_RenderUTF8_Blended(font_, s.c_str(), SDL_Color{colour.r, colour.g, colour.b, 255});
  if (!surface) return;
  SDL_Texture* texture = SDL_CreateTextureFromSurface(renderer_, surface);
  const SDL_Rect dst{x, y, surface->w, surface->h};
  SDL_FreeSurface(surface);
  if (!texture) return;
  SDL_RenderCopy(renderer_, texture, nullptr, &dst);
  SDL_DestroyTexture(texture);
}

void Viewer::draw(const ViewFrame& f, int follow) {
  const ViewVehicle& followed = f.vehicles[(follow >= 0 && follow < 3) ? follow : 0];
  centre_x_ = followed.x + kLookAheadM;
  SDL_SetRenderDrawColor(renderer_, kColourGrass.r, kColourGrass.g, kColourGrass.b, 255);
  SDL_RenderClear(renderer_);

  // Road surface between the edges, edges solid, the lane line dashed (3 m dash, 9 m period).
  int y_left = 0, y_right = 0, unused = 0;
  to_screen(centre_x_, params::kRoad.left_road_edge, &unused, &y_left);
  to_screen(centre_x_, params::kRoad.right_road_edge, &unused, &y_right);
  const SDL_Rect road{0, y_left, kWidth, y_right - y_left};
  SDL_SetRenderDrawColor(renderer_, kColourRoad.r, kColourRoad.g, kColourRoad.b, 255);
  SDL_RenderFillRect(renderer_, &road);
  SDL_SetRenderDrawColor(renderer_, kColourLine.r, kColourLine.g, kColourLine.b, 255);
  const SDL_Rect edge_left{0, y_left, kWidth, 3};
  const SDL_Rect edge_right{0, y_right - 3, kWidth, 3};
  SDL_RenderFillRect(renderer_, &edge_left);
  SDL_RenderFillRect(renderer_, &edge_right);
  const double half_view = kWidth / 2.0 / kPixelsPerMetre;
  const double first_dash = std::floor((centre_x_ - half_view) / 9.0) * 9.0;
  for (double dx = first_dash; dx < centre_x_ + half_view; dx += 9.0) {
    int px = 0, py = 0;
    to_screen(dx, params::kRoad.lane_line, &px, &py);
    const SDL_Rect dash{px, py - 1, static_cast<int>(3.0 * kPixelsPerMetre), 3};
    SDL_RenderFillRect(renderer_, &dash);
  }

  // Vehicles as rotated rectangles to scale.
  for (int i = 0; i < 3; ++i) {
    const ViewVehicle& v = f.vehicles[i];
    if (!v.present) continue;
    const double c = std::cos(v.yaw), s = std::sin(v.yaw);
    const double hl = v.length / 2.0, hw = v.width / 2.0;
    const double corners[4][2] = {{hl, hw}, {hl, -hw}, {-hl, -hw}, {-hl, hw}};
    SDL_Vertex vert[4];
    for (int k = 0; k < 4; ++k) {
      const double gx = v.x + c * corners[k][0] - s * corners[k][1];
      const double gy = v.y + s * corners[k][0] + c * corners[k][1];
      vert[k].position =
          SDL_FPoint{static_cast<float>(kWidth / 2.0 + (gx - centre_x_) * kPixelsPerMetre),
                     static_cast<float>(kRoadCentrePx - (gy - params::kRoad.lane_line) * kPixelsPerMetre)};
      vert[k].color = SDL_Color{kColourVehicle[i].r, kColourVehicle[i].g, kColourVehicle[i].b, 255};
      vert[k].tex_coord = SDL_FPoint{0.0f, 0.0f};
    }
    const int indices[6] = {0, 1, 2, 0, 2, 3};
    SDL_RenderGeometry(renderer_, nullptr, vert, 4, indices, 6);
  }

  // Dashboard.
  const SDL_Rect dash_bg{0, kDashboardTopPx, kWidth, kHeight - kDashboardTopPx};
  SDL_SetRenderDrawColor(renderer_, 20, 20, 24, 255);
  SDL_RenderFillRect(renderer_, &dash_bg);
  char line[256];
  std::snprintf(line, sizeof line, "t %6.2f s   host %5.2f m/s (%5.1f km/h)   V2 %5.2f m/s", f.t, f.host_vx,
                f.host_vx * 3.6, f.v2_vx);
  text(16, kDashboardTopPx + 12, line);
  const char* lc = f.lc_state == 1 ? " (changing)" : (f.lc_state == 2 ? " (aborting)" : "");
  std::snprintf(line, sizeof line, "decision: %s%-*s  mode: %-8s", decision_name(f.decision),
                static_cast<int>(24 - std::strlen(decision_name(f.decision))), lc, mode_name(f.mode));
  text(16, kDashboardTopPx + 40, line);
  char kn[32] = "--";
  char risk[32] = "--";
  if (f.kappa_neighbour >= 0.0) std::snprintf(kn, sizeof kn, "%.2f", f.kappa_neighbour);
  if (f.apf_risk >= 0.0) std::snprintf(risk, sizeof risk, "%.3g", f.apf_risk);
  std::snprintf(line, sizeof line, "kappa host %.2f   kappa neighbour %s   APF risk %s", f.kappa_host, kn,
                risk);
  text(16, kDashboardTopPx + 68, line);
  if (!f.status.empty()) text(16, kDashboardTopPx + 98, f.status);
  if (!f.notice.empty()) text(16, kDashboardTopPx + 122, f.notice, Rgb{255, 190, 60});
}

void Viewer::present() {
  SDL_RenderPresent(renderer_);
}

bool Viewer::save_bmp(const std::string& path, std::string* error) {
  SDL_Surface* surface = SDL_CreateRGBSurfaceWithFormat(0, kWidth, kHeight, 32, SDL_PIXELFORMAT_RGB888);
  if (!surface) {
    *error = SDL_GetError();
    return false;
  }
  const bool ok = SDL_RenderReadPixels(renderer_, nullptr, SDL_PIXELFORMAT_RGB888, surface->pixels,
                                       surface->pitch) == 0 &&
                  SDL_SaveBMP(surface, path.c_str()) == 0;
  if (!ok) *error = path + ": " + SDL_GetError();
  SDL_FreeSurface(surface);
  return ok;
}

}  // namespace hlad::sim
