// hlad-ecu-qemu: the ECU cycle on QEMU's mps2-an386, closed over an in-image plant.
// SysTick at 100 Hz counts ticks; the main loop runs, per tick: the plant's sensors publish the
// vehicle frames, the ECU cycle runs (bracketed by hlad_cycle_begin/end for tools/insncount),
// the plant takes the command frames and advances 10 ms. One scenario of docs/model.md,
// "Scenarios", 15 s; then the verdict as the exit status (semihosting SYS_EXIT_EXTENDED).
#include <math.h>

#include <cstdint>

#include "firmware/fixed/units.hpp"
#include "firmware/target/common/cortex_m.hpp"
#include "firmware/target/common/cycle.hpp"
#include "firmware/target/common/markers.hpp"
#include "firmware/target/common/startup.hpp"
#include "firmware/target/qemu/board.hpp"
#include "firmware/target/qemu/semihost.hpp"
#include "hal/loopback/loopback.hpp"
#include "hlad/params.hpp"
#include "tests/image/plant.hpp"
#include "tests/image/vehicle_bus.hpp"

namespace {
using namespace hlad;
using namespace hlad::target;
using hlad::target::semihost::Line;

constexpr int kScenarioCase = 5;     // constant-speed case 5: X_V2 = -120, v_V2 = 10
constexpr uint32_t kCycles = 1500U;  // 15 s at 100 Hz
constexpr uint64_t kCycleUs = 10000U;
// Sanity verdict: the host ends in the left lane, its centre within this of the lane centre.
constexpr float kSettledTolerance = 0.5f;  // m
constexpr float kLeftLane = static_cast<float>(params::kRoad.left_lane_centre);

volatile uint32_t g_ticks = 0U;

qemu::Plant g_plant;
hal::LoopbackBus g_bus;

int64_t q16(float v) {
  return static_cast<int64_t>(lrintf(v * 65536.0f));
}
}  // namespace

extern "C" void SysTick_Handler(void) {
  g_ticks = g_ticks + 1U;
}

