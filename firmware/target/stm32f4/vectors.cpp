// Vector table of the STM32F407 image (RM0090 table 61): 16 core exceptions + IRQ 0..20.
// Only SysTick (the 100 Hz cycle tick) and CAN1 RX0 (FIFO 0 message pending) are used; every other vector
// points at Default_Handler (which spins until the watchdog resets the ECU). The table ends at the
// highest interrupt the image enables (CAN1 RX0, IRQ 20): an interrupt is taken only once enabled in
// the NVIC (all disabled out of reset, main.cpp enables CAN1 RX0 alone), so IRQ 21..81 never read a
// vector; the 61 words they would take (244 B of flash) are left out.
#include <cstdint>

#include "firmware/target/common/startup.hpp"
#include "firmware/target/stm32f4/board.hpp"

extern "C" {
void SysTick_Handler(void);
void CAN1_RX0_IRQHandler(void);
}

namespace hlad::target::stm32f4 {
using Vector = void (*)(void);

// The interrupts with a vector: IRQ 0 up to the highest one main.cpp enables.
constexpr uint32_t kIrqVectors = kIrqCan1Rx0 + 1U;
static_assert(kIrqVectors <= kIrqCount, "the table ends inside the device's interrupts");

// Exceptions 1..(15 + kIrqVectors): entry n - 1 holds exception number n.
struct Handlers {
  Vector v[15 + kIrqVectors];
};

constexpr Handlers make_handlers() {
  Handlers h{};
  for (uint32_t n = 2; n < 16 + kIrqVectors; ++n) {
    h.v[n - 1] = Default_Handler;
  }
  h.v[1 - 1] = Reset_Handler;
  constexpr uint32_t kReserved[] = {7U, 8U, 9U, 10U, 13U};
  for (const uint32_t n : kReserved) {
    h.v[n - 1] = nullptr;
  }
  h.v[15 - 1] = SysTick_Handler;
  h.v[16 + kIrqCan1Rx0 - 1] = CAN1_RX0_IRQHandler;
  return h;
}

struct VectorTable {
  uint32_t* initial_sp;  // word 0: the linker's end of the .stack region
  Handlers handlers;
};
static_assert(sizeof(VectorTable) == 4 * (16 + kIrqVectors), "37 words, no padding");
}  // namespace hlad::target::stm32f4

extern "C" __attribute__((section(".isr_vector"), used))
const hlad::target::stm32f4::VectorTable hlad_vector_table = {__stack_end__,
                                                              hlad::target::stm32f4::make_handlers()};
