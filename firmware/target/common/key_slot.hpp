// The image's key slot (firmware/secoc/key_slot.hpp; firmware/target/README.md, "Key slot"): one
// 32-byte object at the start of the KEYSLOT flash region, defined per image (the production
// image: blank, erased flash; the QEMU image: the test slot), read once at start.
#pragma once

#include "firmware/secoc/key_slot.hpp"

extern "C" const hlad::secoc::KeySlot hlad_key_slot;

namespace hlad::target {

// A copy of the slot read byte by byte through a volatile pointer: the flash is written by the
// provisioning tool after the build, so the compiler must not assume the initialiser it saw.
inline secoc::KeySlot read_key_slot() {
  secoc::KeySlot s{};
  const volatile uint8_t* from = reinterpret_cast<const volatile uint8_t*>(&hlad_key_slot);
  uint8_t* to = reinterpret_cast<uint8_t*>(&s);
  for (unsigned i = 0; i < sizeof(secoc::KeySlot); ++i) to[i] = from[i];
  return s;
}

}  // namespace hlad::target
