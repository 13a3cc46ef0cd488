// The lane-change decision (paper Sec. IV, Eq. 23-39): the state machine (lane keeping / lane
// change / abort) that runs the sliced game at 10 Hz and hands Y_N to the steering and a_x to the
// longitudinal control (docs/model.md, "Decision rules"). Its parts: params.hpp (the parameter
// set), apf.hpp (risk and trigger), scene.hpp (who plays, the lane-change reason), gap_rule.hpp
// (the safe-gap rule), stop_check.hpp (the abort rule's check), game.hpp (cost and equilibrium).
#pragma once

#include <cstdint>

#include "firmware/decision/apf.hpp"
#include "firmware/decision/game.hpp"
#include "firmware/decision/gap_rule.hpp"
#include "firmware/decision/params.hpp"
#include "firmware/decision/scene.hpp"
#include "firmware/decision/side_choice.hpp"
#include "firmware/decision/stop_check.hpp"
#include "firmware/decision/vehicle_obs.hpp"
#include "firmware/fixed/units.hpp"
#include "firmware/vehicle/vehicle_model.hpp"

namespace hlad::decision {

enum class LcState : uint8_t { kLaneKeeping = 0, kLaneChange = 1, kAbort = 2 };

struct Inputs {
  vehicle::State ego;
  Q16 ego_kappa;
  VehicleObs objects[kMaxObjects];
  // The lanes as the lane camera counts and measures them (road::from_camera; count 0: the
  // configured lanes), taken at the start of a solve.
  road::Lanes lanes;
  // The speed limit on the bus (zero: [road] v_max), up to kSpeedLimitMax; taken at the start of a
  // solve for the efficiency cost (Eq. 36), the predictions' speed bound and the reason.
  MetersPerSecond speed_limit;
  bool lane_change_inhibited;  // degraded mode: no new lane change starts
  bool abort_change;           // outside active: the safe-gap rule fails in the target lane
};

struct Outputs {
  Meters y_target;        // Y_N for the steering (target lane centre)
  MetersPerSecond2 a_x;   // for the longitudinal control
  int8_t alpha;           // the lane change in progress (0: none), for the status frame
  uint8_t lc_state;       // LcState
  Q16 apf_risk;           // field of the target-side neighbour at the host
  bool trigger;           // Eq. 25 fires now
  SolutionKind solution;  // kind of the last applied solve
};

class Decider {
 public:
  void configure(const Params& p);
  void reset();
  // One slice of the game per call (every 10 ms); a new decision every kCyclesPerSolve calls.
  Outputs step(const Inputs& in);
  // Takes over a lane change the car is already making (the ECU restarted during one): alpha as
  // in Outputs, from origin_lane to its neighbour; the state machine then completes or aborts it
  // by its rules. Ignored unless lane keeping and both lanes exist.
  void resume_change(int8_t alpha, int origin_lane);
  const GameSolver& solver() const { return solver_; }

 private:
  int reference_lane(const vehicle::State& ego) const;
  int current_lane(const vehicle::State& ego, int ref_lane) const;
  SideChoice change_side(const Inputs& in, const VehicleObs& host, int ref_lane, const Scene& sc) const;
  void track_leader_side(const Inputs& in, int ref_lane, const Scene& sc);
  void track_patience(const Inputs& in, const VehicleObs& host, const Scene& sc);
  void take_lanes(const road::Lanes& lanes);
  void take_speed_limit(MetersPerSecond limit);
  void follow_change(const Inputs& in, const Scene& sc, bool trigger);
  void run_game(const Inputs& in, const Scene& sc, int ref_lane, SideChoice side, bool allow_change);
  Situation build_situation(const Inputs& in, const Scene& sc, int ref_lane, SideChoice side,
                            bool allow_change) const;
  Meters target_y(const vehicle::State& ego, int ref_lane) const;

  Params params_{};
  MetersPerSecond configured_v_max_ = MetersPerSecond::zero();  // [road] v_max, before the bus's
  GameSolver solver_{};
  LcState state_ = LcState::kLaneKeeping;
  int8_t lc_alpha_ = 0;
  int8_t origin_lane_ = -1;
  int8_t target_lane_ = -1;
  int8_t solve_side_ = 0;    // the side of the solve in progress
  bool solve_free_ = false;  // and whether it is a free choice
  int8_t no_room_side_ = 0;  // the side whose last free-choice solve had a reason but no room
  int cycle_ = 0;
  uint32_t hold_left_ = 0;  // cycles until a new lane change may start (lc_hold_cycles after one)
  uint16_t lc_cycles_ = 0;  // cycles since the change in progress started (saturating)
  // The lane a leader leaves: the side lane the leader is changing from or to (0: none), its track
  // and the cycles that side is held after its change (lc_leave_hold).
  int8_t leader_side_ = 0;
  uint8_t leader_track_ = 0;
  uint32_t leader_side_left_ = 0;
  // Patience: the track the timer runs for and the cycles it has kept to leader_tries_patience
  // (saturating at lc_patience_cycles, when it becomes a reason).
  uint8_t patience_track_ = 0;
  uint32_t patience_cycles_ = 0;
  bool patient() const { return patience_cycles_ >= params_.lc_patience_cycles; }
  MetersPerSecond2 a_x_ = MetersPerSecond2::zero();
  SolutionKind last_kind_ = SolutionKind::kNone;
};

}  // namespace hlad::decision
