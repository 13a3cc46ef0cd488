#include "firmware/target/qemu/semihost.hpp"

namespace hlad::target::semihost {
namespace {
constexpr uint32_t kSysWrite0 = 0x04U;
constexpr uint32_t kSysExitExtended = 0x20U;
constexpr uint32_t kAdpStoppedApplicationExit = 0x20026U;

uint32_t call(uint32_t op, const void* arg) {
  register uint32_t r0 __asm("r0") = op;
  register const void* r1 __asm("r1") = arg;
  __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}
}  // namespace

void write0(const char* s) {
  (void)call(kSysWrite0, s);
}

void exit(uint32_t code) {
  const uint32_t block[2] = {kAdpStoppedApplicationExit, code};
  (void)call(kSysExitExtended, block);
  for (;;) {
  }
}

Line& Line::str(const char* s) {
  for (int i = 0; i < kCapacity && s[i] != '\0'; ++i) {
    put(s[i]);
  }
  return *this;
}

Line& Line::u32(uint32_t v) {
  char digits[10];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10U);
    v /= 10U;
  } while (v != 0U && n < 10);
  while (n > 0) {
    put(digits[--n]);
  }
  return *this;
}

Line& Line::i32(int32_t v) {
  if (v < 0) {
    put('-');
    return u32(0U - static_cast<uint32_t>(v));
  }
  return u32(static_cast<uint32_t>(v));
}

Line& Line::fixed(int64_t raw, int frac_bits, int decimals) {
  if (raw < 0) {
    put('-');
    raw = -raw;
  }
  uint64_t scale = 1U;
  for (int i = 0; i < decimals && i < 9; ++i) {
    scale *= 10U;
  }
  const uint64_t mag = static_cast<uint64_t>(raw);
  // Rounded to `decimals`: (mag * scale + half) >> frac_bits.
  const uint64_t scaled = (mag * scale + (uint64_t{1} << (frac_bits - 1))) >> frac_bits;
  u32(static_cast<uint32_t>(scaled / scale));
  if (decimals > 0) {
    put('.');
    uint64_t frac = scaled % scale;
    for (uint64_t div = scale / 10U; div > 0U; div /= 10U) {
      put(static_cast<char>('0' + (frac / div) % 10U));
    }
  }
  return *this;
}

void Line::flush() {
  buf_[len_] = '\n';
  buf_[len_ + 1] = '\0';
  write0(buf_);
  len_ = 0;
}

}  // namespace hlad::target::semihost
