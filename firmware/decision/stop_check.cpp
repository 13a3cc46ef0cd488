#include "firmware/decision/stop_check.hpp"

namespace hlad::decision {

bool stop_check(const Params& p, Meters gap, MetersPerSecond closing) {
  if (closing <= MetersPerSecond::zero()) {
    return gap > Meters::zero();
  }
  // v_c <= v_phys_max = 40 m/s; 2 b (gap - v_c t - m) > v_c^2 in int64 raw Q16 (no division).
  const MetersPerSecond vc = min(closing, MetersPerSecond::from_int(40));
  const int64_t rest = static_cast<int64_t>(gap.raw()) - (vc * p.abort_t_react).raw() - p.abort_margin.raw();
  if (rest <= 0) {
    return false;
  }
  const int64_t lhs = (2 * static_cast<int64_t>(p.abort_decel.raw()) * rest) >> 16;
  const int64_t rhs = (static_cast<int64_t>(vc.raw()) * vc.raw()) >> 16;
  return lhs > rhs;
}

bool can_stop_behind(const Params& p, const VehicleObs& host, const VehicleObs& leader) {
  if (!leader.valid) {
    return true;
  }
  const Meters half_l = (length_of(p, host) + length_of(p, leader)).div_int(2);
  return stop_check(p, leader.x - host.x - half_l, host.v_x - leader.v_x);  // bumper gap
}

}  // namespace hlad::decision
