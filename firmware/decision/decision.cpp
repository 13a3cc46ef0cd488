// The decision state machine and its 10 Hz sliced game (docs/model.md, "Decision rules").
//   lane keeping --(equilibrium alpha != 0, trigger quiet, not inhibited, not held)--> lane change
//   lane change  --(trigger fires, host centre not across the lane line, and the host can still
//                   stop behind the origin-lane leader)--> abort
//   lane change  --(|Y - Y_target| < lc_done_tol)--> lane keeping in the target lane, no new change
//                   for lc_hold_time
//   abort        --(|Y - Y_origin| < lc_done_tol)--> lane keeping in the origin lane
// A started change is kept otherwise; the game keeps running for its a_x (alpha fixed, the trigger
// exclusion off for it, the overlap exclusion on).
// An abort brings the host back behind the origin-lane leader, so it is taken only while the host
// can still stop there (can_stop_behind: bumper gap > v_c t_react + v_c^2 / (2 b) + margin, v_c
// the closing speed, b = abort_decel, t_react = abort_t_react, the decision period plus the
// jerk-limited brake ramp). Otherwise the change completes and the longitudinal game resolves the
// conflict with the neighbour (the NV takes the host as its leader).
#include "firmware/decision/decision.hpp"

namespace hlad::decision {
namespace {

constexpr Seconds kCycle = Seconds::from_double(0.01);  // the decision's call period
constexpr uint16_t kElapsedMax = 300;                   // 3 s: past any pred_lat_delay

}  // namespace

void Decider::configure(const Params& p) {
  params_ = p;
  configured_v_max_ = p.v_max;
  solver_.configure(p);
  reset();
}

void Decider::reset() {
  solver_.configure(params_);
  state_ = LcState::kLaneKeeping;
  lc_alpha_ = 0;
  origin_lane_ = -1;
  target_lane_ = -1;
  solve_side_ = 0;
  solve_free_ = false;
  no_room_side_ = 0;
  cycle_ = 0;
  hold_left_ = 0;
  lc_cycles_ = 0;
  leader_side_ = 0;
  leader_track_ = 0;
  leader_side_left_ = 0;
  patience_track_ = 0;
  patience_cycles_ = 0;
  a_x_ = MetersPerSecond2::zero();  // until the first solve completes (100 ms): no demand
  last_kind_ = SolutionKind::kNone;
}

// The lane the game is played from: the host's lane, or the origin lane of a change in progress;
// off the lanes, the nearest one.
int Decider::reference_lane(const vehicle::State& ego) const {
  const int lane = state_ == LcState::kLaneKeeping ? lane_of(params_, ego.y) : origin_lane_;
  if (lane >= 0) {
    return lane;
  }
  return ego.y < params_.lanes.right_lane_centre ? 0 : params_.lanes.count - 1;
}

// The host's own lane, ref_lane when it is off the lanes.
int Decider::current_lane(const vehicle::State& ego, int ref_lane) const {
  const int lane = lane_of(params_, ego.y);
  return lane < 0 ? ref_lane : lane;
}

// The lane-change side: the one in progress, else choose_side's.
SideChoice Decider::change_side(const Inputs& in, const VehicleObs& host, int ref_lane,
                                const Scene& sc) const {
  if (state_ != LcState::kLaneKeeping) {
    return SideChoice{lc_alpha_, false};
  }
  return choose_side(params_, host, ref_lane, sc, in.objects, no_room_side_, leader_side_, patient());
}

// The side lane the leader is changing from or to (leader_leaves), held for lc_leave_hold after while
// the same track is the leader: a car that pulled out accelerates in its new lane meanwhile.
void Decider::track_leader_side(const Inputs& in, int ref_lane, const Scene& sc) {
  const VehicleObs leader = pick(in.objects, sc.leader_index);
  const int8_t now = leader_leaves(params_, leader, lane_centre(params_, ref_lane));
  if (now != 0) {
    leader_side_ = now;
    leader_track_ = leader.track_id;
    leader_side_left_ = params_.lc_leave_hold_cycles;
  } else if (leader_side_left_ > 0 && leader.valid && leader.track_id != 0 &&
             leader.track_id == leader_track_) {
    --leader_side_left_;
  } else {
    leader_side_ = 0;
    leader_side_left_ = 0;
  }
}

// Patience: how long the same leader track has kept to leader_tries_patience, up to
// lc_patience_cycles; a new leader, an unknown track or the condition stopping restarts it.
void Decider::track_patience(const Inputs& in, const VehicleObs& host, const Scene& sc) {
  const VehicleObs leader = pick(in.objects, sc.leader_index);
  const bool holds = leader.track_id != 0 && leader_tries_patience(params_, host, leader);
  if (!holds || leader.track_id != patience_track_) {
    patience_track_ = holds ? leader.track_id : uint8_t{0};
    patience_cycles_ = 0;
  }
  if (holds && patience_cycles_ < params_.lc_patience_cycles) {
    ++patience_cycles_;
  }
}

// The bus's speed limit, between solves: up to kSpeedLimitMax (the cost format's proven range);
// none on the bus: [road] v_max.
void Decider::take_speed_limit(MetersPerSecond limit) {
  constexpr MetersPerSecond kMax = MetersPerSecond::from_double(kSpeedLimitMax);
  const MetersPerSecond v = limit > MetersPerSecond::zero() ? min(limit, kMax) : configured_v_max_;
  if (v == params_.v_max) {
    return;
  }
  params_.v_max = v;
  params_.vehicle.v_x_max = v;
  solver_.set_speed_limit(v);
}

// The lane camera's count and width, between solves; a change whose target lane is gone goes back.
void Decider::take_lanes(const road::Lanes& lanes) {
  if (lanes.count < 1 || lanes.count > road::kMaxLanes || road::same_lanes(lanes, params_.lanes)) {
    return;
  }
  params_.lanes = lanes;
  solver_.set_lanes(lanes);
  if (state_ == LcState::kLaneChange && target_lane_ >= lanes.count && origin_lane_ < lanes.count) {
    state_ = LcState::kAbort;
  }
}

// Per-cycle transitions of a change in progress: abort, or completion of the change or the abort.
void Decider::follow_change(const Inputs& in, const Scene& sc, bool trigger) {
  const vehicle::State& ego = in.ego;
  if (state_ == LcState::kLaneChange) {
    const Meters target_y = lane_centre(params_, target_lane_);
    const Meters line = (lane_centre(params_, origin_lane_) + target_y).div_int(2);
    const bool crossed = lc_alpha_ < 0 ? ego.y > line : ego.y < line;
    const VehicleObs host = to_obs(params_, ego, in.ego_kappa);
    if ((trigger || in.abort_change) && !crossed &&
        can_stop_behind(params_, host, pick(in.objects, sc.leader_index))) {
      state_ = LcState::kAbort;
    } else if (abs(ego.y - target_y) < params_.lc_done_tol) {
      state_ = LcState::kLaneKeeping;
      lc_alpha_ = 0;
      hold_left_ = params_.lc_hold_cycles;  // settle in the new lane before another change
      no_room_side_ = 0;
    }
  } else if (state_ == LcState::kAbort) {
    if (abs(ego.y - lane_centre(params_, origin_lane_)) < params_.lc_done_tol) {
      state_ = LcState::kLaneKeeping;
      lc_alpha_ = 0;
    }
  }
}

// The sliced solve: start on cycle 0, one slice per cycle, apply after kCyclesPerSolve (a lane
// change starts when the applied equilibrium changes lane and a change is allowed).
void Decider::run_game(const Inputs& in, const Scene& sc, int ref_lane, SideChoice side, bool allow_change) {
  const vehicle::State& ego = in.ego;
  if (cycle_ == 0) {
    const int lane_now = state_ == LcState::kLaneKeeping ? current_lane(ego, ref_lane) : origin_lane_;
    const Scene sc_now = lane_now == ref_lane ? sc : interpret_scene(params_, ego, lane_now, in.objects);
    solve_side_ = side.side;
    solve_free_ = state_ == LcState::kLaneKeeping && allow_change;
    solver_.start(build_situation(in, sc_now, lane_now, side, allow_change));
  }
  solver_.run_slice();
  ++cycle_;
  if (cycle_ < kCyclesPerSolve) {
    return;
  }
  cycle_ = 0;
  const GameResult& res = solver_.result();
  a_x_ = res.hv_ax;
  last_kind_ = res.kind;
  if (solve_free_) {
    no_room_side_ = res.reason && !res.room ? solve_side_ : int8_t{0};
  }
  if (state_ == LcState::kLaneKeeping && res.alpha != 0 && allow_change) {
    const int lane_now = current_lane(ego, ref_lane);
    const int target = lane_now + (res.alpha < 0 ? 1 : -1);
    if (target >= 0 && target < params_.lanes.count) {
      state_ = LcState::kLaneChange;
      lc_alpha_ = res.alpha;
      origin_lane_ = static_cast<int8_t>(lane_now);
      target_lane_ = static_cast<int8_t>(target);
      lc_cycles_ = 0;
    }
  }
}

Situation Decider::build_situation(const Inputs& in, const Scene& sc, int ref_lane, SideChoice side,
                                   bool allow_change) const {
  Situation s{};
  s.host = to_obs(params_, in.ego, in.ego_kappa);
  s.leader = pick(in.objects, sc.leader_index);
  const SideScene& ss = side.side < 0 ? sc.left : sc.right;
  s.neighbour = side.side == 0 ? pick(in.objects, -1) : pick(in.objects, ss.nv_index);
  s.nv_leader = side.side == 0 ? pick(in.objects, -1) : pick(in.objects, ss.nv_leader_index);
  s.lane_pace = side.side == 0 ? pick(in.objects, -1) : pick(in.objects, ss.pace_index);
  s.y_lane = lane_centre(params_, ref_lane);
  s.alpha_side = side.side;
  s.return_right = side.return_right && state_ == LcState::kLaneKeeping;
  s.leader_side = leader_side_;
  s.patient = patient();
  if (state_ == LcState::kLaneChange) {
    s.alpha_fixed = true;
    s.fixed_alpha = lc_alpha_;
    s.lc_elapsed = kCycle.mul_int(lc_cycles_);
    s.leader_may_change = leader_may_change(params_, ref_lane, s.leader, in.objects);
  } else {
    s.alpha_fixed = state_ == LcState::kAbort || !allow_change;
    s.fixed_alpha = 0;
  }
  return s;
}

// Y_N: the target lane's centre in a change, the origin lane's in an abort, else the host's lane.
Meters Decider::target_y(const vehicle::State& ego, int ref_lane) const {
  switch (state_) {
    case LcState::kLaneChange:
      return lane_centre(params_, target_lane_);
    case LcState::kAbort:
      return lane_centre(params_, origin_lane_);
    default:
      return lane_centre(params_, current_lane(ego, ref_lane));
  }
}

void Decider::resume_change(int8_t alpha, int origin_lane) {
  const int target = origin_lane + (alpha < 0 ? 1 : -1);
  if (state_ != LcState::kLaneKeeping || alpha == 0 || origin_lane < 0 ||
      origin_lane >= params_.lanes.count || target < 0 || target >= params_.lanes.count) {
    return;
  }
  state_ = LcState::kLaneChange;
  lc_alpha_ = alpha;
  origin_lane_ = static_cast<int8_t>(origin_lane);
  target_lane_ = static_cast<int8_t>(target);
  lc_cycles_ = kElapsedMax;  // the car is already on its way across: no start delay
}

Outputs Decider::step(const Inputs& in) {
  if (cycle_ == 0) {
    take_lanes(in.lanes);
    take_speed_limit(in.speed_limit);
  }
  const int ref_lane = reference_lane(in.ego);
  const Scene sc = interpret_scene(params_, in.ego, ref_lane, in.objects);
  track_leader_side(in, ref_lane, sc);
  const VehicleObs host = to_obs(params_, in.ego, in.ego_kappa);  // once a cycle
  track_patience(in, host, sc);
  const SideChoice side = change_side(in, host, ref_lane, sc);
  const SideScene& ss = side.side < 0 ? sc.left : sc.right;
  const VehicleObs nv = side.side == 0 ? pick(in.objects, -1) : pick(in.objects, ss.nv_index);
  const Q16 risk = apf_risk(params_, host, nv);
  const bool trigger = nv.valid && risk > params_.apf_y_sf;  // Eq. 25

  if (hold_left_ > 0) {
    --hold_left_;
  }
  if (state_ == LcState::kLaneChange && lc_cycles_ < kElapsedMax) {
    ++lc_cycles_;
  }
  if (trigger && state_ == LcState::kLaneKeeping) {
    no_room_side_ = side.side;  // the neighbour there leaves no room now: the other side next
  }
  follow_change(in, sc, trigger);
  const bool allow_change = !in.lane_change_inhibited && !trigger && hold_left_ == 0;
  run_game(in, sc, ref_lane, side, allow_change);

  Outputs out{};
  out.y_target = target_y(in.ego, ref_lane);
  out.a_x = a_x_;
  out.alpha = state_ == LcState::kLaneChange ? lc_alpha_ : int8_t{0};
  out.lc_state = static_cast<uint8_t>(state_);
  out.apf_risk = risk;
  out.trigger = trigger;
  out.solution = last_kind_;
  return out;
}

}  // namespace hlad::decision
