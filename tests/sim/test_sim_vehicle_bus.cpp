// The plant's CAN side: sensor schedule, E2E sealing, SecOC and content of the vehicle frames
// (decoded with the generated codec), and the actuator side's checks of the ECU's commands:
// checksum, SecOC (a second sender with a valid checksum and the right counter and freshness but
// no key, replays), counter sequence, timeout, the fallback after unauthentic frames in a row.
#include <cmath>
#include <map>
#include <vector>

#include "firmware/cycle/secured_links.hpp"
#include "firmware/secoc/test_key.hpp"
#include "hlad/can_codec.hpp"
#include "host_sim/loop/scripted_world.hpp"
#include "host_sim/loop/vehicle_bus.hpp"
#include "tests/cmocka_cxx.hpp"

using namespace hlad;
using namespace hlad::sim;

namespace {

struct Scene {
  Vehicle host, v2, v3;
  Scene() {
    host.state = {12.0, 0.01, -100.0, -3.0};
    v2.state = {10.0, 0.0, -120.0, 1.0};
    v3.state = {5.0, 0.0, -65.0, -3.0};
  }
  // V2 and V3 as the scripted world reports them.
  std::vector<WorldObject> objects() const {
    std::vector<WorldObject> o(2);
    o[0].track_id = kTrackIdV2;
    o[0].state = v2.state;
    o[1].track_id = kTrackIdV3;
    o[1].state = v3.state;
    return o;
  }
};

void test_sensors_publish_each_frame_at_its_dbc_period(void** /*state*/) {
  Scene w;
  SensorPublisher p;
  p.provision(secoc::testing::kTestKey);
  secoc::Cmac cmac;
  cmac.configure(secoc::testing::kTestKey);
  secoc::Receiver ecu;  // the ECU's view of the status frames
  ecu.configure(hlad::ecu::status_receiver(&cmac));
  int authentic = 0;
  std::map<uint32_t, int> count;
  std::map<uint32_t, int> last_counter;
  for (uint32_t k = 0; k < 100; ++k) {  // 1 s
    std::vector<hal::CanFrame> out;
    p.publish(k, w.host, w.objects(), &out);
    for (const auto& f : out) {
      ++count[f.id];
      assert_int_equal(f.dlc, 8);
      assert_true(can::e2e_checksum_ok(f.id, f.data, f.dlc));
      const int c = (f.data[6] >> 4) & 0x0F;
      if (last_counter.count(f.id)) assert_int_equal(c, (last_counter[f.id] + 1) & 0x0F);
      last_counter[f.id] = c;
      if (f.id == can::VehFreshnessSync::kId) {
        can::VehFreshnessSync m{};
        assert_int_equal(can::unpack(f.data, f.dlc, &m), can::DecodeStatus::kOk);
        ecu.on_sync(uint64_t{m.freshness_lo} | (uint64_t{m.freshness_hi} << 24));
      }
      if (f.id == can::VehSteerStatus::kId || f.id == can::VehPowertrainStatus::kId) {
        const hal::CanFrame* one[1] = {&f};
        secoc::Verdict v;
        ecu.verify(one, 1, &v, 1);
        authentic += v == secoc::Verdict::kAuthentic;
      }
    }
  }
  assert_int_equal(authentic, 200);  // every status frame authenticated, from the first cycle
  assert_int_equal(count[can::VehFreshnessSync::kId], 10);
  // 10 ms frames: 100 per second; object slots (20 ms): 50; lane info (100 ms): 10.
  assert_int_equal(count[can::VehEgoMotion::kId], 100);
  assert_int_equal(count[can::VehEgoPose::kId], 100);
  assert_int_equal(count[can::VehSteerStatus::kId], 100);
  assert_int_equal(count[can::VehPowertrainStatus::kId], 100);
  assert_int_equal(count[can::VehLaneInfo::kId], 10);
  for (uint32_t id = 0x200; id <= 0x207; ++id) assert_int_equal(count[id], 50);
}

void test_sensor_frames_carry_the_plant_state_and_relative_object_offsets(void** /*state*/) {
  Scene w;
  SensorPublisher p;
  std::vector<hal::CanFrame> out;
  p.publish(0, w.host, w.objects(), &out);
  bool saw_motion = false, saw_pose = false, saw_v2 = false, saw_v3 = false, saw_empty = false;
  for (const auto& f : out) {
    if (f.id == can::VehEgoMotion::kId) {
      can::VehEgoMotion m{};
      assert_int_equal(can::unpack(f.data, f.dlc, &m), can::DecodeStatus::kOk);
      HLAD_ASSERT_NEAR(m.vx.to_double(), 12.0, 0.005);
      HLAD_ASSERT_NEAR(m.yaw.to_double(), 0.01, 1e-4);
      saw_motion = true;
    } else if (f.id == can::VehEgoPose::kId) {
      can::VehEgoPose m{};
      assert_int_equal(can::unpack(f.data, f.dlc, &m), can::DecodeStatus::kOk);
      HLAD_ASSERT_NEAR(m.pos_x.to_double(), -100.0, 1e-3);
      HLAD_ASSERT_NEAR(m.pos_y.to_double(), -3.0, 1e-3);
      saw_pose = true;
    } else if (f.id == can::VehObjMotion0::kId) {  // slot 0 = V2: 20 m behind, 4 m left
      can::VehObjMotion0 m{};
      assert_int_equal(can::unpack(f.data, f.dlc, &m), can::DecodeStatus::kOk);
      HLAD_ASSERT_NEAR(m.dx.to_double(), -20.0, 0.005);
      HLAD_ASSERT_NEAR(m.dy.to_double(), 4.0, 0.005);
      HLAD_ASSERT_NEAR(m.vx.to_double(), 10.0, 0.005);
      assert_int_equal(m.track_id, kTrackIdV2);
      assert_true(m.valid);
      saw_v2 = true;
    } else if (f.id == can::VehObjMotion1::kId) {  // slot 1 = V3: 35 m ahead, same lane
      can::VehObjMotion1 m{};
      assert_int_equal(can::unpack(f.data, f.dlc, &m), can::DecodeStatus::kOk);
      HLAD_ASSERT_NEAR(m.dx.to_double(), 35.0, 0.005);
      HLAD_ASSERT_NEAR(m.dy.to_double(), 0.0, 0.005);
      assert_int_equal(m.track_id, kTrackIdV3);
      saw_v3 = true;
    } else if (f.id == can::VehObjMotion2::kId) {
      can::VehObjMotion2 m{};
      can::unpack(f.data, f.dlc, &m);
      assert_false(m.valid);
      saw_empty = true;
    } else if (f.id == can::VehLaneInfo::kId) {
      can::VehLaneInfo m{};
      assert_int_equal(can::unpack(f.data, f.dlc, &m), can::DecodeStatus::kOk);
      HLAD_ASSERT_NEAR(m.lane_centre_y.to_double(), -3.0, 1e-3);
      assert_int_equal(m.lane_index, 0);
      assert_int_equal(m.lane_count, 2);
    }
  }
  assert_true(saw_motion && saw_pose && saw_v2 && saw_v3 && saw_empty);
}

// The ECU's side of the commands: sealed with COUNTER, FRESHNESS, MAC (the test key) and CHECKSUM.
struct Commander {
  secoc::Cmac cmac;
  secoc::Transmitter tx;
  uint8_t counter = 0;
  Commander() {
    cmac.configure(secoc::testing::kTestKey);
    tx.configure(secoc::TxParams{&cmac, 0U, 10});
  }
  hal::CanFrame sync() const {
    can::EcuFreshnessSync m{};
    m.freshness_lo = static_cast<uint32_t>(tx.freshness() & 0xFFFFFFU);
    m.freshness_hi = static_cast<uint32_t>(tx.freshness() >> 24);
    hal::CanFrame f;
    f.id = m.kId;
    f.dlc = 8;
    can::pack(m, f.data);
    can::e2e_seal(f.id, f.data, f.dlc);
    return f;
  }
  uint8_t accel_counter = 0;
  // This cycle's acceleration command; call before steer(), which ends the cycle (both carry the
  // cycle's freshness value).
  hal::CanFrame accel(double a, bool active = true) {
    can::EcuAccelCmd m{};
    m.accel_req = Q16::from_double(a);
    m.accel_req_active = active;
    m.counter = accel_counter;
    accel_counter = static_cast<uint8_t>((accel_counter + 1) & 15);
    hal::CanFrame f;
    f.id = m.kId;
    f.dlc = 8;
    can::pack(m, f.data);
    tx.protect(&f, can::EcuAccelCmd::kDataId);
    can::e2e_seal(f.id, f.data, f.dlc);
    return f;
  }
  // This cycle's steering command (the counter and the freshness advance).
  hal::CanFrame steer(double angle, bool active = true) {
    can::EcuSteeringCmd m{};
    m.steer_angle_req = Q16::from_double(angle);
    m.steer_req_active = active;
    m.counter = counter;
    counter = static_cast<uint8_t>((counter + 1) & 15);
    hal::CanFrame f;
    f.id = m.kId;
    f.dlc = 8;
    can::pack(m, f.data);
    tx.protect(&f, can::EcuSteeringCmd::kDataId);
    can::e2e_seal(f.id, f.data, f.dlc);
    tx.end_cycle();
    return f;
  }
};

// A gateway with the test key, synchronised on the ECU's first sync frame.
ActuatorGateway gateway(const Commander& ecu) {
  ActuatorGateway g;
  g.provision(secoc::testing::kTestKey);
  g.on_frame(ecu.sync(), 0);
  return g;
}

// An attacker's frame: another angle, the next COUNTER and FRESHNESS (both public), a valid
// CHECKSUM, a guessed MAC.
hal::CanFrame forged(const hal::CanFrame& ecu_frame, double angle, uint32_t guess) {
  can::EcuSteeringCmd m{};
  (void)can::unpack(ecu_frame.data, 8, &m);
  m.steer_angle_req = Q16::from_double(angle);
  m.counter = static_cast<uint8_t>((m.counter + 1) & 15);
  hal::CanFrame f = ecu_frame;
  can::pack(m, f.data);
  secoc::write_secured_fields(f.data, static_cast<uint8_t>(secoc::truncated_freshness(ecu_frame.data) + 1),
                              guess & 0xFFFFFFU);
  can::e2e_seal(f.id, f.data, f.dlc);
  return f;
}

void test_actuators_accept_a_valid_command_sequence(void** /*state*/) {
  Commander ecu;
  ActuatorGateway g = gateway(ecu);
  for (uint32_t k = 0; k < 40; ++k) {
    g.on_frame(ecu.steer(0.01 * (k % 5)), k * 10000u);
    g.supervise(k * 10000u);
  }
  HLAD_ASSERT_NEAR(g.steer_target(), 0.04, 1e-4);
  assert_int_equal(g.e2e().accepted, 40);
  assert_int_equal(
      g.e2e().checksum_errors + g.e2e().counter_errors + g.e2e().timeouts + g.e2e().auth_failures, 0);
}

void test_actuators_reject_a_bad_checksum_and_keep_the_last_command(void** /*state*/) {
  Commander ecu;
  ActuatorGateway g = gateway(ecu);
  g.on_frame(ecu.steer(0.05), 0);
  g.supervise(0);
  hal::CanFrame bad = ecu.steer(0.3);
  bad.data[7] ^= 0x01;
  g.on_frame(bad, 10000);
  g.supervise(10000);
  assert_int_equal(g.e2e().checksum_errors, 1);
  HLAD_ASSERT_NEAR(g.steer_target(), 0.05, 1e-4);
}

void test_actuators_detect_a_spoofing_second_sender(void** /*state*/) {
  // The ECU counts 0,1,2,...; a second sender injects frames with a valid checksum and its own
  // counter (here 8, 9, ...) but no key: every injected frame fails its MAC and is rejected before
  // the counter check, so the ECU's sequence is untouched and every ECU frame is applied.
  Commander ecu;
  ActuatorGateway g = gateway(ecu);
  uint8_t spoof = 8;
  int injected = 0;
  for (int k = 0; k < 20; ++k) {
    const hal::CanFrame e = ecu.steer(0.0);
    g.on_frame(e, k * 10000u);
    if (k % 5 == 4) {
      hal::CanFrame s = forged(e, 0.4, 0x5A5A5AU + static_cast<uint32_t>(k));
      s.data[6] = static_cast<uint8_t>((s.data[6] & 0x0F) | (spoof << 4));
      can::e2e_seal(s.id, s.data, s.dlc);
      g.on_frame(s, k * 10000u + 5000u);
      spoof = static_cast<uint8_t>((spoof + 1) & 15);
      ++injected;
    }
    g.supervise(k * 10000u + 5000u);
    HLAD_ASSERT_NEAR(g.steer_target(), 0.0, 1e-9);  // the spoofed 0.4 rad never reaches the wheels
  }
  assert_int_equal(g.e2e().auth_failures, injected);
  assert_int_equal(g.e2e().accepted, 20);  // the ECU's commands kept being applied
  assert_int_equal(g.e2e().counter_errors, 0);
  assert_true(g.steer_following());
  std::printf("spoofing: %d frames injected, %u failed SecOC, %u ECU frames accepted\n", injected,
              g.e2e().auth_failures, g.e2e().accepted);
}

void test_forged_and_replayed_frames_beside_the_ecus_are_never_applied(void** /*state*/) {
  Commander ecu;
  ActuatorGateway g = gateway(ecu);
  std::vector<hal::CanFrame> recorded;
  for (int k = 0; k < 300; ++k) {
    const hal::CanFrame e = ecu.steer(0.02);
    recorded.push_back(e);
    g.on_frame(e, static_cast<uint64_t>(k) * 10000u);
  }
  for (int k = 300; k < 600; ++k) {  // beside each ECU frame: a forgery, then a replay
    const uint64_t t = static_cast<uint64_t>(k) * 10000u;
    const hal::CanFrame e = ecu.steer(0.01);
    g.on_frame(e, t);
    g.on_frame(forged(e, 0.3, static_cast<uint32_t>(k) * 2654435761U), t + 1000);
    g.on_frame(recorded[static_cast<size_t>(k - 300)], t + 2000);
    g.supervise(t + 5000);
    assert_true(g.commands().steer_active);
    assert_true(g.steer_following());
    HLAD_ASSERT_NEAR(g.steer_target(), 0.01, 1e-4);  // always the ECU's
  }
  assert_int_equal(g.e2e().auth_failures, 600);
  assert_true(g.e2e().stale > 0);  // replays rejected by the freshness window without a MAC
  assert_int_equal(g.e2e().auth_fallbacks, 0);
  assert_int_equal(g.e2e().accepted, 600);
}

// The ECU silenced, forgeries in its place: after kAuthFailuresToFallback in a row the request is
// withdrawn (before the 50 ms timeout) and faded out as after a timeout, and the status reports
// that the commands are not applied; the ECU's next authentic frame (its COUNTER 1..4 ahead, the
// frames lost meanwhile) continues the established sequence and restores it.
void test_actuators_fall_back_after_unauthentic_frames_in_a_row(void** /*state*/) {
  Commander ecu;
  ActuatorGateway g = gateway(ecu);
  hal::CanFrame e = ecu.steer(0.1);
  g.on_frame(e, 0);
  g.supervise(0);
  assert_true(g.commands().steer_active);
  for (int k = 1; k <= kAuthFailuresToFallback; ++k) {  // silenced ECU, forgeries in its place
    e = forged(e, 0.3, static_cast<uint32_t>(k));
    g.on_frame(e, static_cast<uint64_t>(k) * 10000u);
    g.supervise(static_cast<uint64_t>(k) * 10000u);
    assert_int_equal(g.commands().steer_active, k < kAuthFailuresToFallback);  // before the timeout
    assert_int_equal(g.steer_following(), k < kAuthFailuresToFallback);
  }
  HLAD_ASSERT_NEAR(g.steer_target(), 0.1, 1e-4);  // the fade-out starts from the last applied value
  assert_int_equal(g.e2e().auth_fallbacks, 1);
  assert_int_equal(g.e2e().timeouts, 0);
  const uint64_t t_fb = static_cast<uint64_t>(kAuthFailuresToFallback) * 10000u;
  g.supervise(t_fb + static_cast<uint64_t>(kFallbackRampS * 1e6));  // the ramp done
  HLAD_ASSERT_NEAR(g.steer_target(), 0.0, 1e-12);
  for (int k = 0; k < 2; ++k) ecu.steer(0.0);  // the ECU's lost frames
  const uint64_t t_back = t_fb + static_cast<uint64_t>(kFallbackRampS * 1e6) + 10000u;
  g.on_frame(ecu.steer(0.1), t_back);  // authentic, COUNTER 3 ahead: continues the sequence
  g.supervise(t_back);
  assert_true(g.commands().steer_active);
  assert_true(g.steer_following());
  HLAD_ASSERT_NEAR(g.steer_target(), 0.1, 1e-4);
}

void test_actuators_accept_up_to_three_lost_frames_not_a_repeat(void** /*state*/) {
  // Authentic frames (the ECU's key, fresh freshness values) with the COUNTER set by hand: the
  // counter rule behind SecOC.
  Commander ecu;
  ActuatorGateway g = gateway(ecu);
  ecu.counter = 3;
  g.on_frame(ecu.steer(0.01), 0);
  ecu.counter = 3;
  g.on_frame(ecu.steer(0.02), 10000);  // a repeat: rejected
  ecu.counter = 7;
  g.on_frame(ecu.steer(0.03), 20000);  // three frames lost (advance 4): accepted
  ecu.counter = 12;
  g.on_frame(ecu.steer(0.04), 30000);  // advance 5: rejected, the sequence kept
  ecu.counter = 8;
  g.on_frame(ecu.steer(0.05), 40000);  // continues 7: accepted
  g.supervise(40000);
  assert_int_equal(g.e2e().auth_failures, 0);
  assert_int_equal(g.e2e().counter_errors, 2);
  assert_int_equal(g.e2e().accepted, 3);
  HLAD_ASSERT_NEAR(g.steer_target(), 0.05, 1e-4);
}

// A lost stream: the request fades out over kFallbackRampS (steering to straight, a_x to the
// brake system's fallback deceleration), the status reports that the commands are not applied,
// and fresh frames restore the stream (a new sequence after the timeout).
void test_actuators_withdraw_a_command_after_its_timeout_by_a_ramp(void** /*state*/) {
  Commander ecu;
  ActuatorGateway g = gateway(ecu);
  g.on_frame(ecu.accel(1.0), 0);
  g.on_frame(ecu.steer(0.1), 0);
  g.supervise(50000);  // exactly the 50 ms timeout: still valid
  HLAD_ASSERT_NEAR(g.steer_target(), 0.1, 1e-4);
  HLAD_ASSERT_NEAR(g.accel_target(), 1.0, 1e-3);
  assert_true(g.steer_following() && g.accel_following());
  g.supervise(60000);  // timed out: the ramp starts from the last applied value
  assert_int_equal(g.e2e().timeouts, 2);
  assert_false(g.steer_following() || g.accel_following());
  HLAD_ASSERT_NEAR(g.steer_target(), 0.1, 1e-4);
  g.supervise(60000 + static_cast<uint64_t>(0.5 * kFallbackRampS * 1e6));  // halfway
  HLAD_ASSERT_NEAR(g.steer_target(), 0.05, 1e-4);
  HLAD_ASSERT_NEAR(g.accel_target(), 0.5 * (1.0 + kFallbackDecel), 1e-3);
  g.supervise(60000 + static_cast<uint64_t>(2.0 * kFallbackRampS * 1e6));  // done, and held
  HLAD_ASSERT_NEAR(g.steer_target(), 0.0, 1e-12);
  HLAD_ASSERT_NEAR(g.accel_target(), kFallbackDecel, 1e-12);
  for (int k = 0; k < 5; ++k) ecu.steer(0.0);  // the frames lost meanwhile: the COUNTER jumps
  g.on_frame(ecu.steer(0.1), 3000000);         // fresh frames, a new sequence: restored
  g.supervise(3000000);
  HLAD_ASSERT_NEAR(g.steer_target(), 0.1, 1e-4);
  assert_true(g.steer_following());
}

// Before the ECU has ever driven the car, nothing is faded to a braking fallback.
void test_actuators_never_engaged_apply_nothing(void** /*state*/) {
  ActuatorGateway g;
  g.provision(secoc::testing::kTestKey);
  for (uint64_t t = 0; t < 2000000; t += 10000) g.supervise(t);
  HLAD_ASSERT_NEAR(g.steer_target(), 0.0, 0.0);
  HLAD_ASSERT_NEAR(g.accel_target(), 0.0, 0.0);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_sensors_publish_each_frame_at_its_dbc_period),
      cmocka_unit_test(test_sensor_frames_carry_the_plant_state_and_relative_object_offsets),
      cmocka_unit_test(test_actuators_accept_a_valid_command_sequence),
      cmocka_unit_test(test_actuators_reject_a_bad_checksum_and_keep_the_last_command),
      cmocka_unit_test(test_actuators_detect_a_spoofing_second_sender),
      cmocka_unit_test(test_forged_and_replayed_frames_beside_the_ecus_are_never_applied),
      cmocka_unit_test(test_actuators_fall_back_after_unauthentic_frames_in_a_row),
      cmocka_unit_test(test_actuators_accept_up_to_three_lost_frames_not_a_repeat),
      cmocka_unit_test(test_actuators_withdraw_a_command_after_its_timeout_by_a_ramp),
      cmocka_unit_test(test_actuators_never_engaged_apply_nothing),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
