#include "tests/image/plant.hpp"

#include <math.h>

#include "hlad/params.hpp"

namespace hlad::target::qemu {
namespace {
// Compile-time single-precision copies of the parameter file (no double at run time).
constexpr float kBf = static_cast<float>(params::kVehicle.b_f);
constexpr float kBr = static_cast<float>(params::kVehicle.b_r);
constexpr float kLength = static_cast<float>(params::kVehicle.length);
constexpr float kWidth = static_cast<float>(params::kVehicle.width);
constexpr float kVMaxPhys = static_cast<float>(params::kVehicle.v_phys_max);
constexpr float kLaneLine = static_cast<float>(params::kRoad.lane_line);
constexpr float kRightLane = static_cast<float>(params::kRoad.right_lane_centre);
constexpr float kLeftLane = static_cast<float>(params::kRoad.left_lane_centre);
constexpr float kRightEdge = static_cast<float>(params::kRoad.right_road_edge);
constexpr float kLeftEdge = static_cast<float>(params::kRoad.left_road_edge);
constexpr float kDt = Plant::kCycleS / static_cast<float>(Plant::kSubsteps);

struct Deriv {
  float dv, dyaw, dx, dy;
};

// docs/model.md, "Vehicle model" (Eq. 1-4): beta = atan(b_r/(b_f+b_r) tan delta_f), dX = v
// cos(yaw+beta)/cos(beta), ...
Deriv deriv(float v, float yaw, float a_x, float delta_f) {
  const float beta = atanf(kBr / (kBf + kBr) * tanf(delta_f));
  const float cb = cosf(beta);
  return Deriv{a_x, v * tanf(beta) / kBr, v * cosf(yaw + beta) / cb, v * sinf(yaw + beta) / cb};
}

float clampf(float x, float lo, float hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}
}  // namespace

ScenarioCase constant_speed_case(int index) {
  constexpr float kX[3] = {-130.0f, -120.0f, -110.0f};
  constexpr float kV[3] = {8.0f, 10.0f, 12.0f};
  const int i = (index < 1 || index > 9) ? 0 : index - 1;
  return ScenarioCase{i + 1, kX[i / 3], kV[i % 3]};
}

void Plant::reset(const ScenarioCase& c) {
  host_ = Car{-100.0f, kRightLane, 0.0f, 12.0f, 0.0f, 0.0f};  // "Scenarios": V1
  v3_ = Car{-65.0f, kRightLane, 0.0f, 5.0f, 0.0f, 0.0f};      // "Scenarios": slow leader
  v2_ = Car{c.x_v2, kLeftLane, 0.0f, c.v_v2, 0.0f, 0.0f};     // Table II case
  t_ = 0.0f;
  delta_f_ = 0.0f;
  collided_ = off_road_ = false;
  ttl_ = -1.0f;
  max_delta_ = 0.0f;
  min_gap_ = 1e9f;
}

void Plant::step(float a_x_cmd, float delta_f_cmd) {
  delta_f_ = clampf(delta_f_cmd, -0.5f, 0.5f);
  max_delta_ = fabsf(delta_f_) > max_delta_ ? fabsf(delta_f_) : max_delta_;
  for (int i = 0; i < kSubsteps; ++i) {
    // RK4 on [v, yaw, x, y]; a_x below 0 stops at v = 0 (no reversing).
    const float a = (host_.v <= 0.0f && a_x_cmd < 0.0f) ? 0.0f : a_x_cmd;
    const Car& s = host_;
    const Deriv k1 = deriv(s.v, s.yaw, a, delta_f_);
    const Deriv k2 = deriv(s.v + 0.5f * kDt * k1.dv, s.yaw + 0.5f * kDt * k1.dyaw, a, delta_f_);
    const Deriv k3 = deriv(s.v + 0.5f * kDt * k2.dv, s.yaw + 0.5f * kDt * k2.dyaw, a, delta_f_);
    const Deriv k4 = deriv(s.v + kDt * k3.dv, s.yaw + kDt * k3.dyaw, a, delta_f_);
    constexpr float k6 = kDt / 6.0f;
    host_.v = clampf(s.v + k6 * (k1.dv + 2.0f * k2.dv + 2.0f * k3.dv + k4.dv), 0.0f, kVMaxPhys);
    host_.yaw += k6 * (k1.dyaw + 2.0f * k2.dyaw + 2.0f * k3.dyaw + k4.dyaw);
    host_.x += k6 * (k1.dx + 2.0f * k2.dx + 2.0f * k3.dx + k4.dx);
    host_.y += k6 * (k1.dy + 2.0f * k2.dy + 2.0f * k3.dy + k4.dy);
    host_.yaw_rate = k4.dyaw;
    host_.a_x = a;
    v2_.x += kDt * v2_.v;
    v3_.x += kDt * v3_.v;
    t_ += kDt;
    check();
  }
}

void Plant::check() {
  if (ttl_ < 0.0f && host_.y > kLaneLine) {
    ttl_ = t_;
  }
  // Off road: a body corner beyond an edge (half-width plus the yawed half-length).
  const float reach = 0.5f * kWidth + 0.5f * kLength * fabsf(sinf(host_.yaw));
  if (host_.y - reach < kRightEdge || host_.y + reach > kLeftEdge) {
    off_road_ = true;
  }
  const Car* others[2] = {&v2_, &v3_};
  for (const Car* o : others) {
    const float dx = o->x - host_.x;
    const float dy = o->y - host_.y;
    const float gap = sqrtf(dx * dx + dy * dy);
    min_gap_ = gap < min_gap_ ? gap : min_gap_;
    if (cars_overlap(host_, *o, kLength, kWidth)) {
      collided_ = true;
    }
  }
}

bool cars_overlap(const Car& a, const Car& b, float length, float width) {
  const float ca = cosf(a.yaw), sa = sinf(a.yaw), cb = cosf(b.yaw), sb = sinf(b.yaw);
  const float axes[4][2] = {{ca, sa}, {-sa, ca}, {cb, sb}, {-sb, cb}};
  const float dx = b.x - a.x, dy = b.y - a.y;
  const float hl = 0.5f * length, hw = 0.5f * width;
  for (const auto& ax : axes) {
    const float ra = hl * fabsf(ax[0] * ca + ax[1] * sa) + hw * fabsf(-ax[0] * sa + ax[1] * ca);
    const float rb = hl * fabsf(ax[0] * cb + ax[1] * sb) + hw * fabsf(-ax[0] * sb + ax[1] * cb);
    if (fabsf(dx * ax[0] + dy * ax[1]) > ra + rb) {
      return false;  // a separating axis
    }
  }
  return true;
}

}  // namespace hlad::target::qemu
