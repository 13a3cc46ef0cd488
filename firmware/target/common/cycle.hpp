// The ECU cycle as both images run it: one static hlad::ecu::Ecu, configured once for HLM-A,
// stepped once per 10 ms tick with the board's CAN port (bxCAN on the STM32, the loopback bus
// on QEMU). Marker placement and timing are the caller's.
#pragma once

#include <cstdint>

#include "firmware/cycle/ecu.hpp"
#include "hal/can.hpp"

namespace hlad::target {

// Configures the ECU (compile-time Config of HLM-A), provisions it from the image's key slot and
// installs the acceptance filters on port; false when the port refuses the filters.
bool cycle_init(hal::CanPort& port);
// One cycle at time now_us (microseconds since start).
void cycle_step(hal::CanPort& port, uint64_t now_us);
const ecu::Status& cycle_status();

}  // namespace hlad::target
