// STM32F407 board support. Register addresses and bit positions from RM0090 rev 19.
#include "firmware/target/stm32f4/board.hpp"

#include "firmware/target/common/cortex_m.hpp"

namespace hlad::target::stm32f4 {
namespace {
using cm4::reg;

// RCC (RM0090 7.3), FLASH (3.9), PWR (5.4), GPIOA (8.4), IWDG (21.4).
constexpr uint32_t kRcc = 0x40023800U;
constexpr uint32_t kRccCr = kRcc + 0x00U;
constexpr uint32_t kRccPllcfgr = kRcc + 0x04U;
constexpr uint32_t kRccCfgr = kRcc + 0x08U;
constexpr uint32_t kRccAhb1enr = kRcc + 0x30U;
constexpr uint32_t kRccApb1enr = kRcc + 0x40U;
constexpr uint32_t kRccCsr = kRcc + 0x74U;
constexpr uint32_t kFlashAcr = 0x40023C00U;
constexpr uint32_t kPwrCr = 0x40007000U;
constexpr uint32_t kGpioa = 0x40020000U;
constexpr uint32_t kGpioaModer = kGpioa + 0x00U;
constexpr uint32_t kGpioaOspeedr = kGpioa + 0x08U;
constexpr uint32_t kGpioaAfrh = kGpioa + 0x24U;
constexpr uint32_t kIwdgKr = 0x40003000U;
constexpr uint32_t kIwdgPr = 0x40003004U;
constexpr uint32_t kIwdgRlr = 0x40003008U;
constexpr uint32_t kIwdgSr = 0x4000300CU;

// RCC_CR: HSEON bit 16, HSERDY 17, PLLON 24, PLLRDY 25; HSION 0, HSIRDY 1.
constexpr uint32_t kCrHsiRdy = 1U << 1;
constexpr uint32_t kCrHseOn = 1U << 16;
constexpr uint32_t kCrHseRdy = 1U << 17;
constexpr uint32_t kCrPllOn = 1U << 24;
constexpr uint32_t kCrPllRdy = 1U << 25;

// RCC_PLLCFGR (7.3.2): f_VCO = f_in / PLLM * PLLN, SYSCLK = f_VCO / PLLP, USB = f_VCO / PLLQ.
// HSE: PLLM = 4 -> 2 MHz VCO input (RM0090 recommends 2 MHz to limit PLL jitter),
// PLLN = 168 -> VCO 336 MHz (100..432 MHz), PLLP = 2 -> 168 MHz, PLLQ = 7 -> 48 MHz for
// USB/SDIO. Fields: PLLM[5:0], PLLN[14:6], PLLP[17:16] (00 = /2), PLLSRC bit 22 (1 = HSE),
// PLLQ[27:24].
constexpr uint32_t pllcfgr(uint32_t m, uint32_t n, uint32_t p, uint32_t q, bool hse) {
  return m | (n << 6) | (((p / 2U) - 1U) << 16) | ((hse ? 1U : 0U) << 22) | (q << 24);
}
constexpr uint32_t kPllcfgrHse = pllcfgr(4U, 168U, 2U, 7U, true);
constexpr uint32_t kPllcfgrHsi = pllcfgr(8U, 168U, 2U, 7U, false);  // HSI 16 MHz / 8 = 2 MHz
static_assert(kPllcfgrHse == 0x07402A04U, "PLLCFGR for HSE 8 MHz -> 168 MHz");
static_assert(kHseHz / 4U * 168U / 2U == kSysclkHz, "SYSCLK = 8 MHz / 4 * 168 / 2");
static_assert(kHseHz / 4U * 168U / 7U == 48000000U, "USB clock 48 MHz");

// RCC_CFGR (7.3.3): HPRE[7:4] = 0 (AHB = 168 MHz, max 168), PPRE1[12:10] = 101 (/4: APB1 =
// 42 MHz, max 42), PPRE2[15:13] = 100 (/2: APB2 = 84 MHz, max 84), SW[1:0] = 10 (PLL);
// SWS[3:2] reads 10 once the PLL drives SYSCLK.
constexpr uint32_t kCfgrPrescalers = (0U << 4) | (5U << 10) | (4U << 13);
constexpr uint32_t kCfgrSwPll = 2U;
constexpr uint32_t kCfgrSwsMask = 3U << 2;
constexpr uint32_t kCfgrSwsPll = 2U << 2;
static_assert(kCfgrPrescalers == 0x00009400U, "CFGR prescalers");
static_assert(kSysclkHz / 4U == kApb1Hz && kSysclkHz / 2U == kApb2Hz, "bus clocks");

// FLASH_ACR (3.9.1, table 10): 168 MHz at 2.7..3.6 V needs 5 wait states (LATENCY[3:0] = 5);
// prefetch (bit 8), instruction cache (9) and data cache (10) on: 0x705.
constexpr uint32_t kFlashAcrValue = 5U | (1U << 8) | (1U << 9) | (1U << 10);
static_assert(kFlashAcrValue == 0x00000705U, "FLASH_ACR");
constexpr uint32_t kFlashLatencyMask = 0xFU;

// PWR_CR VOS bit 14 = 1: regulator scale 1, required above 144 MHz (5.4.1); PWREN APB1 bit 28.
constexpr uint32_t kPwrCrVos = 1U << 14;
constexpr uint32_t kApb1PwrEn = 1U << 28;
constexpr uint32_t kApb1Can1En = 1U << 25;
constexpr uint32_t kAhb1GpioaEn = 1U << 0;

// Bounded waits: HSE start-up is specified at 2 ms typical (DS8626), PLL lock 100..200 us.
// At the 16 MHz HSI a poll is ~4 cycles, so 200000 polls are ~50 ms.
constexpr uint32_t kClockWaitPolls = 200000U;

bool wait_set(uint32_t address, uint32_t mask, uint32_t value) {
  for (uint32_t i = 0; i < kClockWaitPolls; ++i) {
    if ((reg(address) & mask) == value) {
      return true;
    }
  }
  return false;
}
}  // namespace

ClockStatus clock_init() {
  reg(kRccApb1enr) |= kApb1PwrEn;
  reg(kPwrCr) |= kPwrCrVos;
  // Flash wait states before the clock goes up (RM0090 3.5.1), read back to confirm.
  reg(kFlashAcr) = kFlashAcrValue;
  (void)wait_set(kFlashAcr, kFlashLatencyMask, 5U);

  reg(kRccCr) |= kCrHseOn;
  const bool hse = wait_set(kRccCr, kCrHseRdy, kCrHseRdy);
  if (!hse) {
    reg(kRccCr) &= ~kCrHseOn;
    (void)wait_set(kRccCr, kCrHsiRdy, kCrHsiRdy);
  }
  reg(kRccPllcfgr) = hse ? kPllcfgrHse : kPllcfgrHsi;
  reg(kRccCfgr) = kCfgrPrescalers;  // prescalers first, still on HSI
  reg(kRccCr) |= kCrPllOn;
  if (!wait_set(kRccCr, kCrPllRdy, kCrPllRdy)) {
    return ClockStatus::kPllFailed;
  }
  reg(kRccCfgr) = kCfgrPrescalers | kCfgrSwPll;
  if (!wait_set(kRccCfgr, kCfgrSwsMask, kCfgrSwsPll)) {
    return ClockStatus::kPllFailed;
  }
  return hse ? ClockStatus::kHsePll : ClockStatus::kHsiPll;
}

void can1_pins_and_clock() {
  reg(kRccAhb1enr) |= kAhb1GpioaEn;
  reg(kRccApb1enr) |= kApb1Can1En;
  // PA11 = CAN1_RX, PA12 = CAN1_TX (DS8626 table 9): MODER = 10 (alternate function),
  // OSPEEDR = 10 (high speed), AFRH nibbles 3 and 4 = 9 (AF9 = CAN1).
  reg(kGpioaModer) = (reg(kGpioaModer) & ~((3U << 22) | (3U << 24))) | (2U << 22) | (2U << 24);
  reg(kGpioaOspeedr) = (reg(kGpioaOspeedr) & ~((3U << 22) | (3U << 24))) | (2U << 22) | (2U << 24);
  reg(kGpioaAfrh) = (reg(kGpioaAfrh) & ~((0xFU << 12) | (0xFU << 16))) | (9U << 12) | (9U << 16);
}

// IWDG (RM0090 21.3): clocked by the LSI, 32 kHz nominal (17..47 kHz, DS8626 table 40).
// Prescaler /8 (PR = 1) -> 4 kHz; reload 200 -> 50 ms nominal, 34 ms at 47 kHz, 94 ms at
// 17 kHz: never shorter than three 10 ms cycles, so only a stuck or overrunning loop resets.
namespace {
constexpr uint32_t kIwdgKeyUnlock = 0x5555U;
constexpr uint32_t kIwdgKeyStart = 0xCCCCU;
constexpr uint32_t kIwdgKeyRefresh = 0xAAAAU;
constexpr uint32_t kIwdgPrescalerDiv8 = 1U;
constexpr uint32_t kIwdgReload = 200U;
constexpr uint32_t kIwdgSrBusy = 3U;  // PVU | RVU: a prescaler/reload update in progress
static_assert(kIwdgReload <= 0xFFFU, "12-bit reload");
}  // namespace

void watchdog_start() {
  reg(kIwdgKr) = kIwdgKeyStart;  // starts the LSI and the counter (with the reset values)
  reg(kIwdgKr) = kIwdgKeyUnlock;
  reg(kIwdgPr) = kIwdgPrescalerDiv8;
  reg(kIwdgRlr) = kIwdgReload;
  (void)wait_set(kIwdgSr, kIwdgSrBusy, 0U);
  reg(kIwdgKr) = kIwdgKeyRefresh;
}

void watchdog_refresh() {
  reg(kIwdgKr) = kIwdgKeyRefresh;
}

void watchdog_freeze_in_debug() {
  constexpr uint32_t kDbgmcuApb1Fz = 0xE0042008U;  // RM0090 38.16.4
  constexpr uint32_t kDbgIwdgStop = 1U << 12;
  reg(kDbgmcuApb1Fz) |= kDbgIwdgStop;
}

bool reset_was_watchdog() {
  constexpr uint32_t kCsrIwdgRstf = 1U << 29;
  constexpr uint32_t kCsrRmvf = 1U << 24;
  const bool iwdg = (reg(kRccCsr) & kCsrIwdgRstf) != 0U;
  reg(kRccCsr) |= kCsrRmvf;
  return iwdg;
}

}  // namespace hlad::target::stm32f4
