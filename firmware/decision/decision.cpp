// The decision state machine and its 10 Hz sliced game (SPEC 4-5).
//   lane keeping --(equilibrium alpha != 0, trigger quiet, not inhibited)--> lane change
//   lane change  --(trigger fires, host centre not across the lane line, and the host can still
//                   stop behind the origin-lane leader)--> abort (SPEC 4 [choice], refined)
//   lane change  --(|Y - Y_target| < lc_done_tol)--> lane keeping in the target lane
//   abort        --(|Y - Y_origin| < lc_done_tol)--> lane keeping in the origin lane
// A started change is kept otherwise; the game keeps running for its a_x (alpha fixed, the trigger
// exclusion off for it, the overlap exclusion on).
// The refinement [choice]: an abort brings the host back behind the origin-lane leader, so it is
// taken only while the host can still stop there (can_stop_behind: bumper gap > v_c t_react +
// v_c^2 / (2 b) + margin, v_c the closing speed, b = abort_decel, t_react = abort_t_react, the
// decision period plus the jerk-limited brake ramp). Otherwise the change completes and the
// longitudinal game resolves the conflict with the neighbour (the NV takes the host as its leader).
#include "firmware/decision/decision.hpp"

namespace hlad::decision {

bool stop_check(const Params& p, Meters gap, MetersPerSecond closing) {
  if (closing <= MetersPerSecond::zero()) {
    return gap > Meters::zero();
  }
  // v_c <= v_phys_max = 40 m/s; 2 b (gap - v_c t - m) > v_c^2 in int64 raw Q16 (no division).
  const MetersPerSecond vc = min(closing, MetersPerSecond::from_int(40));
  const int64_t rest = static_cast<int64_t>(gap.raw()) - (vc * p.abort_t_react).raw() - p.abort_margin.raw();
  if (rest <= 0) {
    return false;
  }
  const int64_t lhs = (2 * static_cast<int64_t>(p.abort_decel.raw()) * rest) >> 16;
  const int64_t rhs = (static_cast<int64_t>(vc.raw()) * vc.raw()) >> 16;
  return lhs > rhs;
}

bool can_stop_behind(const Params& p, const VehicleObs& host, const VehicleObs& leader) {
  if (!leader.valid) {
    return true;
  }
  const Meters half_l = ((host.length > Meters::zero() ? host.length : p.default_length) +
                         (leader.length > Meters::zero() ? leader.length : p.default_length)).div_int(2);
  return stop_check(p, leader.x - host.x - half_l, host.v_x - leader.v_x);  // bumper gap
}

namespace {

VehicleObs to_obs(const Params& p, const vehicle::State& s, Q16 kappa) {
  return VehicleObs{true, s.x, s.y, s.v_x, s.yaw, kappa, p.default_length, p.default_width, 0};
}

VehicleObs pick(const VehicleObs (&objects)[kMaxObjects], int index) {
  if (index < 0 || index >= kMaxObjects) {
    VehicleObs none{};
    none.valid = false;
    return none;
  }
  return objects[index];
}

}  // namespace

void Decider::configure(const Params& p) {
  params_ = p;
  solver_.configure(p);
  configured_ = true;
  reset();
}

void Decider::reset() {
  solver_.configure(params_);
  state_ = LcState::kLaneKeeping;
  lc_alpha_ = 0;
  origin_lane_ = -1;
  target_lane_ = -1;
  cycle_ = 0;
  a_x_ = MetersPerSecond2::zero();  // until the first solve completes (100 ms): no demand
  last_kind_ = SolutionKind::kNone;
}

Situation Decider::build_situation(const Inputs& in, const Scene& sc, int ref_lane, int8_t side,
                                   bool allow_change) const {
  Situation s{};
  s.host = to_obs(params_, in.ego, in.ego_kappa);
  s.leader = pick(in.objects, sc.leader_index);
  const SideScene& ss = side < 0 ? sc.left : sc.right;
  s.neighbour = side == 0 ? pick(in.objects, -1) : pick(in.objects, ss.nv_index);
  s.nv_leader = side == 0 ? pick(in.objects, -1) : pick(in.objects, ss.nv_leader_index);
  s.y_lane = lane_centre(params_, ref_lane);
  s.alpha_side = side;
  if (state_ == LcState::kLaneChange) {
    s.alpha_fixed = true;
    s.fixed_alpha = lc_alpha_;
  } else {
    s.alpha_fixed = state_ == LcState::kAbort || !allow_change;
    s.fixed_alpha = 0;
  }
  return s;
}

Outputs Decider::step(const Inputs& in) {
  const vehicle::State& ego = in.ego;
  int ref_lane = state_ == LcState::kLaneKeeping ? lane_of(params_, ego.y) : origin_lane_;
  if (ref_lane < 0) {  // off the lanes: the nearest one
    ref_lane = ego.y < params_.right_lane_centre ? 0 : params_.lane_count - 1;
  }
  const Scene sc = interpret_scene(params_, ego, ref_lane, in.objects);
  // The lane-change side: the one in progress, else the first that stays on the road (left first).
  int8_t side = 0;
  if (state_ != LcState::kLaneKeeping) {
    side = lc_alpha_;
  } else if (ref_lane + 1 < params_.lane_count) {
    side = -1;
  } else if (ref_lane - 1 >= 0) {
    side = 1;
  }
  const VehicleObs host = to_obs(params_, ego, in.ego_kappa);
  const SideScene& ss = side < 0 ? sc.left : sc.right;
  const VehicleObs nv = side == 0 ? pick(in.objects, -1) : pick(in.objects, ss.nv_index);
  const Q16 risk = apf_risk(params_, host, nv);
  const bool trigger = nv.valid && risk > params_.apf_y_sf;  // Eq. 25

  // Per-cycle transitions of a change in progress.
  if (state_ == LcState::kLaneChange) {
    const Meters target_y = lane_centre(params_, target_lane_);
    const Meters line = (lane_centre(params_, origin_lane_) + target_y).div_int(2);
    const bool crossed = lc_alpha_ < 0 ? ego.y > line : ego.y < line;
    if (trigger && !crossed && can_stop_behind(params_, host, pick(in.objects, sc.leader_index))) {
      state_ = LcState::kAbort;
    } else if (abs(ego.y - target_y) < params_.lc_done_tol) {
      state_ = LcState::kLaneKeeping;
      lc_alpha_ = 0;
    }
  } else if (state_ == LcState::kAbort) {
    if (abs(ego.y - lane_centre(params_, origin_lane_)) < params_.lc_done_tol) {
      state_ = LcState::kLaneKeeping;
      lc_alpha_ = 0;
    }
  }

  // The sliced solve: start on cycle 0, one slice per cycle, apply after kCyclesPerSolve.
  const bool allow_change = !in.lane_change_inhibited && !trigger;
  if (cycle_ == 0) {
    const int lane_now = state_ == LcState::kLaneKeeping
                             ? (lane_of(params_, ego.y) < 0 ? ref_lane : lane_of(params_, ego.y))
                             : origin_lane_;
    const Scene sc_now = lane_now == ref_lane ? sc : interpret_scene(params_, ego, lane_now, in.objects);
    solver_.start(build_situation(in, sc_now, lane_now, state_ == LcState::kLaneKeeping ? side : lc_alpha_,
                                  allow_change));
  }
  solver_.run_slice();
  ++cycle_;
  if (cycle_ >= kCyclesPerSolve) {
    cycle_ = 0;
    const GameResult& res = solver_.result();
    a_x_ = res.hv_ax;
    last_kind_ = res.kind;
    if (state_ == LcState::kLaneKeeping && res.alpha != 0 && allow_change) {
      const int lane_now = lane_of(params_, ego.y) < 0 ? ref_lane : lane_of(params_, ego.y);
      const int target = lane_now + (res.alpha < 0 ? 1 : -1);
      if (target >= 0 && target < params_.lane_count) {
        state_ = LcState::kLaneChange;
        lc_alpha_ = res.alpha;
        origin_lane_ = static_cast<int8_t>(lane_now);
        target_lane_ = static_cast<int8_t>(target);
      }
    }
  }

  Outputs out{};
  switch (state_) {
    case LcState::kLaneChange:
      out.y_target = lane_centre(params_, target_lane_);
      break;
    case LcState::kAbort:
      out.y_target = lane_centre(params_, origin_lane_);
      break;
    default:
      out.y_target = lane_centre(params_, lane_of(params_, ego.y) < 0 ? ref_lane : lane_of(params_, ego.y));
      break;
  }
  out.a_x = a_x_;
  out.alpha = state_ == LcState::kLaneChange ? lc_alpha_ : int8_t{0};
  out.lc_state = static_cast<uint8_t>(state_);
  out.apf_risk = risk;
  out.trigger = trigger;
  out.solution = last_kind_;
  return out;
}

}  // namespace hlad::decision
