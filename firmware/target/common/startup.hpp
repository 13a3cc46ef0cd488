// Reset path shared by both images: FPU on, .data copied, .bss cleared, stack painted,
// constructors run, then main(). Symbols come from common/sections.ld.
#pragma once

#include <cstdint>

extern "C" {
// Vector 1 of every image: enables the FPU in assembly (no FP instruction can precede it),
// then branches to hlad_startup().
void Reset_Handler(void);
void hlad_startup(void);
int main(void);
// Spins (the watchdog resets the STM32; the qemu image overrides the fault handlers).
void Default_Handler(void);

// Linker-script symbols (their addresses are the values).
extern uint32_t __data_load__[], __data_start__[], __data_end__[];
extern uint32_t __bss_start__[], __bss_end__[];
extern uint32_t __stack_start__[], __stack_end__[];
extern const uint32_t __isr_vector_start__[];
}

namespace hlad::target {
// The stack is painted with this word up to a margin below the startup frame, so the unused
// depth can be measured at run time (the static bound comes from tools/stack_usage.py).
inline constexpr uint32_t kStackPaint = 0x5AFE57ACU;

// Bytes of the stack region ever written (high-water mark), from the paint.
uint32_t stack_high_water_bytes();
}  // namespace hlad::target
