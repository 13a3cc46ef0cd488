// The safe-gap rule (docs/model.md, "Safe-gap rule"): RSS-style longitudinal room between two
// vehicles in one lane (Shalev-Shwartz et al. 2017): the vehicle behind, after its reaction time
// and braking, must still stop behind the one ahead braking, with gap_min left.
#pragma once

#include "firmware/decision/params.hpp"

namespace hlad::decision {

// The bumper gap the rear vehicle needs: max(gap_min, v_r t_react + v_r^2/(2 b_r) - v_f^2/(2 b_f)),
// speeds below 0 taken as 0.
Meters safe_gap(const Params& p, MetersPerSecond v_rear, MetersPerSecond v_front);

// The highest speed of a rear vehicle at bumper gap `gap` behind one at v_front whose stopping
// distance difference leaves gap_min: v t_react + v^2/(2 b_r) - v_f^2/(2 b_f) + gap_min <= gap (the
// safe gap with gap_min added rather than as a floor, so the speed is continuous in the gap); 0 if none.
// Once a solve: built for size.
[[gnu::cold]] MetersPerSecond safe_speed(const Params& p, Meters gap, MetersPerSecond v_front);

// The time-gap rule (docs/model.md, "Decision rules"): a follower at bumper gap `gap` and speed v_rear
// behind a leader at v_front keeps its time gap when gap + (v_front - v_rear) follow_restore_time >=
// gap_min + follow_time_gap v_rear (inside the time gap it is opening fast enough), speeds below 0
// taken as 0.
// At most 13 calls a solve: built for size.
[[gnu::cold]] bool keeps_time_gap(const Params& p, Meters gap, MetersPerSecond v_rear,
                                  MetersPerSecond v_front);

// Two vehicles of one lane at centre positions x_a, x_b with their speeds and the sum of their
// half lengths: true when the one behind has its safe gap to the one ahead.
bool gap_safe(const Params& p, Meters x_a, MetersPerSecond v_a, Meters x_b, MetersPerSecond v_b,
              Meters half_lengths);

}  // namespace hlad::decision
