// Distinct bodies (the asm comment) so identical-code folding can never merge two markers.
#include "firmware/target/common/markers.hpp"

#define HLAD_MARKER(name)                                             \
  extern "C" __attribute__((noinline, noipa, used)) void name(void) { \
    __asm volatile("@ " #name ::: "memory");                          \
  }

HLAD_MARKER(hlad_cycle_begin)
HLAD_MARKER(hlad_cycle_end)
HLAD_MARKER(hlad_solve_begin)
HLAD_MARKER(hlad_solve_end)
HLAD_MARKER(hlad_bench_begin)
HLAD_MARKER(hlad_bench_end)
