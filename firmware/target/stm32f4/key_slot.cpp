// The production image's key slot: blank (erased flash, 0xFF). tools/keyslot.py writes the
// vehicle's key into it at provisioning; until then the ECU stays in init (nothing it would send
// is authentic). The test key is never linked into this image (make image checks it).
#include "firmware/target/common/key_slot.hpp"

extern "C" __attribute__((section(".hlad_key_slot"), used)) const hlad::secoc::KeySlot hlad_key_slot = {
    0xFFFFFFFFU,
    0xFFFFU,
    0xFFFFU,
    {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF},
    0xFFFFFFFFU,
    0xFFFFFFFFU};
