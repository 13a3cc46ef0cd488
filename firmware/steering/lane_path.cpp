// The near point's minimum-jerk path at a lane change (see lane_path.hpp).
#include "firmware/steering/lane_path.hpp"

namespace hlad::steering {

Q30 min_jerk(Q30 u) {
  if (u <= Q30::zero()) return Q30::zero();
  if (u >= Q30::one()) return Q30::one();
  // Horner, u^3 (10 + u (-15 + 6u)): the bracket is within [-15, 10] (Q30 in int64); each product
  // with u uses u in Q28 so that it stays below 2^63.
  const int64_t ur = u.raw();
  const int64_t u28 = ur >> 2;
  const int64_t inner = -(15LL << 30) + 6 * ur;               // -15 + 6u
  const int64_t poly = (10LL << 30) + ((inner * u28) >> 28);  // 10 + u(-15 + 6u), in [1, 10]
  const int64_t u3 = (((ur * ur) >> 30) * ur) >> 30;          // u^3
  const int64_t s = (poly * (u3 >> 2)) >> 28;
  return Q30::from_raw(static_cast<int32_t>(s < 0 ? 0 : (s > (1LL << 30) ? (1LL << 30) : s)));
}

Meters LanePath::step(Meters goal, bool immediate) {
  if (!started_ || immediate) {  // after a reset (no transition to replay), or told to jump
    started_ = true;
    from_ = goal;
    goal_ = goal;
    y_ = goal;
    k_ = 0;
    n_ = 0;
    return y_;
  }
  if (goal != goal_) {
    from_ = y_;
    goal_ = goal;
    k_ = 0;
    // n = full_cycles * |goal - from| / lane_width, at most 2 lane widths' worth (an abort from
    // beyond the target never needs more); a non-positive width counts as one raw step.
    const int64_t width = params_.lane_width.raw() > 0 ? params_.lane_width.raw() : 1;
    const int64_t gap = abs(goal_ - from_).raw();
    const int64_t dist = gap < 2 * width ? gap : 2 * width;
    n_ = static_cast<uint32_t>((static_cast<int64_t>(params_.full_cycles) * dist + width / 2) / width);
  }
  if (k_ >= n_) {
    y_ = goal_;
    return y_;
  }
  ++k_;
  const Q30 u = Q30::from_raw(static_cast<int32_t>((static_cast<int64_t>(k_) << 30) / n_));
  const Q30 s = min_jerk(u);
  const int64_t delta = (static_cast<int64_t>((goal_ - from_).raw()) * s.raw()) >> 30;
  y_ = from_ + Meters::from_raw(static_cast<int32_t>(delta));
  return y_;
}

}  // namespace hlad::steering
