#include "firmware/decision/gap_rule.hpp"

#include "firmware/fixed/fixmath.hpp"

namespace hlad::decision {

Meters safe_gap(const Params& p, MetersPerSecond v_rear, MetersPerSecond v_front) {
  const MetersPerSecond vr = max(v_rear, MetersPerSecond::zero());
  const MetersPerSecond vf = max(v_front, MetersPerSecond::zero());
  // Speeds <= 40 m/s: the squares (<= 1600) and the distances stay inside Q16.
  const Meters need = vr * p.gap_t_react + vr * vr * p.gap_inv_2b_rear - vf * vf * p.gap_inv_2b_front;
  return max(need, p.gap_min);
}

MetersPerSecond safe_speed(const Params& p, Meters gap, MetersPerSecond v_front) {
  // Beyond 2000 m every speed up to 40 m/s is safe (t_react <= 5 s, decelerations >= 0.5 m/s^2);
  // the clamp keeps 4 c / (2 b_rear) inside Q16.
  const Meters g = min(gap, Meters::from_double(2000.0));
  const MetersPerSecond vf = max(v_front, MetersPerSecond::zero());
  // v t + v^2 / (2 b_r) = c with c = gap - gap_min + v_f^2 / (2 b_f): v = 2 c / (t + sqrt(t^2 + 4 c / (2
  // b_r)))
  const Meters c = g - p.gap_min + vf * vf * p.gap_inv_2b_front;
  if (c <= Meters::zero()) {
    return MetersPerSecond::zero();
  }
  const Q16 root = fx::sqrt(p.gap_t_react * p.gap_t_react + (p.gap_inv_2b_rear * c).mul_int(4));
  return div<MetersPerSecond>(c.mul_int(2), p.gap_t_react + root);
}

bool keeps_time_gap(const Params& p, Meters gap, MetersPerSecond v_rear, MetersPerSecond v_front) {
  const MetersPerSecond vr = max(v_rear, MetersPerSecond::zero());
  const MetersPerSecond vf = max(v_front, MetersPerSecond::zero());
  // gap + (v_f - v_r) T >= gap_min + t_gap v_r with one product less; gaps within the game's +-8192 m
  // and speeds <= 40 m/s keep every term inside Q16.
  return gap + vf * p.follow_restore_time >= p.gap_min + vr * (p.follow_restore_time + p.follow_time_gap);
}

bool gap_safe(const Params& p, Meters x_a, MetersPerSecond v_a, Meters x_b, MetersPerSecond v_b,
              Meters half_lengths) {
  if (x_a <= x_b) {
    return x_b - x_a - half_lengths >= safe_gap(p, v_a, v_b);
  }
  return x_a - x_b - half_lengths >= safe_gap(p, v_b, v_a);
}

}  // namespace hlad::decision
