// The plant of the qemu image: the three cars of a constant-speed case
// (docs/model.md, "Scenarios"), in single
// precision float on the M4F's FPU (plant, not firmware core: the controller stays fixed point).
// The host follows the single-track kinematic model ("Vehicle model", RK4, 1 ms substeps) under the
// controller's commands; V2 (left lane) and V3 (slow leader) drive straight at constant speed.
#pragma once

#include <cstdint>

namespace hlad::target::qemu {

struct Car {
  float x;         // m, ISO 8855 ground frame
  float y;         // m
  float yaw;       // rad
  float v;         // m/s
  float yaw_rate;  // rad/s, last substep
  float a_x;       // m/s^2, applied
};

// The common start and the constant-speed set (Table II): case 1..9, X outer, v inner.
struct ScenarioCase {
  int index;
  float x_v2;
  float v_v2;
};
ScenarioCase constant_speed_case(int index);

class Plant {
 public:
  static constexpr int kSubsteps = 10;  // 1 ms RK4 substeps per 10 ms cycle
  static constexpr float kCycleS = 0.01f;

  void reset(const ScenarioCase& c);
  // Advances 10 ms with the host's commands held (the actuators are ideal: the ECU models the
  // neuromuscular lag itself).
  void step(float a_x_cmd, float delta_f_cmd);

  const Car& host() const { return host_; }
  const Car& v2() const { return v2_; }
  const Car& v3() const { return v3_; }
  float time_s() const { return t_; }
  float delta_f() const { return delta_f_; }

  bool collided() const { return collided_; }
  bool off_road() const { return off_road_; }
  // Time the host's centre first crossed the lane line (TTL, docs/model.md "Metrics"), < 0 when never.
  float ttl_s() const { return ttl_; }
  float max_abs_delta_f() const { return max_delta_; }
  float min_gap_m() const { return min_gap_; }  // smallest centre distance to V2 or V3

 private:
  void check();
  Car host_{}, v2_{}, v3_{};
  float t_ = 0.0f;
  float delta_f_ = 0.0f;
  bool collided_ = false;
  bool off_road_ = false;
  float ttl_ = -1.0f;
  float max_delta_ = 0.0f;
  float min_gap_ = 1e9f;
};

// Oriented-rectangle overlap (separating axes) of two cars of length l and width w.
bool cars_overlap(const Car& a, const Car& b, float length, float width);

}  // namespace hlad::target::qemu
