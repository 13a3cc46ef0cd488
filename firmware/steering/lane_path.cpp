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

int64_t min_jerk_rate(Q30 u) {
  if (u <= Q30::zero() || u >= Q30::one()) return 0;
  const int64_t ur = u.raw();
  const int64_t a = (ur * ((1LL << 30) - ur)) >> 30;  // u (1 - u), in [0, 1/4]
  return 30 * ((a * a) >> 30);
}

int64_t min_jerk_acc(Q30 u) {
  if (u <= Q30::zero() || u >= Q30::one()) return 0;
  const int64_t one = 1LL << 30;
  const int64_t ur = u.raw();
  const int64_t a = (ur * (one - ur)) >> 30;  // u (1 - u), in [0, 1/4]
  const int64_t b = one - 2 * ur;             // 1 - 2u, in (-1, 1)
  return 60 * ((a * b) >> 30);
}

Radians LanePath::feedforward(MetersPerSecond v_x) const {
  if (!started_ || n_ == 0U || k_ >= n_ || (params_.ff_gain == 0 && params_.ff_damp == 0)) {
    return Radians::zero();
  }
  const Q30 u = Q30::from_raw(static_cast<int32_t>((static_cast<int64_t>(k_) << 30) / n_));
  const int64_t gap = (goal_ - from_).raw();
  // (goal - from) s''(u) and s'(u): the path's y'' (n dt)^2 and y' n dt, Q24 (<= 2 lane widths x
  // 5.78 and x 1.875: below 2^30).
  const int64_t ddy = (gap * min_jerk_acc(u)) >> 22;
  const int64_t dy = (gap * min_jerk_rate(u)) >> 22;
  // ff_gain (g L / dt^2, Q16, <= 4 x 2.8 / 1e-4 x 2^16 = 7.3e9) x ddy (Q24, <= 7.8e8) is Q40 and
  // below 2^63; over v^2 (Q16, >= v_min^2) Q24, over n^2: the curvature's angle (Eq. 3).
  // ff_damp (g g_3 / (tau_F dt), <= 4 x 2 / 0.6 / 0.01 = 1334, Q16) x dy (Q24) over v and n: the
  // far point's damping of the planned motion.
  const int64_t v = v_x.raw() > params_.v_min.raw() ? v_x.raw() : params_.v_min.raw();
  const int64_t v2 = (v * v) >> 16;
  const int64_t n1 = static_cast<int64_t>(n_);
  const int64_t curv = params_.ff_gain * ddy / (v2 > 0 ? v2 : 1) / (n1 * n1);
  const int64_t damp = params_.ff_damp * dy / (v > 0 ? v : 1) / n1;
  const int64_t d = curv + damp;
  const int64_t lim = params_.ff_max.raw();
  return Radians::from_raw(static_cast<int32_t>(d > lim ? lim : (d < -lim ? -lim : d)));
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
  // Y_N is the path lead_cycles ahead of the car's point k (the near point's preview on it).
  const uint32_t ahead = n_ - k_ < params_.lead_cycles ? n_ : k_ + params_.lead_cycles;
  const Q30 u = Q30::from_raw(static_cast<int32_t>((static_cast<int64_t>(ahead) << 30) / n_));
  const Q30 s = min_jerk(u);
  const int64_t delta = (static_cast<int64_t>((goal_ - from_).raw()) * s.raw()) >> 30;
  y_ = from_ + Meters::from_raw(static_cast<int32_t>(delta));
  return y_;
}

}  // namespace hlad::steering
