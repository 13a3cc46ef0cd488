// The near point's minimum-jerk path (firmware/steering/lane_path): fixed point against the closed
// form s(u) = 10u^3 - 15u^4 + 6u^5 evaluated here in double, and the path's rules by hand.
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "firmware/steering/lane_path.hpp"
#include "tests/cmocka_cxx.hpp"
#include "tests/reference/lane_path_reference.hpp"

using namespace hlad;
using steering::LanePath;
using steering::LanePathParams;

namespace {

double s_ref(double u) {
  u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
  return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
}

Meters m(double v) {
  return Meters::from_double(v);
}

void test_min_jerk_matches_the_closed_form(void**) {
  double worst = 0.0;
  for (int i = -10; i <= 1010; ++i) {
    const double u = i / 1000.0;
    const double got =
        steering::min_jerk(Q30::from_double(u < -0.5 ? -0.5 : (u > 1.5 ? 1.5 : u))).to_double();
    worst = std::fmax(worst, std::fabs(got - s_ref(u)));
  }
  std::printf("min_jerk: worst error vs the closed form %.3g\n", worst);
  assert_true(worst < 1e-7);  // Q30 output, the products taken with u in Q28 (15 x 2^-28 = 5.6e-8)
  // Its ends and middle, by hand: s(0) = 0, s(1/2) = 1/2, s(1) = 1.
  HLAD_ASSERT_NEAR(steering::min_jerk(Q30::zero()).to_double(), 0.0, 0.0);
  HLAD_ASSERT_NEAR(steering::min_jerk(Q30::from_double(0.5)).to_double(), 0.5, 1e-9);
  HLAD_ASSERT_NEAR(steering::min_jerk(Q30::from_raw(int32_t{1} << 30)).to_double(), 1.0, 0.0);
}

void test_zero_time_is_the_step_of_spec_3(void**) {
  LanePath p;
  p.configure(LanePathParams{0U, m(4.0)});
  assert_true(p.step(m(-3.0)) == m(-3.0));
  assert_true(p.step(m(1.0)) == m(1.0));  // the next cycle already at the new centre
  assert_false(p.moving());
}

void test_a_lane_change_follows_the_path_and_ends_on_the_centre(void**) {
  LanePath p;
  p.configure(LanePathParams{200U, m(4.0)});  // 2 s per lane width at 10 ms
  assert_true(p.step(m(-3.0)) == m(-3.0));    // first cycle: settled where it starts
  double worst = 0.0, prev = -3.0;
  for (int k = 1; k <= 200; ++k) {
    const double y = p.step(m(1.0)).to_double();
    worst = std::fmax(worst, std::fabs(y - (-3.0 + 4.0 * s_ref(k / 200.0))));
    assert_true(y >= prev);  // monotonic: no overshoot of the reference
    prev = y;
  }
  assert_true(worst < 2e-5);  // Q16 metres
  assert_true(p.step(m(1.0)) == m(1.0));
  assert_false(p.moving());
}

void test_an_abort_turns_back_from_where_the_near_point_is(void**) {
  LanePath p;
  p.configure(LanePathParams{200U, m(4.0)});
  p.step(m(-3.0));
  for (int k = 0; k < 100; ++k) p.step(m(1.0));  // half-way: s(1/2) = 1/2, Y_N = -1
  HLAD_ASSERT_NEAR(p.value().to_double(), -1.0, 2e-5);
  const double first = p.step(m(-3.0)).to_double();  // abort: back to the origin lane
  HLAD_ASSERT_NEAR(first, -1.0, 1e-3);               // continuous: no jump
  int cycles = 1;
  while (p.moving() && cycles < 1000) {
    p.step(m(-3.0));
    ++cycles;
  }
  assert_int_equal(cycles, 100);  // 2 m of 4: half the lane width's 200 cycles
  assert_true(p.value() == m(-3.0));
}

void test_immediate_jumps_to_the_goal(void**) {
  LanePath p;
  p.configure(LanePathParams{200U, m(4.0)});
  p.step(m(-3.0));
  for (int k = 0; k < 50; ++k) p.step(m(1.0));
  assert_true(p.moving());
  assert_true(p.step(m(-3.0), true) == m(-3.0));  // an abort: straight back, no path
  assert_false(p.moving());
  assert_true(p.step(m(-3.0)) == m(-3.0));
}

void test_reset_starts_settled_and_long_moves_are_capped(void**) {
  LanePath p;
  p.configure(LanePathParams{100U, m(4.0)});
  p.step(m(-3.0));
  p.step(m(1.0));
  assert_true(p.moving());
  p.reset();
  assert_true(p.step(m(5.0)) == m(5.0));  // no transition replayed after a reset
  // A 40 m jump (a corrupt goal upstream would be refused there; here only the bound) takes at
  // most two lane widths' time.
  int cycles = 0;
  p.step(m(-35.0));
  ++cycles;
  while (p.moving() && cycles < 10000) {
    p.step(m(-35.0));
    ++cycles;
  }
  assert_int_equal(cycles, 200);
  assert_true(p.value() == m(-35.0));
}

// The feedforward and the led near point against the double reference, for both models with
// their lead and gain set (the shipped ones and 1.5 s, 1.0 where a model ships none), both
// directions, from a crawl to the highway; then the rules: zero when settled, after the path
// and after a jump, and the preview law's path unchanged with both knobs at 0.
void test_the_feedforward_and_the_led_near_point_match_the_double_reference(void**) {
  double worst_y = 0.0, worst_ff = 0.0, peak_ff = 0.0;
  int cases = 0;
  for (const params::Model* shipped : {&params::kHlmA, &params::kHlmB}) {
    params::Model md = *shipped;
    if (md.lc_feedforward == 0.0) {
      md.lc_feedforward = 1.0;
      md.lc_path_lead = 1.5;
      md.lc_path_time = 6.0;
    }
    const LanePathParams pp = steering::make_lane_path_params(md);
    for (double v : {0.5, 6.0, 8.4, 16.67, 25.0, 40.0}) {
      for (int dir = 0; dir < 2; ++dir) {
        const double y0 = dir == 0 ? -3.0 : 1.0, y1 = dir == 0 ? 1.0 : -3.0;
        LanePath p;
        p.configure(pp);
        p.step(m(y0));
        const reference::LanePathRef ref = reference::LanePathRef::of(md, y0, y1);
        const int n = static_cast<int>(pp.full_cycles);
        for (int k = 1; k <= n + 50; ++k) {
          const double t = k * params::kControl.cycle_time;
          const double y = p.step(m(y1)).to_double();
          const double ff = p.feedforward(MetersPerSecond::from_double(v)).to_double();
          worst_y = std::fmax(worst_y, std::fabs(y - ref.near_point(t)));
          worst_ff = std::fmax(worst_ff, std::fabs(ff - ref.feedforward(t, v)));
          peak_ff = std::fmax(peak_ff, std::fabs(ff));
          if (k >= n) assert_true(ff == 0.0);
        }
        ++cases;
      }
    }
  }
  std::printf(
      "lane path against the double reference, %d changes: near point %.3g m, feedforward %.3g rad "
      "(peak %.3g rad)\n",
      cases, worst_y, worst_ff, peak_ff);
  assert_true(worst_y < 3e-5);   // Q16 metres, the path's Q30 rounding
  assert_true(worst_ff < 3e-7);  // a few Q24 steps: the integer divisions
  assert_true(peak_ff > 0.005);  // the comparison saw a real feedforward
  // Settled, after a jump, and with both knobs at 0 the feedforward is zero.
  LanePath p;
  p.configure(LanePathParams{600U, m(4.0)});
  p.step(m(-3.0));
  for (int k = 0; k < 100; ++k) {
    p.step(m(1.0));
    assert_true(p.feedforward(MetersPerSecond::from_int(10)) == Radians::zero());
  }
  params::Model md = params::kHlmA;
  md.lc_feedforward = 1.0;
  md.lc_path_lead = 1.5;
  p.configure(steering::make_lane_path_params(md));
  p.step(m(-3.0));
  assert_true(p.feedforward(MetersPerSecond::from_int(10)) == Radians::zero());  // settled
  p.step(m(1.0));
  p.step(m(1.0));
  assert_true(p.feedforward(MetersPerSecond::from_int(10)) != Radians::zero());
  p.step(m(-3.0), true);  // an abort's jump
  assert_true(p.feedforward(MetersPerSecond::from_int(10)) == Radians::zero());
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_min_jerk_matches_the_closed_form),
      cmocka_unit_test(test_zero_time_is_the_step_of_spec_3),
      cmocka_unit_test(test_a_lane_change_follows_the_path_and_ends_on_the_centre),
      cmocka_unit_test(test_an_abort_turns_back_from_where_the_near_point_is),
      cmocka_unit_test(test_immediate_jumps_to_the_goal),
      cmocka_unit_test(test_reset_starts_settled_and_long_moves_are_capped),
      cmocka_unit_test(test_the_feedforward_and_the_led_near_point_match_the_double_reference),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
