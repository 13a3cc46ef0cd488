// The signal formats of the core, each stated once: the range it must hold and its Q format.
// Every quantity is SI (ISO 8855 axes: X forward, Y left, yaw counter-clockwise positive).
#pragma once

#include "firmware/fixed/fixed.hpp"

namespace hlad {

// Q15.16, range +-32768, step 1.5e-5. Positions (the scenarios span about -150..+250 m),
// speeds (0..40 m/s), accelerations (+-10 m/s^2), times (0..600 s), gains, costs.
using Q16 = Fixed<int32_t, 16>;
using Meters = Q16;
using MetersPerSecond = Q16;
using MetersPerSecond2 = Q16;
using Seconds = Q16;

// Q7.24, range +-128, step 6e-8. Angles (yaw wraps in +-pi, steering +-0.5 rad), yaw rates
// (+-2 rad/s) and angular rates; the extra fraction bits keep yaw integration drift below 1e-6 rad.
using Q24 = Fixed<int32_t, 24>;
using Radians = Q24;
using RadiansPerSecond = Q24;
// Step sizes and horizons, 0..127 s: 0.01 s in Q16 would be 0.05 % short and bias every
// integration, in Q24 it is exact to 2e-6 %.
using Period = Q24;

// Q1.30, range +-2, step 9.3e-10. Unit-range results: sin, cos, ratios in [-1, 1].
using Q30 = Fixed<int32_t, 30>;
using UnitInterval = Q30;

// Q1.14 in 16 bits, range [-2, 2), step 6.1e-5. Stored tables in flash, e.g. kappa in [0, 1].
using Q14s = Fixed<int16_t, 14>;

}  // namespace hlad
