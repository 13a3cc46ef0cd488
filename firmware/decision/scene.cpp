// Scene interpretation: the leader, and per side the NV and the NV's leader.
//
// Roles (paper Sec. II: "after finishing the lane-change, the black bus is the LV"): a target-lane
// vehicle entirely ahead of the host (its rear bumper at or ahead of the host's front bumper) is
// the host's leader after the change (LV), not the conflict vehicle; the NV of Eq. 32-35 and the
// game is the nearest target-lane vehicle that is not entirely ahead (behind or alongside).
// Otherwise a faster vehicle that passed the host keeps Eq. 35's zeta term (v_host - v_nv < 0) on
// every lane-change row and the host never changes into the free gap behind it.
#include "firmware/decision/scene.hpp"

namespace hlad::decision {
namespace {

// The nearest vehicle ahead of the host in the reference lane, -1: none.
bool in_lane(uint16_t lanes, int lane) {
  return lane >= 0 && lane < 16 && ((static_cast<uint32_t>(lanes) >> static_cast<uint32_t>(lane)) & 1U) != 0U;
}

int8_t find_leader(const vehicle::State& ego, int ref_lane, const VehicleObs (&objects)[kMaxObjects],
                   const uint16_t (&lanes)[kMaxObjects]) {
  int8_t leader = -1;
  for (int i = 0; i < kMaxObjects; ++i) {  // bounded
    if (in_lane(lanes[i], ref_lane) && objects[i].x > ego.x &&
        (leader < 0 || objects[i].x < objects[leader].x)) {
      leader = static_cast<int8_t>(i);
    }
  }
  return leader;
}

// Whether a vehicle drives in `lane` at the horizon's end: where its lateral motion takes it (a
// vehicle leaving the lane does not hold it back; one moving in does).
bool bound_for(const Params& p, const VehicleObs& o, int lane) {
  const Seconds horizon = fixed_cast<Seconds>(kSampleDt.mul_int(kHorizonSamples));
  return o.valid && lane_of(p, predicted_y(p, o, horizon)) == lane;
}

// The slowest vehicle bound for `lane` ahead of its first vehicle `first` within the reason's
// range of the host: the lane's pace (a car slower than the first one further ahead holds the
// lane back).
int8_t find_pace(const Params& p, const vehicle::State& ego, int8_t first,
                 const VehicleObs (&objects)[kMaxObjects], int lane) {
  if (first < 0) {
    return -1;
  }
  const VehicleObs host = to_obs(p, ego, Q16::zero());
  int8_t pace = -1;
  for (int i = 0; i < kMaxObjects; ++i) {  // bounded
    if (i == first || !bound_for(p, objects[i], lane) || objects[i].x <= objects[first].x ||
        !leader_in_range(p, host, objects[i])) {
      continue;
    }
    if (pace < 0 || objects[i].v_x < objects[pace].v_x) {
      pace = static_cast<int8_t>(i);
    }
  }
  return pace;
}

// The NV and its leader in `lane` (the target lane of one side).
SideScene find_side(const Params& p, const vehicle::State& ego, int lane,
                    const VehicleObs (&objects)[kMaxObjects], const uint16_t (&lanes)[kMaxObjects]) {
  SideScene ss{-1, -1, -1};
  const Meters host_front = ego.x + p.default_length.div_int(2);
  int8_t lv_index = -1;                    // the target-lane leader: the nearest vehicle entirely ahead
  for (int i = 0; i < kMaxObjects; ++i) {  // bounded
    if (!in_lane(lanes[i], lane)) {
      continue;
    }
    if (objects[i].x - length_of(p, objects[i]).div_int(2) >= host_front) {
      if (lv_index < 0 || objects[i].x < objects[lv_index].x) {
        lv_index = static_cast<int8_t>(i);
      }
    } else if (ss.nv_index < 0 || abs(objects[i].x - ego.x) < abs(objects[ss.nv_index].x - ego.x)) {
      ss.nv_index = static_cast<int8_t>(i);  // NV: closest longitudinally, behind or alongside
    }
  }
  if (ss.nv_index < 0) {
    // No NV: the game has one column and no Gamma_slat vehicle term; the target-lane leader
    // still enters the lane-change rows' overlap exclusion through the nv_leader slot.
    ss.nv_leader_index = lv_index;
    ss.pace_index = find_pace(p, ego, ss.nv_leader_index, objects, lane);
    return ss;
  }
  const Meters x_nv = objects[ss.nv_index].x;
  for (int i = 0; i < kMaxObjects; ++i) {  // the NV's leader (the target-lane leader or nearer)
    if (in_lane(lanes[i], lane) && i != ss.nv_index && objects[i].x > x_nv &&
        (ss.nv_leader_index < 0 || objects[i].x < objects[ss.nv_leader_index].x)) {
      ss.nv_leader_index = static_cast<int8_t>(i);
    }
  }
  ss.pace_index = find_pace(p, ego, ss.nv_leader_index, objects, lane);
  return ss;
}

}  // namespace

LateralPath lateral_path(const Params& p, const VehicleObs& o) {
  const int lane = lane_of(p, o.y);
  if (lane < 0 || o.v_y == MetersPerSecond::zero()) {
    return LateralPath{o.y, MetersPerSecond::zero(), o.y};
  }
  const Meters centre = lane_centre(p, lane);
  Meters end = o.y;  // as in predicted_y
  if (o.v_y > MetersPerSecond::zero()) {
    end = centre > o.y ? centre : (lane + 1 < p.lanes.count ? lane_centre(p, lane + 1) : o.y);
  } else {
    end = centre < o.y ? centre : (lane > 0 ? lane_centre(p, lane - 1) : o.y);
  }
  return LateralPath{o.y, o.v_y, end};
}

Meters predicted_y(const Params& p, const VehicleObs& o, Seconds t) {
  const int lane = lane_of(p, o.y);
  if (lane < 0 || o.v_y == MetersPerSecond::zero()) {
    return o.y;
  }
  const Meters centre = lane_centre(p, lane);
  Meters end = o.y;  // the next lane centre in the direction of motion
  if (o.v_y > MetersPerSecond::zero()) {
    end = centre > o.y ? centre : (lane + 1 < p.lanes.count ? lane_centre(p, lane + 1) : o.y);
  } else {
    end = centre < o.y ? centre : (lane > 0 ? lane_centre(p, lane - 1) : o.y);
  }
  const Meters moved = o.y + o.v_y * t;
  return o.v_y > MetersPerSecond::zero() ? min(moved, end) : max(moved, end);
}

uint16_t lanes_of(const Params& p, const VehicleObs& o) {
  if (!o.valid) {
    return 0;
  }
  const int centre_lane = lane_of(p, o.y);
  if (centre_lane < 0) {
    return 0;
  }
  const Meters y_end = predicted_y(p, o, fixed_cast<Seconds>(kSampleDt.mul_int(kHorizonSamples)));
  // The game's overlap window with a car of the default size at a lane's centre: closer than
  // this, the vehicle's footprint conflicts with a car driving in that lane.
  const Meters reach = (width_of(p, o) + p.default_width).div_int(2) + p.overlap_margin_y;
  const Meters lo = min(o.y, y_end) - reach;
  const Meters hi = max(o.y, y_end) + reach;
  uint16_t lanes = static_cast<uint16_t>(1U << static_cast<uint32_t>(centre_lane));
  for (int l = 0; l < p.lanes.count && l < 16; ++l) {  // bounded: the road's lanes
    const Meters c = lane_centre(p, l);
    if (c > lo && c < hi) {
      lanes = static_cast<uint16_t>(lanes | (1U << static_cast<uint32_t>(l)));
    }
  }
  return lanes;
}

Scene interpret_scene(const Params& p, const vehicle::State& ego, int ref_lane,
                      const VehicleObs (&objects)[kMaxObjects]) {
  Scene sc{static_cast<int8_t>(ref_lane), -1, {-1, -1, -1}, {-1, -1, -1}};
  uint16_t lanes[kMaxObjects];
  for (int i = 0; i < kMaxObjects; ++i) {
    lanes[i] = lanes_of(p, objects[i]);
  }
  sc.leader_index = find_leader(ego, ref_lane, objects, lanes);
  for (int side = 0; side < 2; ++side) {  // 0: left (+Y, lane + 1), 1: right
    const int lane = side == 0 ? ref_lane + 1 : ref_lane - 1;
    if (ref_lane >= 0 && lane >= 0 && lane < p.lanes.count) {
      (side == 0 ? sc.left : sc.right) = find_side(p, ego, lane, objects, lanes);
    }
  }
  return sc;
}

bool leader_in_range(const Params& p, const VehicleObs& host, const VehicleObs& leader) {
  if (!leader.valid) {
    return false;
  }
  const MetersPerSecond v_leader = max(leader.v_x, MetersPerSecond::zero());
  const MetersPerSecond deficit = p.v_max - v_leader;
  const Meters gap = leader.x - host.x - (length_of(p, host) + length_of(p, leader)).div_int(2);
  // what the host at v_max closes in lc_reason_time, or the gap at which it follows the leader
  return gap <= deficit * p.lc_reason_time + v_leader * p.lc_reason_headway;
}

bool leader_holds_back(const Params& p, const VehicleObs& host, const VehicleObs& leader) {
  return leader_in_range(p, host, leader) &&
         p.v_max - max(leader.v_x, MetersPerSecond::zero()) >= p.lc_reason_dv;
}

bool leader_tries_patience(const Params& p, const VehicleObs& host, const VehicleObs& leader) {
  return leader_in_range(p, host, leader) &&
         p.v_max - max(leader.v_x, MetersPerSecond::zero()) >= p.lc_patience_dv;
}

bool leader_reason(const Params& p, const VehicleObs& host, const VehicleObs& leader, bool patient) {
  return leader_holds_back(p, host, leader) || (patient && leader_tries_patience(p, host, leader));
}

MetersPerSecond reason_gain(const Params& p, bool patient) {
  return patient ? p.lc_patience_dv : p.lc_reason_dv;
}

bool leader_may_change(const Params& p, int lane, const VehicleObs& leader,
                       const VehicleObs (&objects)[kMaxObjects]) {
  if (!leader.valid) {
    return false;
  }
  int ahead = -1;
  for (int i = 0; i < kMaxObjects; ++i) {
    const VehicleObs& o = objects[i];
    if (o.valid && o.x > leader.x && lane_of(p, o.y) == lane && (ahead < 0 || o.x < objects[ahead].x)) {
      ahead = i;
    }
  }
  return ahead >= 0 && leader_holds_back(p, leader, objects[ahead]);
}

MetersPerSecond lane_offer(const Params& p, const VehicleObs& host, const VehicleObs& lane_leader) {
  return leader_in_range(p, host, lane_leader) ? clamp(lane_leader.v_x, MetersPerSecond::zero(), p.v_max)
                                               : p.v_max;
}

MetersPerSecond lane_offer(const Params& p, const VehicleObs& host, const VehicleObs& lane_leader,
                           const VehicleObs& lane_pace) {
  return min(lane_offer(p, host, lane_leader), lane_offer(p, host, lane_pace));
}

int8_t leader_leaves(const Params& p, const VehicleObs& leader, Meters y_ref) {
  if (!leader.valid) {
    return 0;
  }
  // Off y_ref towards the left (+Y) and the lateral speed towards y_ref from there; mirrored right.
  const Meters off = leader.y - y_ref;
  const Meters dist = abs(off);
  const MetersPerSecond towards = off > Meters::zero() ? -leader.v_y : leader.v_y;
  if (dist > Meters::zero() && (dist >= p.lc_leave_offset || towards >= p.lc_leave_v_y)) {
    return off > Meters::zero() ? int8_t{-1} : int8_t{1};
  }
  return 0;
}

MetersPerSecond side_offer(const Params& p, const VehicleObs& host, const VehicleObs& leader, int leader_side,
                           int side, const VehicleObs& lane_leader, const VehicleObs& lane_pace) {
  const MetersPerSecond offer = lane_offer(p, host, lane_leader, lane_pace);
  return leader.valid && side != 0 && leader_side == side
             ? min(offer, clamp(leader.v_x, MetersPerSecond::zero(), p.v_max))
             : offer;
}

}  // namespace hlad::decision
