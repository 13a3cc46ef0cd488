// road::lane_of in one 32-bit division against its definition: the Q16 quotient of the offset
// by the lane width, floored (the oracle, Fixed's division), over random roads (1..8 lanes,
// widths 2.5..5 m, centres +-20 m) and positions across and beyond them, the raw words next to
// every lane line, and the degenerate widths. It prints the count.
#include <cstdio>
#include <random>

#include "firmware/road/lanes.hpp"
#include "tests/cmocka_cxx.hpp"

using hlad::Meters;
namespace road = hlad::road;

namespace {

int lane_by_q16(const road::Lanes& l, Meters y) {
  const hlad::Q16 offset = (y - l.right_lane_centre + l.lane_width.div_int(2)) / l.lane_width;
  const int k = offset.floor_int();
  return (k < 0 || k >= l.count) ? -1 : k;
}

void test_lane_of_is_the_q16_quotient_floored(void**) {
  std::mt19937 rng(20261218);
  std::uniform_real_distribution<double> uw(2.5, 5.0), uc(-20.0, 20.0), uy(-60.0, 60.0);
  std::uniform_int_distribution<int> un(1, road::kMaxLanes), ud(-3, 3);
  long checked = 0, differs = 0;
  const auto check = [&](const road::Lanes& l, Meters y) {
    ++checked;
    differs += road::lane_of(l, y) == lane_by_q16(l, y) ? 0 : 1;
  };
  for (int i = 0; i < 20000; ++i) {
    road::Lanes l{};
    l.right_lane_centre = Meters::from_double(uc(rng));
    l.lane_width = Meters::from_double(uw(rng));
    l.count = un(rng);
    for (int j = 0; j < 50; ++j) {
      check(l, Meters::from_double(uy(rng)));
    }
    // The raw words next to every line, and next to the right edge of lane 0 from below.
    for (int k = -1; k <= l.count + 1; ++k) {
      const int32_t line = (l.right_lane_centre - l.lane_width.div_int(2)).raw() + k * l.lane_width.raw();
      for (int32_t dr = -3; dr <= 3; ++dr) {
        check(l, Meters::from_raw(line + dr + ud(rng)));
      }
    }
  }
  for (const double w : {0.0, -3.5}) {
    road::Lanes l{};
    l.lane_width = Meters::from_double(w);
    l.count = 3;
    for (const double y : {-5.0, 0.0, 5.0}) {
      check(l, Meters::from_double(y));
    }
  }
  const road::Lanes wide{Meters::zero(), Meters::from_double(3.5), Meters::zero(), Meters::zero(), 3};
  for (const int32_t raw : {INT32_MIN, INT32_MIN + 1, -1, 0, 1, INT32_MAX - 1, INT32_MAX}) {
    check(wide, Meters::from_raw(raw));
  }
  std::printf("lane_of: %ld positions, %ld unlike the Q16 quotient floored\n", checked, differs);
  assert_int_equal(differs, 0);
}

}  // namespace

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_lane_of_is_the_q16_quotient_floored),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
