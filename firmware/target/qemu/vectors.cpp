// Vector table of the mps2-an386 image (ARMv7-M B1.5.3; AN386 has 32 external interrupts, none
// used: the plant and the CAN bus are in-process). Faults end the run with a non-zero status.
#include <cstdint>

#include "firmware/target/common/startup.hpp"
#include "firmware/target/qemu/board.hpp"
#include "firmware/target/qemu/semihost.hpp"

extern "C" {
void qemu_fault(const char* what) {
  hlad::target::semihost::write0(what);
  hlad::target::semihost::exit(hlad::target::qemu::kExitFault);
}
void NMI_Handler(void) {
  qemu_fault("hlad-ecu-qemu: NMI\n");
}
void HardFault_Handler(void) {
  qemu_fault("hlad-ecu-qemu: HardFault\n");
}
void MemManage_Handler(void) {
  qemu_fault("hlad-ecu-qemu: MemManage\n");
}
void BusFault_Handler(void) {
  qemu_fault("hlad-ecu-qemu: BusFault\n");
}
void UsageFault_Handler(void) {
  qemu_fault("hlad-ecu-qemu: UsageFault\n");
}
void SysTick_Handler(void);
}

namespace {
using Vector = void (*)(void);
constexpr int kExternalIrqs = 32;
}  // namespace

extern "C" __attribute__((section(".isr_vector"), used))
const Vector hlad_vector_table[16 + kExternalIrqs] = {
    reinterpret_cast<Vector>(__stack_end__),  // initial SP
    Reset_Handler,
    NMI_Handler,
    HardFault_Handler,
    MemManage_Handler,
    BusFault_Handler,
    UsageFault_Handler,
    nullptr,
    nullptr,
    nullptr,
    nullptr,          // reserved
    Default_Handler,  // SVCall
    Default_Handler,  // DebugMonitor
    nullptr,          // reserved
    Default_Handler,  // PendSV
    SysTick_Handler,
    // External interrupts 0..31: none enabled.
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
};
