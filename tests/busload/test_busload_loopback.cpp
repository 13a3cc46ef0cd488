// Bus load on the loopback backend (the embedded default): the ECU cycle under a flood of
// unrelated traffic at the bus's full frame rate (40 frames per 10 ms = 4,000 frames/s at
// 500 kbit/s) keeps producing its commands every cycle, loses no relevant frame to the acceptance
// filters, and a burst beyond the RX ring is counted (rx_overflows) and reported (FAULT_BITS bit
// 15, RX backlog). CPU time per cycle is printed, not asserted.
#include "tests/cmocka_cxx.hpp"

#include <chrono>
#include <cstdio>

#include "firmware/cycle/ecu.hpp"
#include "firmware/secoc/test_key.hpp"
#include "hal/loopback/loopback.hpp"
#include "hlad/can_codec.hpp"
#include "tests/busload/vehicle_frames.hpp"

using namespace hlad;
namespace sv = hlad::supervisor;

namespace {

ecu::Ecu g_ecu;  // static storage: the ECU state is large

struct Rig {
  hal::LoopbackBus bus;
  hal::LoopbackBus::Endpoint* ecu = bus.open();
  hal::LoopbackBus::Endpoint* veh = bus.open();
  hal::LoopbackBus::Endpoint* flood = bus.open();
  test::VehicleFrames vehicle;
  uint32_t flood_sent = 0;
  uint32_t relevant_sent = 0;
  uint32_t syncs_sent = 0;  // VEH_FreshnessSync: consumed, but no check row (not supervised)
  Rig() {
    // The vehicle listens to the ECU's frames only (the flood must not fill its own ring).
    static const hal::CanFilter kEcuOut[] = {{can::EcuSteeringCmd::kId, 0x7FEU},
                                             {can::EcuFreshnessSync::kId, 0x7FFU},
                                             {can::EcuStatus::kId, 0x7FFU}};
    (void)veh->set_filters(kEcuOut, 3);
  }

  // Drains what the ECU sent this cycle; returns the count.
  int collect() {
    int n = 0;
    hal::CanFrame f;
    while (veh->receive(&f) == hal::CanStatus::kOk) {
      if (f.id == can::EcuSteeringCmd::kId || f.id == can::EcuAccelCmd::kId || f.id == can::EcuStatus::kId ||
          f.id == can::EcuFreshnessSync::kId)  // the sync in the status's place, when the status repeats
        ++n;
    }
    hal::CanFrame g;
    while (flood->receive(&g) == hal::CanStatus::kOk) {
    }
    return n;
  }
};

void test_filters_pass_exactly_the_frames_the_ecu_consumes(void**) {
  hal::LoopbackBus bus;
  hal::LoopbackBus::Endpoint* ecu = bus.open();
  hal::LoopbackBus::Endpoint* other = bus.open();
  assert_true(ecu::Ecu::install_filters(*ecu) == hal::CanStatus::kOk);
  int passed = 0, consumed = 0;
  for (uint32_t id = 0; id <= 0x7FFU; ++id) {  // every 11-bit identifier
    hal::CanFrame f;
    f.id = id;
    f.dlc = 8;
    assert_true(other->send(f) == hal::CanStatus::kOk);
    hal::CanFrame g;
    const bool arrived = ecu->receive(&g) == hal::CanStatus::kOk;
    if (test::ecu_consumes(id)) ++consumed;
    if (arrived) ++passed;
    if (arrived != test::ecu_consumes(id)) print_error("id 0x%03X: arrived %d\n", id, arrived ? 1 : 0);
    assert_true(arrived == test::ecu_consumes(id));
  }
  printf("filters: %d of 2048 identifiers pass (the %d the ECU consumes), %u filtered\n", passed, consumed,
         ecu->counters().rx_filtered);
  assert_int_equal(ecu->counters().rx_filtered, 2048 - consumed);
}

void test_cycle_keeps_its_commands_under_a_full_rate_flood(void**) {
  static Rig rig;
  g_ecu.configure(ecu::kConfigHlmA);
  (void)g_ecu.provision(secoc::testing::kTestSlot);  // the test key
  assert_true(ecu::Ecu::install_filters(*rig.ecu) == hal::CanStatus::kOk);
  const int kCycles = 500;  // 5 s
  double cpu_sum = 0.0, cpu_max = 0.0;
  int active_cycles = 0;
  for (int k = 0; k < kCycles; ++k) {
    const uint64_t t = static_cast<uint64_t>(k) * ecu::kCycleUs;
    rig.bus.set_time_us(t);
    hal::CanFrame vf[test::kMaxVehicleFrames];
    const int nv = rig.vehicle.make(static_cast<uint32_t>(k), vf);
    // Interleaved: the flood's 40 frames spread between the vehicle's (0x000.. outranks them all).
    int flood_this = 0;
    for (int i = 0; i <= nv; ++i) {
      const int share = (test::kBusFramesPerCycle * (i + 1)) / (nv + 1) - flood_this;
      for (int j = 0; j < share; ++j) {
        assert_true(rig.flood->send(test::flood_frame(rig.flood_sent++)) == hal::CanStatus::kOk);
        ++flood_this;
      }
      if (i < nv) {
        assert_true(rig.veh->send(vf[i]) == hal::CanStatus::kOk);
        ++rig.relevant_sent;
        rig.syncs_sent += vf[i].id == can::VehFreshnessSync::kId ? 1U : 0U;
      }
    }
    assert_int_equal(flood_this, test::kBusFramesPerCycle);
    assert_true(rig.veh->send(test::VehicleFrames::sync(static_cast<uint32_t>(k))) == hal::CanStatus::kOk);
    const auto c0 = std::chrono::steady_clock::now();
    g_ecu.step(*rig.ecu, t);
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - c0).count();
    cpu_sum += us;
    cpu_max = us > cpu_max ? us : cpu_max;
    const int n = rig.collect();
    assert_int_equal(n, 3);  // ECU_SteeringCmd, ECU_AccelCmd, ECU_Status every cycle
    if (g_ecu.status().mode == sv::Mode::kActive) ++active_cycles;
    assert_true(g_ecu.status().mode == sv::Mode::kActive);  // from the first cycle on, throughout
    assert_int_equal(g_ecu.status().fault_bits, 0);
  }
  const hal::CanCounters c = rig.ecu->counters();
  uint32_t accepted = 0;
  for (int m = 0; m < sv::kMsgCount; ++m) {
    const sv::MessageStats& s = g_ecu.monitor().state(static_cast<sv::Msg>(m)).stats;
    accepted += s.accepted;
    assert_int_equal(s.timeouts, 0);
    assert_int_equal(s.rejection_runs, 0);
  }
  printf(
      "loopback flood: %u unrelated frames in %d cycles (%.0f frames/s of simulated time) + %u "
      "relevant; ECU rx %u, filtered %u, overflows %u, supervised frames accepted %u, rejected "
      "%u; active %d/%d cycles; CPU per cycle mean %.1f us, worst %.1f us\n",
      rig.flood_sent, kCycles, rig.flood_sent / (kCycles * 0.01), rig.relevant_sent, c.rx_frames,
      c.rx_filtered, c.rx_overflows, accepted, g_ecu.status().rx_rejected, active_cycles, kCycles,
      cpu_sum / kCycles, cpu_max);
  assert_int_equal(c.rx_filtered, rig.flood_sent);  // every unrelated frame stopped at the filter
  assert_int_equal(c.rx_overflows, 0);
  assert_int_equal(accepted + rig.syncs_sent,
                   rig.relevant_sent);                         // every relevant frame reached the supervisor
  assert_int_equal(c.rx_frames, rig.relevant_sent + kCycles);  // + SIM_Sync
  assert_int_equal(g_ecu.status().rx_rejected, 0);
}

