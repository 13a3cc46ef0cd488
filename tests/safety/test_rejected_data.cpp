// The data of a rejected frame never reaches the controller: after a sound start (active), frames
// of VEH_EgoPose / VEH_EgoMotion carrying plausible but different values are sent with a wrong
// CHECKSUM, a frozen COUNTER, a wrong length, or (sealed) a value outside the plausibility range;
// each is rejected and the held inputs (Ecu::latest()) keep the last accepted values. Written for
// the mutant `rejected-data-used` of tools/mutation.py, which the other safety tests let survive.
#include "tests/cmocka_cxx.hpp"

#include <cstring>

#include "firmware/cycle/ecu.hpp"
#include "firmware/secoc/test_key.hpp"
#include "hal/loopback/loopback.hpp"
#include "hlad/can_codec.hpp"
#include "tests/busload/vehicle_frames.hpp"

using namespace hlad;
namespace sv = hlad::supervisor;

namespace {

ecu::Ecu g_ecu;

struct Rig {
  hal::LoopbackBus bus;
  hal::LoopbackBus::Endpoint* ecu = bus.open();
  hal::LoopbackBus::Endpoint* veh = bus.open();
  test::VehicleFrames vehicle;
  uint32_t k = 0;
  Rig() {
    g_ecu.configure(ecu::kConfigHlmA);
    (void)g_ecu.provision(secoc::testing::kTestSlot);  // the test key
    (void)ecu::Ecu::install_filters(*ecu);
  }
  // One cycle; `edit` may change the frame of id `target` (return false to send it unchanged).
  template <typename Edit>
  void cycle(uint32_t target, Edit edit) {
    bus.set_time_us(static_cast<uint64_t>(k) * ecu::kCycleUs);
    hal::CanFrame vf[test::kMaxVehicleFrames];
    const int n = vehicle.make(k, vf);
    for (int i = 0; i < n; ++i) {
      if (vf[i].id == target) edit(&vf[i]);
      assert_true(veh->send(vf[i]) == hal::CanStatus::kOk);
    }
    assert_true(veh->send(test::VehicleFrames::sync(k)) == hal::CanStatus::kOk);
    g_ecu.step(*ecu, static_cast<uint64_t>(k) * ecu::kCycleUs);
    hal::CanFrame f;
    while (veh->receive(&f) == hal::CanStatus::kOk) {
    }
    ++k;
  }
  void sound(int cycles) {
    for (int i = 0; i < cycles; ++i) cycle(0, [](hal::CanFrame*) {});
  }
};

// A plausible but different pose: Y = +1.0 (the left lane) instead of -3.0.
void other_pose(hal::CanFrame* f) {
  can::VehEgoPose p{};
  (void)can::unpack(f->data, f->dlc, &p);
  p.pos_y = Q16::from_double(1.0);
  const uint8_t checksum = f->data[7];
  can::pack(p, f->data);
  f->data[7] = checksum;  // the old CHECKSUM: wrong for the new payload
}

void test_rejected_frames_leave_the_held_inputs_unchanged(void**) {
  static Rig rig;
  rig.sound(20);
  assert_true(g_ecu.status().mode == sv::Mode::kActive);
  const double y0 = g_ecu.latest().y.to_double();
  const double v0 = g_ecu.latest().v_x.to_double();
  HLAD_ASSERT_NEAR(y0, -3.0, 1e-3);
  HLAD_ASSERT_NEAR(v0, 12.0, 1e-2);
  uint32_t rejected = g_ecu.status().rx_rejected;

  // 1. Wrong CHECKSUM on a plausible pose.
  rig.cycle(can::VehEgoPose::kId, other_pose);
  assert_int_equal(g_ecu.status().rx_rejected, rejected + 1);
  HLAD_ASSERT_NEAR(g_ecu.latest().y.to_double(), y0, 1e-3);
  rejected = g_ecu.status().rx_rejected;

  // 2. Wrong length (DLC 7) with the plausible pose, resealed over 7 bytes.
  rig.cycle(can::VehEgoPose::kId, [](hal::CanFrame* f) {
    other_pose(f);
    can::e2e_seal(f->id, f->data, 8);
    f->dlc = 7;
  });
  assert_int_equal(g_ecu.status().rx_rejected, rejected + 1);
  HLAD_ASSERT_NEAR(g_ecu.latest().y.to_double(), y0, 1e-3);
  rejected = g_ecu.status().rx_rejected;

  // 3. Sealed, but VX = 60 m/s, outside the plausibility range (v_phys_max).
  rig.cycle(can::VehEgoMotion::kId, [](hal::CanFrame* f) {
    can::VehEgoMotion m{};
    (void)can::unpack(f->data, f->dlc, &m);
    m.vx = Q16::from_double(60.0);
    can::pack(m, f->data);
    can::e2e_seal(f->id, f->data, f->dlc);
  });
  assert_int_equal(g_ecu.status().rx_rejected, rejected + 1);
  HLAD_ASSERT_NEAR(g_ecu.latest().v_x.to_double(), v0, 1e-2);
  rejected = g_ecu.status().rx_rejected;

  // 4. A repeated COUNTER (the previous frame's), sealed, with the plausible pose.
  static uint8_t last_counter = 0;
  rig.cycle(can::VehEgoPose::kId,
            [](hal::CanFrame* f) { last_counter = static_cast<uint8_t>(f->data[6] >> 4); });
  rig.cycle(can::VehEgoPose::kId, [](hal::CanFrame* f) {
    other_pose(f);
    f->data[6] = static_cast<uint8_t>((f->data[6] & 0x0FU) | (last_counter << 4));
    can::e2e_seal(f->id, f->data, f->dlc);
  });
  assert_int_equal(g_ecu.status().rx_rejected, rejected + 1);
  HLAD_ASSERT_NEAR(g_ecu.latest().y.to_double(), y0, 1e-3);
  printf("rejected frames: %u, held Y %.3f m, held v_x %.2f m/s (the sound values)\n",
         g_ecu.status().rx_rejected, g_ecu.latest().y.to_double(), g_ecu.latest().v_x.to_double());
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_rejected_frames_leave_the_held_inputs_unchanged),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
