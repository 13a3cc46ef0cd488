#include "firmware/decision/gap_rule.hpp"

namespace hlad::decision {

Meters safe_gap(const Params& p, MetersPerSecond v_rear, MetersPerSecond v_front) {
  const MetersPerSecond vr = max(v_rear, MetersPerSecond::zero());
  const MetersPerSecond vf = max(v_front, MetersPerSecond::zero());
  // Speeds <= 40 m/s: the squares (<= 1600) and the distances stay inside Q16.
  const Meters need = vr * p.gap_t_react + vr * vr * p.gap_inv_2b_rear - vf * vf * p.gap_inv_2b_front;
  return max(need, p.gap_min);
}

bool gap_safe(const Params& p, Meters x_a, MetersPerSecond v_a, Meters x_b, MetersPerSecond v_b,
              Meters half_lengths) {
  if (x_a <= x_b) {
    return x_b - x_a - half_lengths >= safe_gap(p, v_a, v_b);
  }
  return x_a - x_b - half_lengths >= safe_gap(p, v_b, v_a);
}

}  // namespace hlad::decision
