// ARM semihosting (ARM DUI0471 / "Semihosting for AArch32 and AArch64"): BKPT 0xAB with the
// operation in r0 and the parameter in r1. QEMU runs it with -semihosting-config enable=on.
#pragma once

#include <cstdint>

namespace hlad::target::semihost {

// SYS_WRITE0: writes a NUL-terminated string to the debug console (QEMU: its stderr).
void write0(const char* s);

// SYS_EXIT_EXTENDED with ADP_Stopped_ApplicationExit: QEMU exits with `code`.
[[noreturn]] void exit(uint32_t code);

// A line builder on a static buffer: no printf (newlib's pulls in the heap).
class Line {
 public:
  Line& str(const char* s);
  Line& u32(uint32_t v);
  Line& i32(int32_t v);
  // Fixed point with `frac_bits` fraction bits printed with `decimals` decimals (rounded).
  Line& fixed(int64_t raw, int frac_bits, int decimals);
  void flush();  // writes the line plus '\n' and clears it

 private:
  static constexpr int kCapacity = 160;
  char buf_[kCapacity + 2] = {};
  int len_ = 0;
  void put(char c) {
    if (len_ < kCapacity) {
      buf_[len_++] = c;
    }
  }
};

}  // namespace hlad::target::semihost
