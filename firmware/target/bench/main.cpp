// hlad-bench-qemu: the kernel bench image for QEMU's mps2-an386 (make bench-arm, make image-test).
// A separate image so the ECU image carries no second solver (its RAM stays within budget).
#include "firmware/target/bench/bench.hpp"
#include "firmware/target/common/startup.hpp"
#include "firmware/target/qemu/board.hpp"
#include "firmware/target/qemu/semihost.hpp"

extern "C" void SysTick_Handler(void) {}  // SysTick is not started in this image

int main() {
  const bool ok = hlad::target::bench::run();
  hlad::target::semihost::Line line;
  line.str("hlad-bench-qemu: stack high water ")
      .u32(hlad::target::stack_high_water_bytes())
      .str(" B")
      .flush();
  hlad::target::semihost::exit(ok ? hlad::target::qemu::kExitOk : hlad::target::qemu::kExitFault);
}
