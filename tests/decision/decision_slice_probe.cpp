// Probe for tools/decision_callgrind.sh: runs slices 0..k-1 of one solve, then slice k inside
// measured_slice() (callgrind --toggle-collect=measured_slice counts just that slice's instructions).
// Situation s: 0 case-3 geometry (NV 10 m behind, closing: the trigger's exp band is hit),
// 1 NV alongside, 2 NV far behind.
#include <cstdio>
#include <cstdlib>

#include "firmware/decision/decision.hpp"
#include "tests/decision/scene_builders.hpp"

namespace d = hlad::decision;

namespace {

using hlad::decision::test::car;
d::GameSolver g_solver;

}  // namespace

extern "C" __attribute__((noinline)) int measured_slice() {
  return g_solver.run_slice() ? 1 : 0;
}

int main(int argc, char** argv) {
  const int k = argc > 1 ? std::atoi(argv[1]) : 0;
  const int which = argc > 2 ? std::atoi(argv[2]) : 0;
  static const double nv_x[3] = {-110, -100.5, -150};
  static const double nv_v[3] = {13, 12, 10};
  d::Situation s{};
  s.host = car(-100, -3, 12, 0.5);
  s.leader = car(-65, -3, 5, 0.5);
  s.neighbour = car(nv_x[which % 3], 1, nv_v[which % 3], 0.6);
  s.nv_leader = car(-60, 1, 10, 0.5);
  s.y_lane = hlad::Meters::from_double(-3);
  s.alpha_side = -1;
  g_solver.configure(d::make_params(hlad::params::kHlmA));
  g_solver.start(s);
  for (int i = 0; i < k; ++i) g_solver.run_slice();
  const int done = measured_slice();
  std::printf("slice %d done=%d\n", k, done);
  return 0;
}
