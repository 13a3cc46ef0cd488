// The ECU cycle as both images run it: one static instance, configured once, stepped once per
// 10 ms tick with the CAN port of the board (bxCAN on the STM32, the loopback bus on QEMU).
#pragma once

#include <cstdint>

#include "hal/can.hpp"

namespace hlad::target {

// Configures the cycle for the image's parameter set; false when the configuration is refused.
bool cycle_init();
// One cycle at time now_us (microseconds since start). Bracketed by the markers by the caller.
void cycle_step(hal::CanPort& port, uint64_t now_us);

}  // namespace hlad::target
