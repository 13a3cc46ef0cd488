// The object slots' selection (host_sim/sumo/object_selection.hpp).
#include "host_sim/sumo/object_selection.hpp"

#include <algorithm>
#include <cmath>

#include "host_sim/sumo/road.hpp"

namespace hlad::sim {
namespace {

// The nearest vehicle ahead (centre ahead of the host's) or behind in a lane, -1 when none.
int nearest_in_lane(double host_x, const std::vector<SlotCandidate>& others, const std::vector<int>& in_range,
                    int lane, int lanes, bool ahead) {
  int best = -1;
  double best_dx = 0.0;
  for (int i : in_range) {
    if (road::lane_of(others[static_cast<size_t>(i)].y, lanes) != lane) continue;
    const double dx = others[static_cast<size_t>(i)].x - host_x;
    if (ahead != (dx > 0.0)) continue;
    if (best < 0 || std::fabs(dx) < std::fabs(best_dx)) best = i, best_dx = dx;
  }
  return best;
}

std::vector<int> target_lanes(int origin, double lateral_speed, int n) {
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
                               const std::vector<SlotCandidate>& others, double range, int lanes) {
  std::vector<int> in_range;
  for (size_t i = 0; i < others.size(); ++i) {
    if (std::fabs(others[i].x - host_x) <= range) in_range.push_back(static_cast<int>(i));
  }
  int origin = road::lane_of(host_y, lanes);
  std::vector<int> targets = target_lanes(origin, host_lateral_speed, lanes);
  // Moving sideways towards the centre of the lane its centre is in: a lane change past the line,
  // from the lane on the other side (the origin of the change) into this one (its target).
  const double to_centre = road::lane_centre(origin) - host_y;
  const int from = origin + (host_lateral_speed > 0.0 ? -1 : 1);
  if (std::fabs(host_lateral_speed) > kLateralMotion && to_centre * host_lateral_speed > 0.0 && from >= 0 &&
      from < lanes) {
    targets = {origin};
    origin = from;
  }
  std::vector<int> roles = {nearest_in_lane(host_x, others, in_range, origin, lanes, true)};
  std::vector<int> side;
  for (int lane : targets) {
    side.push_back(nearest_in_lane(host_x, others, in_range, lane, lanes, true));
    side.push_back(nearest_in_lane(host_x, others, in_range, lane, lanes, false));
  }
  if (side.size() > 2) {  // both sides: the nearest first, so that the slots hold the closest of them
    auto along = [&](int i) { return i < 0 ? 1e9 : std::fabs(others[static_cast<size_t>(i)].x - host_x); };
    std::stable_sort(side.begin(), side.end(), [&](int a, int b) { return along(a) < along(b); });
  }
  roles.insert(roles.end(), side.begin(), side.end());
  // The origin-lane leader's own leader: whether it holds the leader back decides whether the
  // leader may change lanes itself (the pass bound, docs/model.md "Decision rules").
  if (roles[0] >= 0) {
    roles.push_back(
        nearest_in_lane(others[static_cast<size_t>(roles[0])].x, others, in_range, origin, lanes, true));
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
