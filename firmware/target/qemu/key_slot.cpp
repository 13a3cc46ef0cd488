// The QEMU test image's key slot: the TEST key (firmware/secoc/test_key.hpp), the same the
// in-image plant authenticates with.
#include "firmware/target/common/key_slot.hpp"
#include "firmware/secoc/test_key.hpp"

extern "C" __attribute__((section(".hlad_key_slot"), used)) const hlad::secoc::KeySlot hlad_key_slot =
    hlad::secoc::testing::kTestSlot;