void test_burst_beyond_the_rx_ring_is_counted_and_reported(void**) {
  static Rig rig;
  g_ecu.configure(ecu::kConfigHlmA);
  (void)g_ecu.provision(secoc::testing::kTestSlot);  // the test key
  // No acceptance filters (a mis-configured node): the flood reaches the ring.
  assert_true(rig.ecu->set_filters(nullptr, 0) == hal::CanStatus::kOk);
  const int depth = hal::LoopbackBus::kRxDepth;
  int reported = 0;
  uint32_t expected_overflows = 0;
  for (int k = 0; k < 40; ++k) {
    const uint64_t t = static_cast<uint64_t>(k) * ecu::kCycleUs;
    rig.bus.set_time_us(t);
    hal::CanFrame vf[test::kMaxVehicleFrames];
    const int nv = rig.vehicle.make(static_cast<uint32_t>(k), vf);
    const int queued_before = rig.ecu->pending();
    for (int i = 0; i < nv; ++i) assert_true(rig.veh->send(vf[i]) == hal::CanStatus::kOk);
    const bool burst = k >= 10 && k < 13;  // 3 cycles with 2.5x the ring in unrelated frames
    const int flood_n = burst ? 160 : 0;
    for (int j = 0; j < flood_n; ++j)
      assert_true(rig.flood->send(test::flood_frame(rig.flood_sent++)) == hal::CanStatus::kOk);
    assert_true(rig.veh->send(test::VehicleFrames::sync(static_cast<uint32_t>(k))) == hal::CanStatus::kOk);
    const int offered = nv + flood_n + 1;
    const int room = depth - queued_before;
    expected_overflows += static_cast<uint32_t>(offered > room ? offered - room : 0);
    assert_int_equal(rig.ecu->counters().rx_overflows, expected_overflows);
    g_ecu.step(*rig.ecu, t);
    assert_int_equal(rig.collect(), 3);  // the cycle still commands, every cycle
    if ((g_ecu.status().fault_bits & sv::kFaultRxBacklog) != 0U) ++reported;
  }
  printf(
      "RX ring (%d frames): %u frames lost to overflow, counted by the HAL; RX backlog reported "
      "in FAULT_BITS in %d cycles; mode at the end %d\n",
      depth, rig.ecu->counters().rx_overflows, reported, static_cast<int>(g_ecu.status().mode));
  assert_true(expected_overflows > 0);
  assert_true(reported >= 3);  // every burst cycle read a full ring: backlog bit set
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_filters_pass_exactly_the_frames_the_ecu_consumes),
      cmocka_unit_test(test_cycle_keeps_its_commands_under_a_full_rate_flood),
      cmocka_unit_test(test_burst_beyond_the_rx_ring_is_counted_and_reported),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
