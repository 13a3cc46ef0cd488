// The near point's path at a lane change (docs/model.md, "Lane-change path").
//
// Moving the near point to the target lane's centre in one step makes the preview law steer
// hardest at once: the car crosses the lane line early and creeps into the lane. Human lane
// changes are S-shaped, the lateral position following a minimum-jerk transition (Nelson 1983;
// Flash & Hogan 1985). So Y_N moves from where it is to the new goal along
//   Y_N(t) = from + (goal - from) * s(t / T),  s(u) = 10u^3 - 15u^4 + 6u^5,
// with T = lc_path_time * |goal - from| / lane_width (a half-way return takes half the time).
// lc_path_time = 0 is the step. Integer cycle counts and Q30 arithmetic: bounded, no float.
#pragma once

#include <cstdint>

#include "firmware/fixed/compile_time.hpp"
#include "firmware/fixed/units.hpp"
#include "hlad/params.hpp"

namespace hlad::steering {

struct LanePathParams {
  uint32_t full_cycles;  // lc_path_time / cycle_time: one lane width's transition, 0 = step
  Meters lane_width;     // the distance full_cycles belongs to
};

// Compile-time conversion of the model's lc_path_time (>= 0; nearest whole cycle).
constexpr LanePathParams make_lane_path_params(const params::Model& m) {
  return LanePathParams{static_cast<uint32_t>(ct::round_nonneg(m.lc_path_time / params::kControl.cycle_time)),
                        Meters::from_double(params::kRoad.lane_width)};
}

class LanePath {
 public:
  void configure(const LanePathParams& p) {
    params_ = p;
    reset();
  }
  // Forget any transition: the next step() starts settled at its goal.
  void reset() { started_ = false; }
  // Settled where the car is (y): the next goal starts its transition from there, so a re-engaged
  // controller does not first pull the car to the lane centre it left (docs/model.md,
  // "Minimal-risk manoeuvres").
  void settle_at(Meters y) {
    started_ = true;
    from_ = y;
    goal_ = y;
    y_ = y;
    k_ = 0;
    n_ = 0;
  }
  // One control cycle: the near point's Y for the lane centre `goal` (a new goal starts a new
  // transition from the current Y_N). `immediate`: Y_N jumps to the goal. The ECU sets it for an
  // abort: the way back must be the fastest the preview law can steer, a slow path there lets the
  // car drift on into the neighbour's lane (constant-speed case 9, HLM-A).
  Meters step(Meters goal, bool immediate = false);
  Meters value() const { return y_; }
  bool moving() const { return started_ && k_ < n_; }

 private:
  LanePathParams params_{0U, Meters::from_int(4)};
  bool started_ = false;
  Meters from_ = Meters::zero();
  Meters goal_ = Meters::zero();
  Meters y_ = Meters::zero();
  uint32_t k_ = 0;  // cycles into the transition
  uint32_t n_ = 0;  // cycles of the transition
};

// s(u) = 10u^3 - 15u^4 + 6u^5 on u in [0, 1] (Q30 in, Q30 out; clamped outside).
Q30 min_jerk(Q30 u);

}  // namespace hlad::steering
