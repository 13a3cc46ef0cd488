// hlad-ecu-qemu: the ECU cycle on QEMU's mps2-an386, closed over an in-image plant.
// SysTick at 100 Hz sets a tick; the main loop runs plant and cycle once per tick and counts
// overruns; the cycle is bracketed by hlad_cycle_begin/end for tools/insncount.
// (Bring-up stage: until the ECU cycle lands, common/cycle.cpp runs the fixed-point vehicle
// model, the plant gets no commands, and the run only has to complete without a fault.)
#include <math.h>

#include <cstdint>

#include "firmware/target/common/cortex_m.hpp"
#include "firmware/target/common/markers.hpp"
#include "firmware/target/common/startup.hpp"
#include "firmware/target/qemu/board.hpp"
#include "firmware/target/qemu/plant.hpp"
#include "firmware/target/qemu/semihost.hpp"
#include "firmware/fixed/units.hpp"
#include "firmware/target/common/cycle.hpp"
#include "hal/loopback/loopback.hpp"

namespace {
using namespace hlad;
using namespace hlad::target;
using hlad::target::semihost::Line;

constexpr int kScenarioCase = 5;      // SPEC 6 constant-speed case 5: X_V2 = -120, v_V2 = 10
constexpr uint32_t kCycles = 1500U;   // 15 s at 100 Hz (SPEC 6)

volatile uint32_t g_ticks = 0U;

qemu::Plant g_plant;
hal::LoopbackBus g_bus;

Meters to_q16(float v) { return Meters::from_raw(static_cast<int32_t>(lrintf(v * 65536.0f))); }
}  // namespace

extern "C" void SysTick_Handler(void) { g_ticks = g_ticks + 1U; }

int main() {
  g_plant.reset(qemu::constant_speed_case(kScenarioCase));
  hal::CanPort* ecu_port = g_bus.open();
  hal::CanPort* plant_port = g_bus.open();
  if (ecu_port == nullptr || plant_port == nullptr || !cycle_init() ||
      !cm4::systick_start(qemu::kCpuHz, qemu::kCycleHz)) {
    semihost::exit(qemu::kExitConfig);
  }
  cm4::enable_irq();

  uint32_t done = 0U;
  uint32_t overruns = 0U;
  for (uint32_t cycle = 0U; cycle < kCycles; ++cycle) {
    while (g_ticks == done) {
      cm4::wait_for_interrupt();
    }
    const uint32_t now = g_ticks;
    overruns += now - done - 1U;  // ticks that passed while the previous cycle still ran
    done = now;
    const uint64_t now_us = static_cast<uint64_t>(cycle) * 10000U;
    g_bus.set_time_us(now_us);
    g_plant.step(0.0f, 0.0f);
    hlad_cycle_begin();
    cycle_step(*ecu_port, now_us);
    hlad_cycle_end();
  }

  Line line;
  line.str("hlad-ecu-qemu: bring-up run, case ").i32(kScenarioCase).str(", ").u32(kCycles)
      .str(" cycles, overruns ").u32(overruns).flush();
  line.str("host x ").fixed(to_q16(g_plant.host().x).raw(), 16, 2).str(" m, y ")
      .fixed(to_q16(g_plant.host().y).raw(), 16, 3).str(" m; frames on bus ")
      .u32(g_bus.frames_on_bus()).flush();
  line.str("stack high water ").u32(stack_high_water_bytes()).str(" bytes").flush();
  semihost::exit(overruns == 0U ? qemu::kExitOk : qemu::kExitOverrun);
}
