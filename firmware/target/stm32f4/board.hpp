// Board support of the reference target, an STM32F407 (RM0090 rev 19): clock tree, SysTick,
// independent watchdog, CAN1 pins and clock. Register values are derived and documented in
// board.cpp; the constants here are what the rest of the image depends on.
#pragma once

#include <cstdint>

namespace hlad::target::stm32f4 {

inline constexpr uint32_t kHseHz = 8000000U;  // the board's crystal
inline constexpr uint32_t kSysclkHz = 168000000U;
inline constexpr uint32_t kApb1Hz = 42000000U;  // bxCAN's clock (hal/bxcan's 500k timing)
inline constexpr uint32_t kApb2Hz = 84000000U;
inline constexpr uint32_t kCycleHz = 100U;  // the 10 ms control cycle ([control] cycle_time)

// NVIC numbers (RM0090 table 61).
inline constexpr uint32_t kIrqCan1Rx0 = 20U;
inline constexpr uint32_t kIrqCount = 82U;  // STM32F407: IRQ 0..81 (81 = FPU)

enum class ClockStatus : uint8_t {
  kHsePll = 0,     // HSE 8 MHz -> PLL -> 168 MHz, as designed
  kHsiPll = 1,     // HSE did not start: 168 MHz from the 16 MHz HSI instead. Its +-1 % is
                   // outside CAN's oscillator tolerance at 500 kbit/s (about 0.36 % with SJW =
                   // 1 of 14 tq), so the image keeps off the bus (see main.cpp)
  kPllFailed = 2,  // PLL did not lock: running on HSI 16 MHz, the cycle cannot meet its timing
};

// Clock tree: HSE + PLL to 168 MHz, flash wait states, bus prescalers. Bounded waits only.
ClockStatus clock_init();
// CAN1 on PA11 (RX) / PA12 (TX), alternate function 9; CAN1 clock on.
void can1_pins_and_clock();
// IWDG: ~50 ms timeout from the LSI (started once, cannot be stopped); refresh() per cycle.
void watchdog_start();
void watchdog_refresh();
// Debug support: the IWDG stops while the core is halted by a debugger (DBGMCU_APB1_FZ), so a
// breakpoint does not reset the ECU. No effect without a debugger.
void watchdog_freeze_in_debug();
// True when the last reset came from the IWDG (RCC_CSR.IWDGRSTF); clears the reset flags.
bool reset_was_watchdog();

}  // namespace hlad::target::stm32f4
