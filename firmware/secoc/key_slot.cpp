// The key slot (firmware/secoc/key_slot.hpp).
#include "firmware/secoc/key_slot.hpp"

namespace hlad::secoc {

SlotCheck check_slot(const KeySlot& s) {
  bool blank = s.magic == 0xFFFFFFFFU && s.version == 0xFFFFU && s.epoch == 0xFFFFU && s.crc == 0xFFFFFFFFU;
  for (uint8_t b : s.key) blank = blank && b == 0xFFU;
  if (blank) return SlotCheck::kBlank;
  if (s.magic != kSlotMagic) return SlotCheck::kBadMagic;
  if (s.version != kSlotVersion) return SlotCheck::kBadVersion;
  if (s.crc != slot_crc(s)) return SlotCheck::kBadCrc;
  return SlotCheck::kOk;
}

Key slot_key(const KeySlot& s) {
  Key k{};
  for (int i = 0; i < kBlockBytes; ++i) k.b[i] = s.key[i];
  return k;
}

}  // namespace hlad::secoc
