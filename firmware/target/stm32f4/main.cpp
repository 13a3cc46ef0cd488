// hlad-ecu: the production image for the STM32F407 reference target.
// SysTick at 100 Hz counts ticks in its ISR; the main loop runs one cycle per tick (never in
// the ISR, so a long cycle delays the next one instead of nesting), counts overruns (ticks that
// passed while a cycle ran), and refreshes the IWDG once per completed cycle. CAN1 FIFO 0
// frames arrive by interrupt into the bxCAN port's ring.
#include <cstdint>

#include "firmware/target/common/cortex_m.hpp"
#include "firmware/target/common/cycle.hpp"
#include "firmware/target/common/markers.hpp"
#include "firmware/target/common/startup.hpp"
#include "firmware/target/stm32f4/board.hpp"
#include "hal/bxcan/bxcan.hpp"

namespace {
using namespace hlad::target;

// One priority for every interrupt (no nesting: the stack bound counts one level).
constexpr uint32_t kIrqPriority = 8U;
constexpr uint64_t kCycleUs = 1000000U / stm32f4::kCycleHz;
static_assert(hlad::hal::kBxcan500kAt42MHz.apb1_hz == stm32f4::kApb1Hz,
              "bxCAN bit timing is computed for this board's APB1 clock");

volatile uint32_t g_ticks = 0U;
hlad::hal::BxcanPort g_can(reinterpret_cast<hlad::hal::BxcanRegs*>(hlad::hal::kBxcan1Base));

}  // namespace

// Counters a debugger (or a later status frame) reads; static so they are in the .map.
extern "C" {
volatile uint32_t hlad_cycles_done = 0U;
volatile uint32_t hlad_cycle_overruns = 0U;
volatile uint32_t hlad_boot_flags = 0U;  // bit 0: last reset by IWDG, bits 8..15: ClockStatus
}

extern "C" void SysTick_Handler(void) {
  g_ticks = g_ticks + 1U;
}
extern "C" void CAN1_RX0_IRQHandler(void) {
  g_can.on_rx_fifo0_irq();
}

int main() {
  // The table is at 0x08000000 (aliased at 0 when booting from flash); VTOR says so explicitly,
  // so the image also runs when started by a boot loader at another alias.
  cm4::reg(cm4::kScbVtor) = reinterpret_cast<uint32_t>(__isr_vector_start__);
  const bool watchdog_reset = stm32f4::reset_was_watchdog();
  const stm32f4::ClockStatus clock = stm32f4::clock_init();
  hlad_boot_flags = (watchdog_reset ? 1U : 0U) | (static_cast<uint32_t>(clock) << 8);
  if (clock != stm32f4::ClockStatus::kHsePll) {
    // No accurate clock (CAN timing out of tolerance): stay off the bus; the vehicle's command
    // timeouts take the actuators to their safe state.
    for (;;) {
      cm4::wait_for_interrupt();
    }
  }
  stm32f4::can1_pins_and_clock();
  const bool can_ok = g_can.init() == hlad::hal::CanStatus::kOk;
  const bool filters_ok = cycle_init(g_can);  // configures the ECU whatever the bus does
  if (!can_ok || !filters_ok) {
    // bit 16: CAN did not start (the cycle still runs: its supervisor sees the inputs time out
    // and takes the fault mode, which is what the status reports).
    hlad_boot_flags = hlad_boot_flags | (1U << 16);
  }
  cm4::nvic_set_priority(stm32f4::kIrqCan1Rx0, kIrqPriority);
  cm4::nvic_enable(stm32f4::kIrqCan1Rx0);
  cm4::reg(cm4::kScbShpr3) = (cm4::reg(cm4::kScbShpr3) & 0x00FFFFFFU) | ((kIrqPriority << 4) << 24);
  (void)cm4::systick_start(stm32f4::kSysclkHz, stm32f4::kCycleHz);
  stm32f4::watchdog_freeze_in_debug();
  stm32f4::watchdog_start();
  cm4::enable_irq();

  uint32_t done = 0U;
  for (;;) {
    while (g_ticks == done) {
      cm4::wait_for_interrupt();
    }
    const uint32_t now = g_ticks;
    hlad_cycle_overruns = hlad_cycle_overruns + (now - done - 1U);
    done = now;
    hlad_cycle_begin();
    cycle_step(g_can, static_cast<uint64_t>(now) * kCycleUs);
    hlad_cycle_end();
    hlad_cycles_done = hlad_cycles_done + 1U;
    stm32f4::watchdog_refresh();  // once per completed cycle
  }
}
