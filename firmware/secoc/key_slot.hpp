// The key slot: 32 bytes at a fixed flash address of each ECU image (firmware/target/README.md,
// "Key slot"), written when the ECU is provisioned and read once at start. It carries the
// vehicle's 128-bit SecOC key and the freshness epoch the sender's value starts from.
#pragma once

#include <cstdint>

#include "firmware/secoc/aes128.hpp"

namespace hlad::secoc {

struct KeySlot {
  uint32_t magic;    // kSlotMagic
  uint16_t version;  // kSlotVersion
  uint16_t epoch;    // the freshness value starts at epoch << 32 (advanced once per start, docs/security.md)
  uint8_t key[kBlockBytes];
  uint32_t reserved;  // 0xFFFFFFFF
  uint32_t crc;       // CRC-32 (IEEE 802.3) of the 28 bytes before it, little-endian fields
};
static_assert(sizeof(KeySlot) == 32, "the slot is 32 bytes without padding");

inline constexpr uint32_t kSlotMagic = 0x4B4C4448U;  // "HDLK" in flash (little-endian)
inline constexpr uint16_t kSlotVersion = 1U;

enum class SlotCheck : uint8_t { kOk = 0, kBlank, kBadMagic, kBadVersion, kBadCrc };

// CRC-32 of the slot's first 28 bytes as they lie in flash; bitwise, no table.
constexpr uint32_t slot_crc(const KeySlot& s) {
  uint8_t bytes[28] = {};
  for (int i = 0; i < 4; ++i) bytes[i] = static_cast<uint8_t>(s.magic >> (8 * i));
  for (int i = 0; i < 2; ++i) bytes[4 + i] = static_cast<uint8_t>(s.version >> (8 * i));
  for (int i = 0; i < 2; ++i) bytes[6 + i] = static_cast<uint8_t>(s.epoch >> (8 * i));
  for (int i = 0; i < kBlockBytes; ++i) bytes[8 + i] = s.key[i];
  for (int i = 0; i < 4; ++i) bytes[24 + i] = static_cast<uint8_t>(s.reserved >> (8 * i));
  uint32_t crc = 0xFFFFFFFFU;
  for (uint8_t b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320U & (0U - (crc & 1U)));
  }
  return ~crc;
}

// Whether the slot holds a key: kBlank for erased flash (all 0xFF), else the first rule broken.
SlotCheck check_slot(const KeySlot& s);
// The slot's key (meaningful only when check_slot is kOk).
Key slot_key(const KeySlot& s);

// A slot for key and epoch (provisioning tools and tests; constexpr for the test slot).
constexpr KeySlot make_slot(const Key& key, uint16_t epoch) {
  KeySlot s{kSlotMagic, kSlotVersion, epoch, {}, 0xFFFFFFFFU, 0U};
  for (int i = 0; i < kBlockBytes; ++i) s.key[i] = key.b[i];
  s.crc = slot_crc(s);
  return s;
}

}  // namespace hlad::secoc
