// Vector table of the STM32F407 image (RM0090 table 61): 16 core exceptions + 82 interrupts.
// Only SysTick (the 100 Hz cycle tick) and CAN1 RX0 (FIFO 0 message pending) are used; every other vector
// points at Default_Handler (which spins until the watchdog resets the ECU).
#include <cstdint>

#include "firmware/target/common/startup.hpp"
#include "firmware/target/stm32f4/board.hpp"

extern "C" {
void SysTick_Handler(void);
void CAN1_RX0_IRQHandler(void);
}

namespace hlad::target::stm32f4 {
using Vector = void (*)(void);

// Exceptions 1..(15 + 82): entry n - 1 holds exception number n.
struct Handlers {
  Vector v[15 + kIrqCount];
};

constexpr Handlers make_handlers() {
  Handlers h{};
  for (uint32_t n = 2; n < 16 + kIrqCount; ++n) {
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
static_assert(sizeof(VectorTable) == 4 * (16 + kIrqCount), "98 words, no padding");
}  // namespace hlad::target::stm32f4

extern "C" __attribute__((section(".isr_vector"), used))
const hlad::target::stm32f4::VectorTable hlad_vector_table = {__stack_end__,
                                                              hlad::target::stm32f4::make_handlers()};
