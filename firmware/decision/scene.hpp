// Scene interpretation (docs/model.md, "Game"): which vehicles of the object list play the game or
// enter its costs, per lane-change side: the host's leader in the reference lane, the neighbour
// (NV) in the target lane and the NV's leader.
#pragma once

#include <cstdint>

#include "firmware/decision/params.hpp"
#include "firmware/decision/vehicle_obs.hpp"
#include "firmware/road/lanes.hpp"
#include "firmware/vehicle/vehicle_model.hpp"

namespace hlad::decision {

// The host as a vehicle of the scene: its state with the default footprint and aggressiveness kappa.
inline VehicleObs to_obs(const Params& p, const vehicle::State& s, Q16 kappa) {
  return VehicleObs{
      true, s.x, s.y, s.v_x, s.yaw, kappa, p.default_length, p.default_width, 0, MetersPerSecond::zero()};
}

struct SideScene {
  // NV: nearest (|dx|) target-lane vehicle whose rear bumper is behind the host's front bumper
  // (behind or alongside); index into the object list, -1: none.
  int8_t nv_index;
  // The NV's leader (nearest ahead of the NV); with no NV, the target-lane leader (the nearest
  // vehicle entirely ahead of the host). -1: none.
  int8_t nv_leader_index;
  // The lane's pace: the slowest vehicle bound for the target lane (its centre there at the
  // horizon's end) ahead of that first one within the reason's range of the host (leader_in_range);
  // with the first one it sets the lane's offer (lane_offer). -1: none.
  int8_t pace_index;
};
struct Scene {
  int8_t lane;          // reference lane index (0 = rightmost), -1 if off the lanes
  int8_t leader_index;  // -1: none
  SideScene left, right;
};

// The road's lanes as the decision's parameters hold them.
inline int lane_of(const Params& p, Meters y) {
  return road::lane_of(p.lanes, y);
}
inline Meters lane_centre(const Params& p, int lane) {
  return road::lane_centre(p.lanes, lane);
}

// Where a vehicle's centre is t after now (docs/model.md, "Lateral speed of the tracks"): it
// moves at its lateral speed until the next lane centre in that direction, where a lane change
// ends; off the lanes, or beyond the outermost centre, it keeps its Y.
Meters predicted_y(const Params& p, const VehicleObs& o, Seconds t);
// The same path with its lane found once (GameSolver::start: six samples a vehicle):
// predicted_y(p, o, t) = lateral_at(lateral_path(p, o), t).
struct LateralPath {
  Meters y;
  MetersPerSecond v_y;  // zero: it keeps its Y
  Meters end;           // the next lane centre in the direction of motion
};
LateralPath lateral_path(const Params& p, const VehicleObs& o);
inline Meters lateral_at(const LateralPath& l, Seconds t) {
  if (l.v_y == MetersPerSecond::zero()) {
    return l.y;
  }
  const Meters moved = l.y + l.v_y * t;
  return l.v_y > MetersPerSecond::zero() ? min(moved, l.end) : max(moved, l.end);
}

// The lanes a vehicle counts in (bit l: lane l): the lane of its centre, and every lane where its
// footprint, now or on its way within the prediction horizon, would overlap a car of the default
// size at the lane's centre (the game's overlap window): a car changing lanes is in both lanes.
// Empty when the vehicle is invalid or off the lanes.
uint16_t lanes_of(const Params& p, const VehicleObs& o);

Scene interpret_scene(const Params& p, const vehicle::State& ego, int ref_lane,
                      const VehicleObs (&objects)[kMaxObjects]);

// The lane-change reason (docs/model.md, "Decision rules"): the origin-lane leader holds the host
// back: it drives at v_max - lc_reason_dv or slower, and its bumper gap is within what the host at
// v_max would close in lc_reason_time plus a following time gap at the leader's speed,
// (v_max - v_leader) * lc_reason_time + v_leader * lc_reason_headway. No leader: no reason.
bool leader_holds_back(const Params& p, const VehicleObs& host, const VehicleObs& leader);
// Patience (docs/model.md, "Decision rules"): the leader is within the reason's range and drives at
// v_max - lc_patience_dv or slower; the decider times how long the same track keeps to it.
bool leader_tries_patience(const Params& p, const VehicleObs& host, const VehicleObs& leader);
// The reason with patience: leader_holds_back, or `patient` (the same leader has kept to
// leader_tries_patience for lc_patience_time) and leader_tries_patience now.
bool leader_reason(const Params& p, const VehicleObs& host, const VehicleObs& leader, bool patient);
// The gain on the leader a lane must offer for the reason: lc_patience_dv when patient, else lc_reason_dv.
MetersPerSecond reason_gain(const Params& p, bool patient);
// The leader's range alone (that bumper gap, whatever the leader's speed): beyond it the leader does
// not yet enter the host's cost (docs/model.md, "Decision rules", "The leader's range").
bool leader_in_range(const Params& p, const VehicleObs& host, const VehicleObs& leader);
// Whether the host's leader may start a change of its own: the nearest vehicle ahead of it whose
// centre is in lane `lane` holds it back by the same rule (leader_holds_back from its place).
bool leader_may_change(const Params& p, int lane, const VehicleObs& leader,
                       const VehicleObs (&objects)[kMaxObjects]);
// The speed a lane offers the host: that of the lane's first vehicle ahead (the NV's leader, or the
// target-lane leader without an NV) when it is within the reason's range (leader_in_range), whatever
// its speed, at most v_max; else v_max (docs/model.md, "Decision rules").
MetersPerSecond lane_offer(const Params& p, const VehicleObs& host, const VehicleObs& lane_leader);
// The lane's offer from its first vehicle ahead and its pace (SideScene::pace_index): the slowest
// of the lane's vehicles within the reason's range, v_max when none is (docs/model.md, "Decision
// rules", "The lane's offer"). An invalid pace leaves the first vehicle's offer.
MetersPerSecond lane_offer(const Params& p, const VehicleObs& host, const VehicleObs& lane_leader,
                           const VehicleObs& lane_pace);

// The side lane (-1 left, +Y; +1 right; 0 none) the host's leader is changing lanes from or to: its
// centre lc_leave_offset or more towards that side from the reference lane's centre y_ref, or on that
// side moving towards y_ref at lc_leave_v_y or faster (docs/model.md, "Decision rules", "The lane a
// leader leaves").
int8_t leader_leaves(const Params& p, const VehicleObs& leader, Meters y_ref);
// The offer of the lane on `side` behind the host's leader: lane_offer, at most the leader's speed
// when leader_side (the side the decider found the leader changing from, leader_leaves, or held for
// lc_leave_hold after) is that side: a car pulling out is held back in the lane it leaves and
// accelerates in its new one; one moving over will drive in the other.
MetersPerSecond side_offer(const Params& p, const VehicleObs& host, const VehicleObs& leader, int leader_side,
                           int side, const VehicleObs& lane_leader, const VehicleObs& lane_pace);

}  // namespace hlad::decision
