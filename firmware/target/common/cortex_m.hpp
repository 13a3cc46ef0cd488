// Cortex-M4 core registers used by the images (ARMv7-M ARM, DDI0403; Cortex-M4 TRM, DDI0439).
// Board-independent: SCB, SysTick, NVIC and the FPU's coprocessor access register.
#pragma once

#include <cstdint>

namespace hlad::target::cm4 {

inline volatile uint32_t& reg(uint32_t address) {
  return *reinterpret_cast<volatile uint32_t*>(address);
}

// SCB (System Control Block).
inline constexpr uint32_t kScbVtor = 0xE000ED08U;   // vector table offset
inline constexpr uint32_t kScbCpacr = 0xE000ED88U;  // CP10/CP11 full access = FPU on
inline constexpr uint32_t kScbShpr3 = 0xE000ED20U;  // priorities of PendSV [23:16], SysTick [31:24]

// SysTick (ARMv7-M B3.3): 24-bit down counter, one interrupt per wrap.
inline constexpr uint32_t kSysTickCtrl = 0xE000E010U;
inline constexpr uint32_t kSysTickLoad = 0xE000E014U;
inline constexpr uint32_t kSysTickVal = 0xE000E018U;
inline constexpr uint32_t kSysTickEnable = 1U << 0;
inline constexpr uint32_t kSysTickTickInt = 1U << 1;
inline constexpr uint32_t kSysTickClkSourceCpu = 1U << 2;  // processor clock, not the reference
inline constexpr uint32_t kSysTickMaxReload = 0x00FFFFFFU;

// NVIC: set-enable and priority registers of external interrupt n.
inline constexpr uint32_t kNvicIser0 = 0xE000E100U;
inline constexpr uint32_t kNvicIpr0 = 0xE000E400U;

inline void nvic_enable(uint32_t irq) {
  reg(kNvicIser0 + 4U * (irq / 32U)) = 1U << (irq % 32U);
}

// Cortex-M4 implements 4 priority bits in the top of each byte (STM32F4 and the AN386 alike).
inline void nvic_set_priority(uint32_t irq, uint32_t prio) {
  *reinterpret_cast<volatile uint8_t*>(kNvicIpr0 + irq) = static_cast<uint8_t>((prio & 0xFU) << 4);
}

// Starts SysTick: reload = cpu_hz / rate_hz - 1 must fit the 24-bit counter.
inline bool systick_start(uint32_t cpu_hz, uint32_t rate_hz) {
  const uint32_t reload = cpu_hz / rate_hz - 1U;
  if (reload > kSysTickMaxReload) {
    return false;
  }
  reg(kSysTickLoad) = reload;
  reg(kSysTickVal) = 0U;
  reg(kSysTickCtrl) = kSysTickClkSourceCpu | kSysTickTickInt | kSysTickEnable;
  return true;
}

inline void enable_irq() {
  __asm volatile("cpsie i" ::: "memory");
}
inline void disable_irq() {
  __asm volatile("cpsid i" ::: "memory");
}
inline void wait_for_interrupt() {
  __asm volatile("wfi" ::: "memory");
}
inline void dsb_isb() {
  __asm volatile("dsb\n\tisb" ::: "memory");
}

}  // namespace hlad::target::cm4
