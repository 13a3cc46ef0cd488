// Supervisor: every receive rule, every mode transition, every output limit.
// Oracles: the rules as written in supervisor.hpp and docs/model.md ("Supervisor and modes",
// "Output limits") / the params file, hand-derived numbers, and the
// steady-state lateral acceleration of the kinematic model recomputed in double.
#include "tests/cmocka_cxx.hpp"

#include "firmware/supervisor/minimal_risk.hpp"
#include "firmware/supervisor/supervisor.hpp"

using namespace hlad;
using namespace hlad::supervisor;

namespace {

constexpr uint64_t kCycleUs = 10000;

FrameFacts good_ego(uint8_t counter) {
  FrameFacts f;
  f.dlc = 8;
  f.checksum_ok = true;
  f.counter = counter;
  f.signal[0] = Q16::from_double(12.0);  // VX
  f.signal[1] = Q16::from_double(0.01);  // YAW_RATE
  f.signal[2] = Q16::from_double(0.0);   // YAW
  return f;
}

// Feeds n good ego-motion frames, one per cycle, counters continuing from *c; returns the time.
uint64_t feed_good(RxMonitor& mon, int n, uint8_t* c, uint64_t t) {
  for (int i = 0; i < n; ++i) {
    *c = static_cast<uint8_t>((*c + 1) & 0x0F);
    assert_int_equal(static_cast<int>(mon.on_frame(kEgoMotion, good_ego(*c), t)),
                     static_cast<int>(Verdict::kAccepted));
    mon.update(t);
    t += kCycleUs;
  }
  return t;
}

void test_supervisor_check_table_matches_contract(void**) {
  // ids, periods and timeouts of the CAN contract (hlad_can_contract.md)
  assert_int_equal(kChecks[kEgoMotion].id, 0x110);
  assert_int_equal(kChecks[kEgoPose].id, 0x111);
  assert_int_equal(kChecks[kLaneInfo].id, 0x120);
  assert_int_equal(kChecks[kLaneInfo].timeout_ms, 500);
  assert_int_equal(kChecks[kSteerStatus].id, 0x130);
  assert_int_equal(kChecks[kPowertrainStatus].id, 0x131);
  for (int k = 0; k < kObjectSlots; ++k) {
    assert_int_equal(kChecks[kObjMotion0 + k].id, 0x200 + 2 * k);
    assert_int_equal(kChecks[kObjInfo0 + k].id, 0x201 + 2 * k);
    assert_int_equal(kChecks[kObjMotion0 + k].timeout_ms, 100);
  }
  assert_true(kChecks[kEgoMotion].loss == Loss::kFault);
  assert_true(kChecks[kEgoPose].loss == Loss::kFault);
  assert_true(kChecks[kLaneInfo].loss == Loss::kDegraded);
  assert_true(kChecks[kObjInfo3].loss == Loss::kDegraded);
  assert_int_equal(kChecks[kLaneModel].id, 0x121);
  assert_int_equal(kChecks[kLaneModel].timeout_ms, 100);
  assert_true(kChecks[kLaneModel].loss == Loss::kDegraded);
  assert_int_equal(fault_bit(kLaneModel), kLaneInfo);  // one FAULT_BITS bit for the lane camera
  for (int m = 0; m < kMsgCount; ++m) {
    assert_true(kChecks[m].timeout_ms >= 2 * kChecks[m].period_ms);
  }
}

void test_supervisor_first_good_frame_validates_message(void**) {
  RxMonitor mon;
  mon.reset();
  assert_false(mon.valid(kEgoMotion));
  assert_true((mon.invalid_bits() & 1U) != 0U);
  uint8_t c = 0;
  feed_good(mon, 1, &c, 0);
  assert_true(mon.valid(kEgoMotion));
  assert_true((mon.invalid_bits() & 1U) == 0U);
}

void test_supervisor_timeout_invalidates_message(void**) {
  RxMonitor mon;
  mon.reset();
  uint8_t c = 0;
  const uint64_t t_last = feed_good(mon, 3, &c, 0) - kCycleUs;  // last frame at 20 ms
  mon.update(t_last + 50000);                                   // exactly the timeout: still valid
  assert_true(mon.valid(kEgoMotion));
  mon.update(t_last + 50001);  // later than 50 ms
  assert_false(mon.valid(kEgoMotion));
  assert_int_equal(mon.state(kEgoMotion).stats.timeouts, 1);
  // lane info: 500 ms timeout
  FrameFacts li;
  li.dlc = 8;
  li.checksum_ok = true;
  li.signal[0] = Q16::from_double(-3.0);
  li.signal[1] = Q16::from_double(4.0);
  li.signal[2] = Q16::from_int(0);
  li.signal[3] = Q16::from_int(2);
  li.signal[4] = Q16::from_double(16.67);
  assert_true(mon.on_frame(kLaneInfo, li, 0) == Verdict::kAccepted);
  mon.update(499000);
  assert_true(mon.valid(kLaneInfo));
  mon.update(500001);
  assert_false(mon.valid(kLaneInfo));
}

void test_supervisor_bad_checksum_rejected_and_counted(void**) {
  RxMonitor mon;
  mon.reset();
  uint8_t c = 0;
  uint64_t t = feed_good(mon, 2, &c, 0);
  FrameFacts f = good_ego(static_cast<uint8_t>(c + 1));
  f.checksum_ok = false;
  assert_true(mon.on_frame(kEgoMotion, f, t) == Verdict::kBadChecksum);
  assert_int_equal(mon.state(kEgoMotion).stats.bad_checksum, 1);
  assert_true(mon.valid(kEgoMotion));  // one rejection does not withdraw the data
  // the corrupt frame's counter is no reference: the next frame continues from the last good one
  assert_true(mon.on_frame(kEgoMotion, good_ego(static_cast<uint8_t>(c + 1)), t) == Verdict::kAccepted);
}

void test_supervisor_bad_length_rejected(void**) {
  RxMonitor mon;
  mon.reset();
  FrameFacts f = good_ego(1);
  f.dlc = 7;
  assert_true(mon.on_frame(kEgoMotion, f, 0) == Verdict::kBadLength);
  assert_int_equal(mon.state(kEgoMotion).stats.bad_length, 1);
  assert_false(mon.valid(kEgoMotion));
}

void test_supervisor_frozen_counter_rejected(void**) {
  RxMonitor mon;
  mon.reset();
  uint8_t c = 0;
  const uint64_t t = feed_good(mon, 2, &c, 0);
  assert_true(mon.on_frame(kEgoMotion, good_ego(c), t) == Verdict::kFrozenCounter);
  assert_int_equal(mon.state(kEgoMotion).stats.frozen_counter, 1);
}

void test_supervisor_counter_jump_beyond_max_rejected(void**) {
  RxMonitor mon;
  mon.reset();
  uint8_t c = 0;
  uint64_t t = feed_good(mon, 2, &c, 0);  // c = 2
  // +4 (3 lost frames) is accepted, +5 is not; wrap-around 14 -> 2 is +4
  assert_true(mon.on_frame(kEgoMotion, good_ego(6), t) == Verdict::kAccepted);
  assert_true(mon.on_frame(kEgoMotion, good_ego(11), t + kCycleUs) == Verdict::kCounterJump);
  assert_int_equal(mon.state(kEgoMotion).stats.counter_jump, 1);
  // re-synchronised on the jumped value: the next +1 is fine
  assert_true(mon.on_frame(kEgoMotion, good_ego(12), t + 2 * kCycleUs) == Verdict::kAccepted);
  assert_true(mon.on_frame(kEgoMotion, good_ego(14), t + 3 * kCycleUs) == Verdict::kAccepted);
  assert_true(mon.on_frame(kEgoMotion, good_ego(2), t + 4 * kCycleUs) == Verdict::kAccepted);
}

void test_supervisor_out_of_range_rejected(void**) {
  RxMonitor mon;
  mon.reset();
  uint8_t c = 0;
  uint64_t t = feed_good(mon, 1, &c, 0);
  FrameFacts f = good_ego(2);
  f.signal[0] = Q16::from_double(40.5);  // VX above v_phys_max = 40
  assert_true(mon.on_frame(kEgoMotion, f, t) == Verdict::kOutOfRange);
  f = good_ego(3);
  f.signal[1] = Q16::from_double(-1.7);  // YAW_RATE below -1.6
  assert_true(mon.on_frame(kEgoMotion, f, t) == Verdict::kOutOfRange);
  f = good_ego(4);
  f.codec_in_range = false;  // the codec's DBC range check
  assert_true(mon.on_frame(kEgoMotion, f, t) == Verdict::kOutOfRange);
  assert_int_equal(mon.state(kEgoMotion).stats.out_of_range, 3);
  // boundary values are plausible
  f = good_ego(5);
  f.signal[0] = Q16::from_double(40.0);
  assert_true(mon.on_frame(kEgoMotion, f, t) == Verdict::kAccepted);
}

void test_supervisor_empty_object_slot_is_not_range_checked(void**) {
  RxMonitor mon;
  mon.reset();
  FrameFacts f;
  f.dlc = 8;
  f.checksum_ok = true;
  f.counter = 1;
  f.occupied = false;  // VALID = 0: zeros everywhere
  f.signal[0] = Q16::from_double(0.0);
  assert_true(mon.on_frame(kObjInfo0, f, 0) == Verdict::kAccepted);  // LENGTH 0 is fine when empty
  f.counter = 2;
  f.occupied = true;
  assert_true(mon.on_frame(kObjInfo0, f, 20000) == Verdict::kOutOfRange);  // LENGTH 0 is not
  f.counter = 3;
  f.signal[1] = Q16::from_double(4.5);
  f.signal[2] = Q16::from_double(1.8);
  assert_true(mon.on_frame(kObjInfo0, f, 40000) == Verdict::kAccepted);
}

// An object seven lanes over on eight lanes is plausible (DY within +-40 m: 7 x 5 m lanes plus a
// car off its lane centre), one beyond the widest road is not.
void test_supervisor_object_dy_spans_eight_lanes(void**) {
  RxMonitor mon;
  mon.reset();
  FrameFacts f;
  f.dlc = 8;
  f.checksum_ok = true;
  f.occupied = true;
  f.signal[0] = Q16::from_double(30.0);  // DX
  f.signal[2] = Q16::from_double(25.0);  // VX
  const double dys[] = {28.0, -37.5, 40.0, 40.5, -41.0};
  const bool ok[] = {true, true, true, false, false};
  for (int i = 0; i < 5; ++i) {
    f.counter = static_cast<uint8_t>(i + 1);
    f.signal[1] = Q16::from_double(dys[i]);
    const Verdict v = mon.on_frame(kObjMotion0, f, static_cast<uint64_t>(i) * 20000U);
    assert_true((v == Verdict::kAccepted) == ok[i]);
    assert_true(ok[i] || v == Verdict::kOutOfRange);
  }
}

void test_supervisor_five_rejections_in_a_row_invalidate(void**) {
  RxMonitor mon;
  mon.reset();
  uint8_t c = 0;
  uint64_t t = feed_good(mon, 3, &c, 0);
  for (int i = 0; i < 4; ++i) {  // 4 frozen counters: still valid
    mon.on_frame(kEgoMotion, good_ego(c), t);
    mon.update(t);
    t += kCycleUs;
  }
  assert_true(mon.valid(kEgoMotion));
  mon.on_frame(kEgoMotion, good_ego(c), t);  // the 5th
  assert_false(mon.valid(kEgoMotion));
  assert_int_equal(mon.state(kEgoMotion).stats.rejection_runs, 1);
  assert_int_equal(mon.state(kEgoMotion).stats.timeouts, 0);
}

// The rejection counter saturates at 255 (it never wraps to 0, which would restart the run): after
// 300 bad frames it reads 255, the message stays invalid, and one good frame clears the run.
void test_supervisor_rejection_count_saturates(void**) {
  RxMonitor mon;
  mon.reset();
  uint8_t c = 0;
  uint64_t t = feed_good(mon, 3, &c, 0);
  for (int i = 0; i < 300; ++i) {
    FrameFacts f = good_ego(static_cast<uint8_t>(c + 1));
    f.checksum_ok = false;
    assert_true(mon.on_frame(kEgoMotion, f, t) == Verdict::kBadChecksum);
  }
  assert_int_equal(mon.state(kEgoMotion).rejects_in_row, 255);
  assert_int_equal(mon.state(kEgoMotion).stats.bad_checksum, 300);
  assert_int_equal(mon.state(kEgoMotion).stats.rejection_runs, 1);  // one run, counted once
  assert_false(mon.valid(kEgoMotion));
  feed_good(mon, 1, &c, t);
  assert_int_equal(mon.state(kEgoMotion).rejects_in_row, 0);
}

void test_supervisor_interleaved_good_frames_reset_the_rejection_run(void**) {
  RxMonitor mon;
  mon.reset();
  uint8_t c = 0;
  uint64_t t = feed_good(mon, 1, &c, 0);
  for (int i = 0; i < 10; ++i) {  // 4 bad, 1 good, repeatedly: never 5 in a row
    for (int k = 0; k < 4; ++k) {
      FrameFacts f = good_ego(static_cast<uint8_t>(c + 1));
      f.checksum_ok = false;
      mon.on_frame(kEgoMotion, f, t);
    }
    t = feed_good(mon, 1, &c, t);
  }
  assert_true(mon.valid(kEgoMotion));
  assert_int_equal(mon.state(kEgoMotion).stats.bad_checksum, 40);
}

void test_supervisor_recovery_needs_consecutive_good_frames(void**) {
  RxMonitor mon;
  mon.reset();
  uint8_t c = 0;
  uint64_t t = feed_good(mon, 3, &c, 0);
  mon.update(t + 60000);  // timeout
  assert_false(mon.valid(kEgoMotion));
  t += 70000;
  c = 9;  // the sender ran on: the first frame after a timeout re-seeds the counter
  t = feed_good(mon, params::kSupervisor.recovery_frames - 1, &c, t);
  assert_false(mon.valid(kEgoMotion));
  FrameFacts bad = good_ego(static_cast<uint8_t>(c + 1));
  bad.checksum_ok = false;
  mon.on_frame(kEgoMotion, bad, t);  // a rejection restarts the count
  t = feed_good(mon, params::kSupervisor.recovery_frames - 1, &c, t);
  assert_false(mon.valid(kEgoMotion));
  t = feed_good(mon, 1, &c, t);
  assert_true(mon.valid(kEgoMotion));
  printf("recovery after a loss: %d consecutive accepted frames\n",
         static_cast<int>(params::kSupervisor.recovery_frames));
}

void test_supervisor_recovery_after_a_rejection_run_reseeds_the_counter(void**) {
  RxMonitor mon;
  mon.reset();
  uint8_t c = 0;
  uint64_t t = feed_good(mon, 3, &c, 0);
  for (int i = 0; i < 5; ++i) {  // 5 corrupt frames; the sender's counter runs on meanwhile
    c = static_cast<uint8_t>((c + 1) & 0x0F);
    FrameFacts f = good_ego(c);
    f.checksum_ok = false;
    mon.on_frame(kEgoMotion, f, t);
    t += kCycleUs;
  }
  assert_false(mon.valid(kEgoMotion));
  // the first sound frame (counter +6 since the last good one) re-seeds instead of being a jump
  t = feed_good(mon, params::kSupervisor.recovery_frames - 1, &c, t);
  assert_false(mon.valid(kEgoMotion));
  t = feed_good(mon, 1, &c, t);
  assert_true(mon.valid(kEgoMotion));
  assert_int_equal(mon.state(kEgoMotion).stats.counter_jump, 0);
}

void test_supervisor_frozen_counter_stays_invalid(void**) {
  RxMonitor mon;
  mon.reset();
  uint8_t c = 0;
  uint64_t t = feed_good(mon, 2, &c, 0);
  for (int i = 0; i < 50; ++i) {  // a sender stuck on one counter value never recovers
    mon.on_frame(kEgoMotion, good_ego(c), t);
    mon.update(t);
    t += kCycleUs;
  }
  assert_false(mon.valid(kEgoMotion));
}

void test_supervisor_class_ok_follows_loss_class(void**) {
  RxMonitor mon;
  mon.reset();
  assert_false(mon.class_ok(Loss::kFault));
  assert_false(mon.class_ok(Loss::kDegraded));
  uint8_t c = 0;
  feed_good(mon, 1, &c, 0);
  FrameFacts pose;
  pose.dlc = 8;
  pose.checksum_ok = true;
  pose.signal[0] = Q16::from_double(-100.0);
  pose.signal[1] = Q16::from_double(-3.0);
  mon.on_frame(kEgoPose, pose, 0);
  assert_true(mon.class_ok(Loss::kFault));
  assert_false(mon.class_ok(Loss::kDegraded));
}

// ---- modes ------------------------------------------------------------------------------------

constexpr ModeInputs kAllOk{true, true};
constexpr ModeInputs kDegradedLost{true, false};
constexpr ModeInputs kFaultLost{false, true};
constexpr ModeInputs kNothing{false, false};

void test_mode_init_waits_for_all_inputs(void**) {
  ModeManager mm;
  mm.reset();
  assert_true(mm.step(kNothing) == Mode::kInit);
  assert_true(mm.step(kDegradedLost) == Mode::kInit);
  assert_true(mm.step(kFaultLost) == Mode::kInit);
  assert_int_equal(mm.transitions(), 0);
  assert_true(mm.step(kAllOk) == Mode::kActive);
  assert_true(mm.changed());
  assert_true(mm.previous() == Mode::kInit);
}

void test_mode_active_to_degraded_and_fault(void**) {
  ModeManager mm;
  mm.reset();
  mm.step(kAllOk);
  assert_true(mm.step(kDegradedLost) == Mode::kDegraded);
  mm.reset();
  mm.step(kAllOk);
  assert_true(mm.step(kFaultLost) == Mode::kFault);
  mm.reset();
  mm.step(kAllOk);
  assert_true(mm.step(kNothing) == Mode::kFault);  // fault wins over degraded
}

void test_mode_degraded_to_fault(void**) {
  ModeManager mm;
  mm.reset();
  mm.step(kAllOk);
  mm.step(kDegradedLost);
  assert_true(mm.step(kFaultLost) == Mode::kFault);
}

void test_mode_degraded_to_active_after_hold(void**) {
  ModeManager mm;
  mm.reset();
  mm.step(kAllOk);
  mm.step(kDegradedLost);
  const int hold = static_cast<int>(params::kSupervisor.recover_hold / params::kControl.cycle_time + 0.5);
  for (int i = 0; i < hold - 1; ++i) {
    assert_true(mm.step(kAllOk) == Mode::kDegraded);
  }
  mm.step(kDegradedLost);  // an interruption restarts the hold
  for (int i = 0; i < hold - 1; ++i) {
    assert_true(mm.step(kAllOk) == Mode::kDegraded);
  }
  assert_true(mm.step(kAllOk) == Mode::kActive);
  printf("degraded -> active after %d cycles of valid inputs\n", hold);
}

void test_mode_fault_to_degraded_when_ego_returns(void**) {
  ModeManager mm;
  mm.reset();
  mm.step(kAllOk);
  mm.step(kFaultLost);
  assert_true(mm.step(kFaultLost) == Mode::kFault);
  assert_true(mm.step(kNothing) == Mode::kFault);
  assert_true(mm.step(kDegradedLost) == Mode::kDegraded);  // ego back, others still missing
  mm.step(kFaultLost);
  assert_true(mm.step(kAllOk) == Mode::kDegraded);  // never straight back to active
  assert_int_equal(mm.transitions(), 5);
}

void test_mode_reset_returns_to_init(void**) {
  ModeManager mm;
  mm.reset();
  mm.step(kAllOk);
  mm.step(kFaultLost);
  mm.reset();
  assert_true(mm.mode() == Mode::kInit);
}

// The ego estimate, against the kinematic model written again in double (Eq. 1-4): with ego
// motion lost for 1 s the speed and yaw are predicted under the measured wheel angle and a_x,
// while the measured position is taken as it comes; back valid, the measurement wins at once.
void test_ego_estimate_predicts_the_lost_part_and_takes_the_measured_one(void**) {
  EgoEstimate est;
  est.configure(vehicle::kDefaultParams, Period::from_double(0.01));
  EgoMeasurement m{};
  m.motion_valid = m.pose_valid = m.steer_valid = m.powertrain_valid = true;
  m.measured = vehicle::State{MetersPerSecond::from_double(12.0), Radians::from_double(0.02),
                              Meters::from_double(-100.0), Meters::from_double(-3.0)};
  m.delta_meas = Radians::from_double(0.01);
  m.a_meas = MetersPerSecond2::from_double(-2.0);
  est.step(m);
  assert_true(est.seeded());
  m.motion_valid = false;  // speed and yaw are predicted from here on
  const double L = params::kVehicle.b_f + params::kVehicle.b_r, br = params::kVehicle.b_r;
  double v = 12.0, yaw = 0.02;
  for (int k = 0; k < 100; ++k) {
    const double beta = std::atan(br / L * std::tan(0.01));
    yaw += 0.01 * v * std::tan(beta) / br;  // Eq. 2
    v += 0.01 * -2.0;
    est.step(m);
  }
  printf("ego estimate after 1 s without ego motion: v %.4f (double %.4f) m/s, yaw %.5f (double %.5f) rad\n",
         est.state().v_x.to_double(), v, est.state().yaw.to_double(), yaw);
  HLAD_ASSERT_NEAR(est.state().v_x.to_double(), v, 1e-3);
  HLAD_ASSERT_NEAR(est.state().yaw.to_double(), yaw, 2e-4);
  HLAD_ASSERT_NEAR(est.state().y.to_double(), -3.0, 1e-9);  // the pose is still measured
  m.motion_valid = true;
  est.step(m);
  HLAD_ASSERT_NEAR(est.state().v_x.to_double(), 12.0, 1e-9);
  HLAD_ASSERT_NEAR(est.state().yaw.to_double(), 0.02, 1e-6);
}

// A lost track moves on at its last speed for exactly track_coast cycles, then is unknown; an
// empty slot by sound frames is not coasted.
void test_track_coast_predicts_for_the_coast_time_then_forgets(void**) {
  TrackCoast tc;
  tc.configure(100, Period::from_double(0.01));
  CoastedTrack t{};
  t.x = Meters::from_double(-120.0);
  t.y = Meters::from_double(1.0);
  t.v_x = MetersPerSecond::from_double(10.0);
  t.track_id = 7;
  tc.live(0, t);
  tc.live(1, t);
  for (int k = 0; k < 100; ++k) {
    tc.lost(0);
    assert_true(tc.track(0).valid && !tc.track(0).live);
  }
  HLAD_ASSERT_NEAR(tc.track(0).x.to_double(), -110.0, 1e-3);  // 1 s at 10 m/s
  tc.lost(0);
  assert_false(tc.track(0).valid);
  tc.clear(1);
  assert_false(tc.track(1).valid);
  tc.lost(1);
  assert_false(tc.track(1).valid);  // nothing to coast
}

// The controlled stop is due after degraded_stop_after outside active (fault time counted), in
// degraded only; active resets the time.
void test_mrm_timer_counts_outside_active(void**) {
  MrmTimer t;
  t.configure(kDefaultParams.degraded_stop_cycles);
  assert_int_equal(kDefaultParams.degraded_stop_cycles, 1000);  // 10 s at 10 ms
  for (int k = 0; k < 400; ++k) assert_false(t.step(Mode::kFault));
  for (int k = 0; k < 599; ++k) assert_false(t.step(Mode::kDegraded));
  assert_true(t.step(Mode::kDegraded));
  assert_false(t.step(Mode::kFault));  // fault brakes anyway: no controlled stop there
  assert_true(t.step(Mode::kDegraded));
  assert_false(t.step(Mode::kActive));
  assert_false(t.step(Mode::kDegraded));
}

void test_arbitrate_commands_per_mode(void**) {
  const Params& p = kDefaultParams;
  const Requests nominal{Radians::from_double(0.02), MetersPerSecond2::from_double(1.5), true, false};
  const Requests braking{Radians::from_double(0.02), MetersPerSecond2::from_double(-3.5), true, false};
  Requests r = arbitrate(p, Mode::kInit, nominal, false);
  assert_false(r.active);
  r = arbitrate(p, Mode::kActive, nominal, false);
  assert_true(r.active && r.delta_f == nominal.delta_f && r.a_x == nominal.a_x);
  // degraded: the controllers' requests (the known traffic followed, no braking without a reason)
  r = arbitrate(p, Mode::kDegraded, nominal, false);
  assert_true(r.active && !r.emergency && r.delta_f == nominal.delta_f && r.a_x == nominal.a_x);
  // ... and once the controlled stop is due at most -2 m/s^2, harder when the traffic asks for it
  r = arbitrate(p, Mode::kDegraded, nominal, true);
  assert_true(r.active && r.delta_f == nominal.delta_f);
  HLAD_ASSERT_NEAR(r.a_x.to_double(), -2.0, 1e-9);
  r = arbitrate(p, Mode::kDegraded, braking, true);
  HLAD_ASSERT_NEAR(r.a_x.to_double(), -3.5, 1e-9);
  // fault: steering on the best estimate (the car held straight in its lane), at most -3 m/s^2
  r = arbitrate(p, Mode::kFault, nominal, false);
  assert_true(r.active && r.emergency);
  assert_true(r.delta_f == nominal.delta_f);
  HLAD_ASSERT_NEAR(r.a_x.to_double(), -3.0, 1e-9);
  r = arbitrate(p, Mode::kFault, braking, false);
  HLAD_ASSERT_NEAR(r.a_x.to_double(), -3.5, 1e-9);
}

// ---- limits ---------------------------------------------------------------------------------

// Steady-state lateral acceleration of the kinematic model (Eq. 1-4), written independently.
double lateral_accel(double v, double delta) {
  const double L = params::kVehicle.b_f + params::kVehicle.b_r;
  const double beta = std::atan(params::kVehicle.b_r / L * std::tan(delta));
  const double r = v * std::tan(beta) / params::kVehicle.b_r;  // Eq. 2
  const double speed = v / std::cos(beta);                     // Eq. 3-4: |(dX, dY)|
  return speed * r;
}

void test_limit_speed_angle_bound_gives_3_mps2(void**) {
  const double speeds[] = {3.0, 5.0, 8.0, 12.0, 16.67, 25.0, 40.0};
  for (double v : speeds) {
    const double bound = speed_angle_limit(kDefaultParams, MetersPerSecond::from_double(v)).to_double();
    const double ay = lateral_accel(v, bound);
    printf("v = %5.2f m/s: delta bound %.5f rad, a_y at the bound %.4f m/s^2\n", v, bound, ay);
    if (bound < 0.5 - 1e-6) {
      HLAD_ASSERT_NEAR(ay, 3.0, 1e-3);  // the bound is where a_y reaches a_lat_max
      assert_true(ay <= 3.0 + 2e-4);
    } else {
      assert_true(ay <= 3.0 + 1e-6);
    }
  }
  // slow: the absolute bound applies
  HLAD_ASSERT_NEAR(speed_angle_limit(kDefaultParams, MetersPerSecond::from_double(1.0)).to_double(), 0.5,
                   1e-7);
  HLAD_ASSERT_NEAR(speed_angle_limit(kDefaultParams, MetersPerSecond::zero()).to_double(), 0.5, 1e-7);
}

void test_limit_absolute_angle_and_rate(void**) {
  OutputLimiter lim;
  lim.reset();
  LimiterInputs in{};
  in.v_x = MetersPerSecond::from_double(2.0);  // slow: 0.5 rad is the binding bound
  in.req = Requests{Radians::from_double(0.9), MetersPerSecond2::zero(), true, false};
  LimiterOutputs out{};
  const double step = params::kSupervisor.delta_rate_max * params::kControl.cycle_time;
  out = lim.step(in);
  HLAD_ASSERT_NEAR(out.delta_f.to_double(), step, 1e-6);  // rate-limited first step
  assert_true(out.delta_limited);
  double prev = out.delta_f.to_double();
  for (int i = 0; i < 300; ++i) {
    out = lim.step(in);
    assert_true(out.delta_f.to_double() - prev <= step + 1e-6);
    prev = out.delta_f.to_double();
  }
  HLAD_ASSERT_NEAR(out.delta_f.to_double(), 0.5, 1e-7);  // never beyond 0.5 rad
  in.req.delta_f = Radians::from_double(-0.9);
  out = lim.step(in);
  HLAD_ASSERT_NEAR(out.delta_f.to_double(), 0.5 - step, 1e-6);
}

void test_limit_speed_bound_wins_over_rate_when_speed_rises(void**) {
  OutputLimiter lim;
  lim.reset();
  LimiterInputs in{};
  in.v_x = MetersPerSecond::from_double(3.0);
  in.req = Requests{Radians::from_double(0.4), MetersPerSecond2::zero(), true, false};
  for (int i = 0; i < 200; ++i) {
    lim.step(in);
  }
  in.v_x = MetersPerSecond::from_double(12.0);
  const LimiterOutputs out = lim.step(in);
  const double bound = speed_angle_limit(kDefaultParams, in.v_x).to_double();
  HLAD_ASSERT_NEAR(out.delta_f.to_double(), bound, 1e-7);
  assert_true(lateral_accel(12.0, out.delta_f.to_double()) <= 3.0 + 3e-3);
}

void test_limit_accel_range_and_jerk(void**) {
  OutputLimiter lim;
  lim.reset();
  LimiterInputs in{};
  in.v_x = MetersPerSecond::from_double(12.0);
  in.req = Requests{Radians::zero(), MetersPerSecond2::from_double(-8.0), true, false};
  const double jstep = params::kSupervisor.jerk_max * params::kControl.cycle_time;
  LimiterOutputs out = lim.step(in);
  HLAD_ASSERT_NEAR(out.a_x.to_double(), -jstep, 1e-4);
  for (int i = 0; i < 200; ++i) {
    out = lim.step(in);
  }
  HLAD_ASSERT_NEAR(out.a_x.to_double(), params::kSupervisor.a_x_min, 1e-9);  // -4, not -8
  in.req.a_x = MetersPerSecond2::from_double(5.0);
  for (int i = 0; i < 300; ++i) {
    out = lim.step(in);
  }
  HLAD_ASSERT_NEAR(out.a_x.to_double(), params::kSupervisor.a_x_max, 1e-9);  // +2, not +5
  // fault: the emergency jerk bound
  in.req = Requests{Radians::zero(), MetersPerSecond2::from_double(-3.0), true, true};
  out = lim.step(in);
  HLAD_ASSERT_NEAR(out.a_x.to_double(), 2.0 - params::kSupervisor.jerk_fault * params::kControl.cycle_time,
                   1e-4);
}

void test_limit_track_makes_engagement_bumpless(void**) {
  OutputLimiter lim;
  lim.reset();
  lim.track(Radians::from_double(0.03), MetersPerSecond2::from_double(-0.5));
  LimiterInputs in{};
  in.v_x = MetersPerSecond::from_double(12.0);
  in.req = Requests{Radians::from_double(0.03), MetersPerSecond2::from_double(-0.5), true, false};
  const LimiterOutputs out = lim.step(in);
  HLAD_ASSERT_NEAR(out.delta_f.to_double(), 0.03, 1e-7);
  HLAD_ASSERT_NEAR(out.a_x.to_double(), -0.5, 1e-4);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_supervisor_check_table_matches_contract),
      cmocka_unit_test(test_supervisor_first_good_frame_validates_message),
      cmocka_unit_test(test_supervisor_timeout_invalidates_message),
      cmocka_unit_test(test_supervisor_bad_checksum_rejected_and_counted),
      cmocka_unit_test(test_supervisor_bad_length_rejected),
      cmocka_unit_test(test_supervisor_frozen_counter_rejected),
      cmocka_unit_test(test_supervisor_counter_jump_beyond_max_rejected),
      cmocka_unit_test(test_supervisor_out_of_range_rejected),
      cmocka_unit_test(test_supervisor_empty_object_slot_is_not_range_checked),
      cmocka_unit_test(test_supervisor_object_dy_spans_eight_lanes),
      cmocka_unit_test(test_supervisor_five_rejections_in_a_row_invalidate),
      cmocka_unit_test(test_supervisor_rejection_count_saturates),
      cmocka_unit_test(test_supervisor_interleaved_good_frames_reset_the_rejection_run),
      cmocka_unit_test(test_supervisor_recovery_needs_consecutive_good_frames),
      cmocka_unit_test(test_supervisor_recovery_after_a_rejection_run_reseeds_the_counter),
      cmocka_unit_test(test_supervisor_frozen_counter_stays_invalid),
      cmocka_unit_test(test_supervisor_class_ok_follows_loss_class),
      cmocka_unit_test(test_mode_init_waits_for_all_inputs),
      cmocka_unit_test(test_mode_active_to_degraded_and_fault),
      cmocka_unit_test(test_mode_degraded_to_fault),
      cmocka_unit_test(test_mode_degraded_to_active_after_hold),
      cmocka_unit_test(test_mode_fault_to_degraded_when_ego_returns),
      cmocka_unit_test(test_mode_reset_returns_to_init),
      cmocka_unit_test(test_ego_estimate_predicts_the_lost_part_and_takes_the_measured_one),
      cmocka_unit_test(test_track_coast_predicts_for_the_coast_time_then_forgets),
      cmocka_unit_test(test_mrm_timer_counts_outside_active),
      cmocka_unit_test(test_arbitrate_commands_per_mode),
      cmocka_unit_test(test_limit_speed_angle_bound_gives_3_mps2),
      cmocka_unit_test(test_limit_absolute_angle_and_rate),
      cmocka_unit_test(test_limit_speed_bound_wins_over_rate_when_speed_rises),
      cmocka_unit_test(test_limit_accel_range_and_jerk),
      cmocka_unit_test(test_limit_track_makes_engagement_bumpless),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
