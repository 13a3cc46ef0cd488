// One ECU cycle (firmware/cycle) on the loopback bus with a full frame set per cycle: receive and
// check 9..15 frames, kappa for the ego and 2 tracks, one decision slice, steering, limits, 3 sealed
// frames out. The scenario is constant-speed case 5's start (host 12 m/s behind a slow leader, V2 in the
// left lane), open loop. "worst_us" is the slowest single cycle seen in thread CPU time (host, not the MCU).
#include <benchmark/benchmark.h>

#include <time.h>
#include <cstring>

#include "firmware/cycle/ecu.hpp"
#include "firmware/secoc/test_key.hpp"
#include "hal/loopback/loopback.hpp"
#include "hlad/can_codec.hpp"

namespace {

using namespace hlad;

struct Feeder {
  hal::CanPort* port;
  uint8_t c[16] = {};
  template <typename M>
  void send(M m, int slot) {
    m.counter = c[slot];
    c[slot] = static_cast<uint8_t>((c[slot] + 1) & 0x0F);
    hal::CanFrame f;
    f.id = M::kId;
    f.dlc = 8;
    can::pack(m, f.data);
    can::e2e_seal(f.id, f.data, 8);
    port->send(f);
  }
  void publish(uint32_t k) {
    can::VehEgoMotion em{};
    em.vx = Q16::from_double(12.0);
    send(em, 0);
    can::VehEgoPose ep{};
    ep.pos_x = Q16::from_double(-100.0 + 0.12 * k);
    ep.pos_y = Q16::from_double(-3.0);
    send(ep, 1);
    can::VehSteerStatus ss{};
    ss.steer_available = true;
    send(ss, 2);
    can::VehPowertrainStatus ps{};
    ps.pt_available = true;
    send(ps, 3);
    if (k % 10 == 0) {
      can::VehLaneInfo li{};
      li.lane_centre_y = Q16::from_double(-3.0);
      li.lane_width = Q16::from_double(4.0);
      li.lane_count = 2;
      li.speed_limit = Q16::from_double(16.67);
      send(li, 4);
    }
    if (k % 2 == 0) {
      can::VehLaneModel lm{};
      send(lm, 14);
    }
    if (k % 2 == 0) {
      can::VehObjMotion0 m0{};
      m0.dx = Q16::from_double(-20.0);
      m0.dy = Q16::from_double(4.0);
      m0.vx = Q16::from_double(10.0);
      m0.track_id = 2;
      m0.valid = true;
      send(m0, 5);
      can::VehObjInfo0 i0{};
      i0.length = Q16::from_double(4.5);
      i0.width = Q16::from_double(1.8);
      i0.track_id = 2;
      send(i0, 6);
      can::VehObjMotion1 m1{};
      m1.dx = Q16::from_double(35.0 - 0.07 * (k % 200));
      m1.vx = Q16::from_double(5.0);
      m1.track_id = 3;
      m1.valid = true;
      send(m1, 7);
      can::VehObjInfo1 i1{};
      i1.length = Q16::from_double(4.5);
      i1.width = Q16::from_double(1.8);
      i1.track_id = 3;
      send(i1, 8);
      send(can::VehObjMotion2{}, 9);
      send(can::VehObjInfo2{}, 10);
      send(can::VehObjMotion3{}, 11);
      send(can::VehObjInfo3{}, 12);
    }
  }
};

hal::LoopbackBus g_bus;
ecu::Ecu g_ecu;

void BM_ecu_cycle(benchmark::State& state) {
  static hal::LoopbackBus::Endpoint* ecu_port = g_bus.open();
  static hal::LoopbackBus::Endpoint* veh_port = g_bus.open();
  g_ecu.configure(ecu::kConfigHlmA);
  (void)g_ecu.provision(secoc::testing::kTestSlot);  // the test key
  Feeder feeder{veh_port};
  uint32_t k = 0;
  double worst = 0.0;
  int active = 0;
  for (auto _ : state) {
    feeder.publish(k);
    timespec t0{}, t1{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);  // CPU time: preemption by other jobs excluded
    g_ecu.step(*ecu_port, static_cast<uint64_t>(k) * 10000U);
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
    const double us = static_cast<double>(t1.tv_sec - t0.tv_sec) * 1e6 +
                      static_cast<double>(t1.tv_nsec - t0.tv_nsec) * 1e-3;
    if (g_ecu.status().mode == supervisor::Mode::kActive) ++active;
    worst = us > worst ? us : worst;
    hal::CanFrame f;
    while (veh_port->receive(&f) == hal::CanStatus::kOk) {
    }
    ++k;
    if (k % 1500 == 0) g_ecu.reset();  // a 15 s scenario, again: every decision phase is sampled
  }
  state.counters["worst_us"] = worst;
  state.counters["active_cycles"] = static_cast<double>(active);
}
BENCHMARK(BM_ecu_cycle)->Iterations(15000);

}  // namespace
