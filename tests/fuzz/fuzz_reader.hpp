// A byte reader for the fuzz harnesses: reads past the end return 0 (the harness then runs its
// sound tail), so every input, however short, is a complete test case.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hlad::fuzz {

class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : p_(data), n_(size) {}
  bool empty() const { return n_ == 0; }
  size_t left() const { return n_; }
  uint8_t u8() {
    if (n_ == 0) return 0;
    --n_;
    return *p_++;
  }
  uint16_t u16() { return static_cast<uint16_t>(u8() | (u8() << 8)); }

 private:
  const uint8_t* p_;
  size_t n_;
};

}  // namespace hlad::fuzz