namespace {
// What the closed loop measured, for the summary and the verdict.
struct RunStats {
  uint32_t overruns = 0U;       // ticks that passed while a cycle still ran
  uint32_t active_cycles = 0U;  // cycles with both commands active
  float ttl_decision = -1.0f;   // first time the status reports a lane change
};

void setup(hal::CanPort*& ecu_port, hal::CanPort*& plant_port) {
  g_plant.reset(qemu::constant_speed_case(kScenarioCase));
  ecu_port = g_bus.open();
  plant_port = g_bus.open();
  if (ecu_port == nullptr || plant_port == nullptr || !cycle_init(*ecu_port) ||
      !cm4::systick_start(qemu::kCpuHz, qemu::kCycleHz)) {
    semihost::write0("hlad-ecu-qemu: setup failed\n");
    semihost::exit(qemu::kExitConfig);
  }
}

// One tick per cycle: sensors publish, the ECU cycle runs between the markers, the plant advances.
RunStats run_closed_loop(hal::CanPort& ecu_port, qemu::VehicleBus& vehicle) {
  RunStats r;
  uint32_t done = 0U;
  for (uint32_t cycle = 0U; cycle < kCycles; ++cycle) {
    while (g_ticks == done) {
      cm4::wait_for_interrupt();
    }
    const uint32_t now = g_ticks;
    r.overruns += now - done - 1U;
    done = now;
    const uint64_t now_us = static_cast<uint64_t>(cycle) * kCycleUs;
    g_bus.set_time_us(now_us);
    vehicle.publish(cycle, g_plant);
    hlad_cycle_begin();
    cycle_step(ecu_port, now_us);
    hlad_cycle_end();
    vehicle.receive(now_us);
    const qemu::Commands& c = vehicle.commands();
    g_plant.step(c.accel_active ? c.accel : 0.0f, c.steer_active ? c.steer : 0.0f);
    r.active_cycles += (c.steer_active && c.accel_active) ? 1U : 0U;
    if (r.ttl_decision < 0.0f && cycle_status().decision != 0) {
      r.ttl_decision = g_plant.time_s();
    }
  }
  return r;
}

void print_motion(const RunStats& r) {
  const qemu::Car& h = g_plant.host();
  Line line;
  line.str("hlad-ecu-qemu: constant-speed case ")
      .i32(kScenarioCase)
      .str(" (X_V2 -120 m, v_V2 10 m/s), HLM-A, ")
      .u32(kCycles)
      .str(" cycles of 10 ms")
      .flush();
  line.str("  lane change: decided at t = ")
      .fixed(q16(r.ttl_decision), 16, 2)
      .str(" s, TTL (centre across Y = -1) = ")
      .fixed(q16(g_plant.ttl_s()), 16, 2)
      .str(" s, final Y = ")
      .fixed(q16(h.y), 16, 3)
      .str(" m, yaw ")
      .fixed(q16(h.yaw), 16, 4)
      .str(" rad")
      .flush();
  line.str("  final X = ")
      .fixed(q16(h.x), 16, 2)
      .str(" m, v_x = ")
      .fixed(q16(h.v), 16, 2)
      .str(" m/s; min centre distance ")
      .fixed(q16(g_plant.min_gap_m()), 16, 2)
      .str(" m; max |delta_f| ")
      .fixed(q16(g_plant.max_abs_delta_f()), 16, 4)
      .str(" rad")
      .flush();
}

void print_ecu(const RunStats& r, const qemu::Commands& c) {
  const ecu::Status& st = cycle_status();
  Line line;
  line.str("  collision ")
      .str(g_plant.collided() ? "YES" : "no")
      .str(", off road ")
      .str(g_plant.off_road() ? "YES" : "no")
      .str("; ECU mode ")
      .u32(static_cast<uint32_t>(st.mode))
      .str(", mode transitions ")
      .u32(st.mode_transitions)
      .str(", fault bits 0x")
      .u32(st.fault_bits)
      .str(", cycles with both commands active ")
      .u32(r.active_cycles)
      .flush();
  line.str("  commands accepted ")
      .u32(c.accepted)
      .str(", rejected ")
      .u32(c.rejected)
      .str(", timeouts ")
      .u32(c.timeouts)
      .str("; ECU rx rejected ")
      .u32(st.rx_rejected)
      .str(", tx failed ")
      .u32(st.tx_failed)
      .str("; frames on bus ")
      .u32(g_bus.frames_on_bus())
      .flush();
  line.str("  overruns ")
      .u32(r.overruns)
      .str("; stack high water ")
      .u32(stack_high_water_bytes())
      .str(" B")
      .flush();
}

uint32_t verdict(const RunStats& r) {
  const bool crossed = g_plant.ttl_s() >= 0.0f;
  const bool settled = fabsf(g_plant.host().y - kLeftLane) <= kSettledTolerance;
  if (g_plant.collided()) return qemu::kExitCollision;
  if (g_plant.off_road()) return qemu::kExitOffRoad;
  if (!crossed || !settled) return qemu::kExitNoLaneChange;
  if (r.overruns != 0U) return qemu::kExitOverrun;
  return qemu::kExitOk;
}
}  // namespace

int main() {
  hal::CanPort* ecu_port = nullptr;
  hal::CanPort* plant_port = nullptr;
  setup(ecu_port, plant_port);
  static qemu::VehicleBus vehicle(plant_port);
  cm4::enable_irq();
  const RunStats r = run_closed_loop(*ecu_port, vehicle);
  print_motion(r);
  print_ecu(r, vehicle.commands());
  const uint32_t status = verdict(r);
  Line line;
  line.str("hlad-ecu-qemu: ")
      .str(status == qemu::kExitOk ? "sane run" : "NOT sane")
      .str(", exit ")
      .u32(status)
      .flush();
  semihost::exit(status);
}
