// The mps2-an386 board as the qemu image uses it: the CPU clock SysTick counts (QEMU's MPS2
// SYSCLK is 25 MHz) and the exit codes of the run.
#pragma once

#include <cstdint>

namespace hlad::target::qemu {

inline constexpr uint32_t kCpuHz = 25000000U;  // hw/arm/mps2.c SYSCLK_FRQ
inline constexpr uint32_t kCycleHz = 100U;     // control at 100 Hz (docs/model.md, "Frame, units and road")

// Exit status of the run (SYS_EXIT_EXTENDED): 0 only for a sane run.
inline constexpr uint32_t kExitOk = 0U;
inline constexpr uint32_t kExitNoLaneChange = 1U;
inline constexpr uint32_t kExitCollision = 2U;
inline constexpr uint32_t kExitOffRoad = 3U;
inline constexpr uint32_t kExitConfig = 4U;
inline constexpr uint32_t kExitOverrun = 5U;
inline constexpr uint32_t kExitFault = 100U;

}  // namespace hlad::target::qemu
