#include "firmware/target/common/cycle.hpp"

#include "firmware/target/common/key_slot.hpp"

namespace hlad::target {
namespace {
// Static storage: the whole ECU state lives in .bss (counted by make size).
ecu::Ecu g_ecu;
}  // namespace

bool cycle_init(hal::CanPort& port) {
  g_ecu.configure(ecu::kConfigHlmA);       // folded at compile time (flash)
  (void)g_ecu.provision(read_key_slot());  // without a valid slot the ECU stays in init
  g_ecu.reset();
  return ecu::Ecu::install_filters(port) == hal::CanStatus::kOk;
}

void cycle_step(hal::CanPort& port, uint64_t now_us) {
  g_ecu.step(port, now_us);
}

const ecu::Status& cycle_status() {
  return g_ecu.status();
}

}  // namespace hlad::target
