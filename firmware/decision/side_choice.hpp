// The lane-change side on a road of N lanes, chosen before the game so that the game keeps its
// size: one side's rows and that side's NV (docs/model.md, "Decision rules").
#pragma once

#include <cstdint>

#include "firmware/decision/params.hpp"
#include "firmware/decision/scene.hpp"
#include "firmware/decision/vehicle_obs.hpp"

namespace hlad::decision {

struct SideChoice {
  int8_t side;        // -1 left, +1 right, 0 none (a one-lane road)
  bool return_right;  // the keep-right return is the reason (side = +1)
};

// From lane ref_lane (off the lanes: no side) of p.lanes.count lanes. Held back by its leader, the
// host passes on the left where the left lane gains lc_reason_dv on that leader (its own first
// vehicle ahead does not hold the host back as much); without keep_right also on the right where
// the right lane gains (no_room_side, the side whose last solve found a reason but no room, 0:
// none, gives way to the other when both gain); else on the side that exists, left first. Not held
// back: with keep_right, the right lane when its first vehicle ahead would not hold the host back
// (the return), else the side that exists, left first. leader_side: the side lane the leader is
// changing from or to (side_offer; 0: none), whose offer is at most the leader's speed.
SideChoice choose_side(const Params& p, const VehicleObs& host, int ref_lane, const Scene& sc,
                       const VehicleObs (&objects)[kMaxObjects], int8_t no_room_side, int8_t leader_side = 0,
                       bool patient = false);

}  // namespace hlad::decision
