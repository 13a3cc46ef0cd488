#include "firmware/decision/side_choice.hpp"

namespace hlad::decision {

SideChoice choose_side(const Params& p, const VehicleObs& host, int ref_lane, const Scene& sc,
                       const VehicleObs (&objects)[kMaxObjects], int8_t no_room_side, int8_t leader_side,
                       bool patient) {
  const bool left = ref_lane >= 0 && ref_lane + 1 < p.lanes.count;
  const bool right = ref_lane >= 1 && ref_lane < p.lanes.count;
  if (!left && !right) {
    return SideChoice{0, false};
  }
  const int8_t first = left ? int8_t{-1} : int8_t{1};
  const VehicleObs leader = pick(objects, sc.leader_index);
  const VehicleObs left_lead = pick(objects, sc.left.nv_leader_index);
  const VehicleObs right_lead = pick(objects, sc.right.nv_leader_index);
  if (leader_reason(p, host, leader, patient)) {
    // The gain the reason asks of the leader (a smaller one does not pay): lc_reason_dv, or
    // lc_patience_dv once the leader has held the host back for lc_patience_time.
    const MetersPerSecond gain = reason_gain(p, patient);
    const MetersPerSecond v_lead = max(leader.v_x, MetersPerSecond::zero());
    const VehicleObs left_pace = pick(objects, sc.left.pace_index);
    const VehicleObs right_pace = pick(objects, sc.right.pace_index);
    const bool gain_left =
        left && side_offer(p, host, leader, leader_side, -1, left_lead, left_pace) - v_lead >= gain;
    // keep_right: no pass on the right (the rule of right-hand traffic that asks to keep right)
    const bool gain_right =
        !p.keep_right && right &&
        side_offer(p, host, leader, leader_side, 1, right_lead, right_pace) - v_lead >= gain;
    if (gain_left && !(gain_right && no_room_side < 0)) {
      return SideChoice{-1, false};
    }
    return SideChoice{gain_right ? int8_t{1} : first, false};
  }
  if (p.keep_right && right && !leader_holds_back(p, host, right_lead)) {
    return SideChoice{1, true};
  }
  return SideChoice{first, false};
}

}  // namespace hlad::decision
