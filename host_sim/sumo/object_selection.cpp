// The object slots' selection (host_sim/sumo/object_selection.hpp).
#include "host_sim/sumo/object_selection.hpp"

#include <algorithm>
#include <cmath>

#include "host_sim/sumo/road.hpp"

namespace hlad::sim {
namespace {

// The nearest vehicle ahead (centre ahead of the host's) or behind in a lane, -1 when none.
int nearest_in_lane(double host_x, const std::vector<SlotCandidate>& others, const std::vector<int>& in_range,
                    int lane, bool ahead) {
  int best = -1;
  double best_dx = 0.0;
  for (int i : in_range) {
    if (road::lane_of(others[static_cast<size_t>(i)].y) != lane) continue;
    const double dx = others[static_cast<size_t>(i)].x - host_x;
    if (ahead != (dx > 0.0)) continue;
    if (best < 0 || std::fabs(dx) < std::fabs(best_dx)) best = i, best_dx = dx;
  }
  return best;
}

std::vector<int> target_lanes(int origin, double lateral_speed) {
  const int n = road::lane_count();
  const int left = origin + 1, right = origin - 1;
  if (lateral_speed > kLateralMotion && left < n) return {left};
  if (lateral_speed < -kLateralMotion && right >= 0) return {right};
  std::vector<int> lanes;
  if (left < n) lanes.push_back(left);
  if (right >= 0) lanes.push_back(right);
  return lanes;
}

}  // namespace

std::vector<int> order_objects(double host_x, double host_y, double host_lateral_speed,
                               const std::vector<SlotCandidate>& others, double range) {
  std::vector<int> in_range;
  for (size_t i = 0; i < others.size(); ++i) {
    if (std::fabs(others[i].x - host_x) <= range) in_range.push_back(static_cast<int>(i));
  }
  const int origin = road::lane_of(host_y);
  std::vector<int> roles = {nearest_in_lane(host_x, others, in_range, origin, true)};
  for (int lane : target_lanes(origin, host_lateral_speed)) {
    roles.push_back(nearest_in_lane(host_x, others, in_range, lane, true));
    roles.push_back(nearest_in_lane(host_x, others, in_range, lane, false));
  }
  std::vector<int> order;
  for (int r : roles) {
    if (r >= 0 && std::find(order.begin(), order.end(), r) == order.end()) order.push_back(r);
  }
  std::vector<int> rest;
  for (int i : in_range) {
    if (std::find(order.begin(), order.end(), i) == order.end()) rest.push_back(i);
  }
  auto dist = [&](int i) {
    const SlotCandidate& o = others[static_cast<size_t>(i)];
    return std::hypot(o.x - host_x, o.y - host_y);
  };
  std::stable_sort(rest.begin(), rest.end(), [&](int a, int b) { return dist(a) < dist(b); });
  order.insert(order.end(), rest.begin(), rest.end());
  return order;
}

}  // namespace hlad::sim
