// The abort rule's kinematic check (docs/model.md, "Decision rules"): can the host still stop
// behind the origin-lane leader? Used by the state machine: an abort is taken only while it can.
#pragma once

#include "firmware/decision/params.hpp"
#include "firmware/decision/vehicle_obs.hpp"

namespace hlad::decision {

// true when the host can still stop behind the origin-lane leader: no leader, not closing, or the
// bumper gap exceeds v_c * abort_t_react + v_c^2 / (2 abort_decel) + abort_margin, v_c the closing
// speed (leader at constant speed).
bool can_stop_behind(const Params& p, const VehicleObs& host, const VehicleObs& leader);
// Its kernel on a bumper gap and a closing speed (no division).
bool stop_check(const Params& p, Meters gap, MetersPerSecond closing);

}  // namespace hlad::decision
