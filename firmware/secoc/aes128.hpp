// AES-128 encryption (FIPS-197) in constant time: bitsliced, two blocks at once, no table and no
// branch that depends on the key or the data (firmware/secoc/README.md, "Constant time").
//
// The state of two blocks is held as eight 32-bit bit planes: plane i holds bit i of each of the
// 32 bytes, the byte in row r, column c of block b at bit 8r + 2c + b. SubBytes is a Boolean
// circuit over the planes (Boyar and Peralta's, 32 AND + 83 XOR; tools/gen/aes_sbox.py --check
// runs it on all 256 inputs); ShiftRows is never applied to the state: round j works on the state permuted by
// ShiftRows^-j (a "fixsliced" representation), so its MixColumns mixes rotated diagonals instead
// of columns and its round key is stored permuted the same way.
#pragma once

#include <cstdint>

namespace hlad::secoc {

inline constexpr int kBlockBytes = 16;
struct Block {
  uint8_t b[kBlockBytes];
};
// An AES-128 key. Never logged: nothing in hlad prints or stores one outside the key slot.
struct Key {
  uint8_t b[kBlockBytes];
};

class Aes128 {
 public:
  // Expands the key (once, at start; `make bench-arm` counts it with CMAC's subkeys). Cold: built
  // for size, like the whole-block calls the frame path does not use.
  [[gnu::cold]] void configure(const Key& key);
  // Encrypts two blocks with the key at the cost of one (in and out may alias).
  [[gnu::cold]] void encrypt2(const Block& in0, const Block& in1, Block* out0, Block* out1) const;
  [[gnu::cold]] void encrypt(const Block& in, Block* out) const;
  // The first 3 bytes of each of the two outputs, big-endian (a truncated MAC's 24 bits).
  void encrypt2_first3(const Block& in0, const Block& in1, uint32_t* head0, uint32_t* head1) const;
  // Forgets the key (the round keys are overwritten).
  [[gnu::cold]] void reset();

  static constexpr int kRounds = 10;
  static constexpr int kPlanes = 8;

 private:
  // The ten rounds on two blocks but the last AddRoundKey (rk_[kRounds], the caller's); the state
  // left in planes (after untranspose(), word 2c + b: column c of block b, permuted by
  // ShiftRows^-2).
  void rounds(const Block& in0, const Block& in1, uint32_t (&s)[kPlanes]) const;
  uint32_t rk_[kRounds + 1][kPlanes] = {};  // bitsliced round keys, permuted for the fixslicing
};

}  // namespace hlad::secoc
