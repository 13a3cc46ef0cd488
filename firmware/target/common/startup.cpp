// Reset handler and the C++ run-time pieces a bare-metal image needs, and nothing more: no
// heap, no exceptions, no atexit, no newlib start files (linked with -nostartfiles).
#include "firmware/target/common/startup.hpp"

#include "firmware/target/common/cortex_m.hpp"

extern "C" {
using InitFn = void (*)();
extern InitFn __init_array_start[], __init_array_end[];

// CPACR bits 23:20 = CP10 and CP11 full access (ARMv7-M B3.2.20); DSB+ISB so the next
// instruction sees the FPU enabled. Naked: the compiler may use s-registers for spills in any
// C++ function, so nothing compiled runs before this store.
__attribute__((naked, noreturn)) void Reset_Handler(void) {
  __asm volatile(
      "ldr r0, =0xE000ED88\n\t"
      "ldr r1, [r0]\n\t"
      "orr r1, r1, #(0xF << 20)\n\t"
      "str r1, [r0]\n\t"
      "dsb\n\t"
      "isb\n\t"
      "b hlad_startup\n\t"
      ".ltorg");
}

__attribute__((noreturn, used)) void hlad_startup(void) {
  // Word loops over linker-aligned bounds (sections.ld aligns all of them to 4).
  const uint32_t* src = __data_load__;
  for (uint32_t* dst = __data_start__; dst < __data_end__; ++dst, ++src) {
    *dst = *src;
  }
  for (uint32_t* dst = __bss_start__; dst < __bss_end__; ++dst) {
    *dst = 0U;
  }
  // Paint the stack below the current frame (256 bytes of margin for this function).
  uint32_t sp;
  __asm volatile("mov %0, sp" : "=r"(sp));
  const uint32_t paint_end = sp - 256U;
  for (uint32_t* p = __stack_start__; reinterpret_cast<uint32_t>(p) < paint_end; ++p) {
    *p = hlad::target::kStackPaint;
  }
  for (InitFn* fn = __init_array_start; fn < __init_array_end; ++fn) {
    (*fn)();
  }
  (void)main();
  for (;;) {
    hlad::target::cm4::wait_for_interrupt();
  }
}

void Default_Handler(void) {
  for (;;) {
  }
}

// A pure virtual call is a programming error: stop here (the STM32 watchdog then resets).
// Defined so that the HAL's abstract CanPort links without libstdc++'s version (which pulls
// in std::terminate and the exception machinery).
void __cxa_pure_virtual(void) {
  for (;;) {
  }
}
}  // extern "C"

namespace hlad::target {
uint32_t stack_high_water_bytes() {
  const uint32_t* p = __stack_start__;
  while (p < __stack_end__ && *p == kStackPaint) {
    ++p;
  }
  return static_cast<uint32_t>(reinterpret_cast<uintptr_t>(__stack_end__) - reinterpret_cast<uintptr_t>(p));
}
}  // namespace hlad::target
