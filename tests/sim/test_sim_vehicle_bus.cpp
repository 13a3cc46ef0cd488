// The plant's CAN side: sensor schedule, E2E sealing and content of the vehicle frames (decoded
// with the generated codec), and the actuator side's E2E check of the ECU's commands: checksum,
// counter sequence (a second sender with a valid checksum but its own counter is detected), timeout.
#include <cmath>
#include <map>
#include <vector>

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
    }
  }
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

hal::CanFrame steer_frame(double angle, uint8_t counter, bool active = true) {
  can::EcuSteeringCmd m{};
  m.steer_angle_req = Q16::from_double(angle);
  m.steer_req_active = active;
  m.counter = counter;
  hal::CanFrame f;
  f.id = m.kId;
  f.dlc = 8;
  can::pack(m, f.data);
  can::e2e_seal(f.id, f.data, f.dlc);
  return f;
}

void test_actuators_accept_a_valid_command_sequence(void** /*state*/) {
  ActuatorGateway g;
  for (uint8_t k = 0; k < 40; ++k) {
    g.on_frame(steer_frame(0.01 * (k % 5), static_cast<uint8_t>(k & 15)), k * 10000u);
    g.supervise(k * 10000u);
  }
  HLAD_ASSERT_NEAR(g.steer_target(), 0.04, 1e-4);
  assert_int_equal(g.e2e().accepted, 40);
  assert_int_equal(g.e2e().checksum_errors + g.e2e().counter_errors + g.e2e().timeouts, 0);
}

hal::CanFrame accel_frame(double a, uint8_t counter, bool active = true) {
  can::EcuAccelCmd m{};
  m.accel_req = Q16::from_double(a);
  m.accel_req_active = active;
  m.counter = counter;
  hal::CanFrame f;
  f.id = m.kId;
  f.dlc = 8;
  can::pack(m, f.data);
  can::e2e_seal(f.id, f.data, f.dlc);
  return f;
}

void test_actuators_reject_a_bad_checksum_and_keep_the_last_command(void** /*state*/) {
  ActuatorGateway g;
  g.on_frame(steer_frame(0.05, 0), 0);
  g.supervise(0);
  hal::CanFrame bad = steer_frame(0.3, 1);
  bad.data[7] ^= 0x01;
  g.on_frame(bad, 10000);
  g.supervise(10000);
  assert_int_equal(g.e2e().checksum_errors, 1);
  HLAD_ASSERT_NEAR(g.steer_target(), 0.05, 1e-4);
}

void test_actuators_detect_a_spoofing_second_sender(void** /*state*/) {
  // The ECU counts 0,1,2,...; a second sender injects frames with a valid checksum and its own
  // counter, running 5 ahead of the ECU's (as the injector's spoofer): no injected frame continues
  // the established sequence, so each is rejected and counted, and the ECU's frames keep being
  // accepted (the sequence is not handed over to the intruder). A counter 1..4 ahead would be
  // taken for lost frames: E2E is no authentication (docs/model.md, "Minimal-risk manoeuvres").
  ActuatorGateway g;
  uint8_t ecu = 0;
  int injected = 0;
  for (int k = 0; k < 20; ++k) {
    g.on_frame(steer_frame(0.01, ecu), k * 10000u);
    if (k % 5 == 4) {
      g.on_frame(steer_frame(0.4, static_cast<uint8_t>((ecu + 5) & 15)), k * 10000u + 5000u);
      ++injected;
    }
    ecu = static_cast<uint8_t>((ecu + 1) & 15);
    g.supervise(k * 10000u + 5000u);
    HLAD_ASSERT_NEAR(g.steer_target(), 0.01, 1e-4);  // the spoofed 0.4 rad never reaches the wheels
  }
  assert_int_equal(g.e2e().counter_errors, static_cast<uint32_t>(injected));
  assert_int_equal(g.e2e().accepted, 20);
  assert_true(g.steer_following());
  std::printf("spoofing: %d frames injected, %u counter violations, %u accepted\n", injected,
              g.e2e().counter_errors, g.e2e().accepted);
}

void test_actuators_accept_up_to_three_lost_frames_not_a_repeat(void** /*state*/) {
  ActuatorGateway g;
  g.on_frame(steer_frame(0.01, 3), 0);
  g.on_frame(steer_frame(0.02, 3), 10000);   // a repeat: rejected
  g.on_frame(steer_frame(0.03, 7), 20000);   // three frames lost (advance 4): accepted
  g.on_frame(steer_frame(0.04, 12), 30000);  // advance 5: rejected, the sequence kept
  g.on_frame(steer_frame(0.05, 8), 40000);   // continues 7: accepted
  g.supervise(40000);
  assert_int_equal(g.e2e().counter_errors, 2);
  assert_int_equal(g.e2e().accepted, 3);
  HLAD_ASSERT_NEAR(g.steer_target(), 0.05, 1e-4);
}

// A lost stream: the request fades out over kFallbackRampS (steering to straight, a_x to the
// brake system's fallback deceleration), the status reports that the commands are not applied,
// and fresh frames restore the stream (a new sequence after the timeout).
void test_actuators_withdraw_a_command_after_its_timeout_by_a_ramp(void** /*state*/) {
  ActuatorGateway g;
  g.on_frame(steer_frame(0.1, 0), 0);
  g.on_frame(accel_frame(1.0, 0), 0);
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
  g.on_frame(steer_frame(0.1, 9), 3000000);  // fresh frames, a new sequence: restored
  g.supervise(3000000);
  HLAD_ASSERT_NEAR(g.steer_target(), 0.1, 1e-4);
  assert_true(g.steer_following());
}

// Before the ECU has ever driven the car, nothing is faded to a braking fallback.
void test_actuators_never_engaged_apply_nothing(void** /*state*/) {
  ActuatorGateway g;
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
      cmocka_unit_test(test_actuators_accept_up_to_three_lost_frames_not_a_repeat),
      cmocka_unit_test(test_actuators_withdraw_a_command_after_its_timeout_by_a_ramp),
      cmocka_unit_test(test_actuators_never_engaged_apply_nothing),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
