// The tracks' lateral speed from their DY history (firmware/cycle/lateral_speed.hpp) against
// hand-derived cases: a constant lateral speed is found, a new track, a stale slot and a jump give
// 0, the deadband holds a lane-keeping car at 0, the quotient runs only on new frames.
#include <cmath>
#include <cstdio>

#include "firmware/cycle/lateral_speed.hpp"
#include "tests/cmocka_cxx.hpp"

namespace {
using hlad::Meters;
using hlad::MetersPerSecond;
using hlad::ecu::LateralSpeedBank;
using hlad::ecu::LateralSpeedInput;
using hlad::ecu::LateralSpeedParams;

// A track moving at vy from y0: a motion frame every 20 ms, the cycle every 10 ms; returns the
// estimate after t_end seconds.
double drive(LateralSpeedBank& b, int slot, uint8_t id, double y0, double vy, double t_end,
             uint64_t t0_us = 0) {
  double out = 0;
  uint8_t seq = 0;
  const int cycles = static_cast<int>(std::lround(t_end / 0.01));
  double y = y0;
  for (int c = 0; c <= cycles; ++c) {
    const uint64_t now = t0_us + static_cast<uint64_t>(c) * 10000U;
    if (c % 2 == 0) {  // a new frame: Y quantised as the DBC's DY (0.01 m)
      ++seq;
      y = std::round((y0 + vy * 0.01 * c) * 100.0) / 100.0;
    }
    out = b.step(slot, LateralSpeedInput{id, seq, Meters::from_double(y)}, now).to_double();
  }
  return out;
}

}  // namespace

static void test_constant_lateral_speed_is_found(void**) {
  for (const double vy : {1.0, -1.0, 0.5, -1.5}) {
    LateralSpeedBank b;
    b.configure(LateralSpeedParams{});
    const double v = drive(b, 1, 7, -3.0, vy, 1.0);
    std::printf("lateral speed %.2f m/s: estimate after 1 s %.3f m/s\n", vy, v);
    assert_true(std::fabs(v - vy) < 0.05);
  }
}

static void test_lane_keeping_and_noise_give_zero(void**) {
  LateralSpeedBank b;
  b.configure(LateralSpeedParams{});
  assert_true(drive(b, 0, 3, 1.0, 0.0, 2.0) == 0.0);
  LateralSpeedBank c;
  c.configure(LateralSpeedParams{});
  assert_true(drive(c, 0, 3, 1.0, 0.05, 2.0) == 0.0);  // within the deadband: keeps its lane
}

static void test_new_track_stale_slot_and_jump_restart_at_zero(void**) {
  LateralSpeedBank b;
  b.configure(LateralSpeedParams{});
  assert_true(drive(b, 2, 9, -3.0, 1.0, 1.0) > 0.9);
  // another track in the slot: no history yet
  assert_true(b.step(2, LateralSpeedInput{10, 1, Meters::from_double(1.0)}, 1020000U) ==
              MetersPerSecond::zero());
  // the same track 0.5 s later (frames lost): stale, restarts
  assert_true(b.step(2, LateralSpeedInput{10, 2, Meters::from_double(1.5)}, 1520000U) ==
              MetersPerSecond::zero());
  assert_true(b.step(2, LateralSpeedInput{10, 3, Meters::from_double(1.52)}, 1540000U) ==
              MetersPerSecond::zero());
  // a 1 m jump in 20 ms (50 m/s): a re-associated track, not motion
  assert_true(b.step(2, LateralSpeedInput{10, 4, Meters::from_double(2.52)}, 1560000U) ==
              MetersPerSecond::zero());
  // no track: 0, and the slot forgets
  assert_true(b.step(2, LateralSpeedInput{0, 5, Meters::zero()}, 1580000U) == MetersPerSecond::zero());
  // out-of-range slots are refused with 0
  assert_true(b.step(-1, LateralSpeedInput{10, 1, Meters::zero()}, 0U) == MetersPerSecond::zero());
  assert_true(b.step(LateralSpeedBank::kSlots, LateralSpeedInput{10, 1, Meters::zero()}, 0U) ==
              MetersPerSecond::zero());
}

// A new frame stamped no later than the last one (a clock that stood still or went back) gives no
// quotient: the slot restarts at 0 and the next frame in time measures again.
static void test_a_clock_that_does_not_advance_restarts_at_zero(void**) {
  for (const uint64_t late_us : {1000000U, 990000U}) {
    LateralSpeedBank b;
    b.configure(LateralSpeedParams{});
    assert_true(drive(b, 1, 6, -3.0, 1.0, 1.0) > 0.9);  // the last frame at 1.0 s
    assert_true(b.step(1, LateralSpeedInput{6, 52, Meters::from_double(-1.98)}, late_us) ==
                MetersPerSecond::zero());
    assert_true(b.step(1, LateralSpeedInput{6, 52, Meters::from_double(-1.98)}, 1010000U) ==
                MetersPerSecond::zero());  // held: the restart's frame is the reference
  }
}

// clear() of a slot outside the bank changes nothing: the bank's slots keep their estimates.
static void test_clear_outside_the_bank_keeps_every_slot(void**) {
  LateralSpeedBank b;
  b.configure(LateralSpeedParams{});
  const double v = drive(b, 0, 4, -3.0, 1.0, 1.0);
  b.clear(-1);
  b.clear(LateralSpeedBank::kSlots);
  assert_true(b.step(0, LateralSpeedInput{4, 51, Meters::from_double(-2.0)}, 1010000U).to_double() == v);
}

static void test_held_frames_do_not_count_as_motion(void**) {
  // Between frames the slot holds the last frame (same sequence): the estimate holds, whatever
  // the held Y (the host's own motion moves Y = host Y + DY between frames).
  LateralSpeedBank b;
  b.configure(LateralSpeedParams{});
  const double v = drive(b, 0, 4, -3.0, 1.0, 1.0);  // 51 frames: the last sequence is 51
  for (int c = 1; c <= 5; ++c) {
    const double held =
        b.step(0, LateralSpeedInput{4, 51, Meters::from_double(-2.0 + 0.01 * c)}, 1000000U + 10000U * c)
            .to_double();
    assert_true(held == v);
  }
}

int main() {
  const CMUnitTest tests[] = {
      cmocka_unit_test(test_constant_lateral_speed_is_found),
      cmocka_unit_test(test_lane_keeping_and_noise_give_zero),
      cmocka_unit_test(test_new_track_stale_slot_and_jump_restart_at_zero),
      cmocka_unit_test(test_held_frames_do_not_count_as_motion),
      cmocka_unit_test(test_a_clock_that_does_not_advance_restarts_at_zero),
      cmocka_unit_test(test_clear_outside_the_bank_keeps_every_slot),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
