// AES-128-CMAC (NIST SP 800-38B, RFC 4493): the message authentication code of firmware/secoc.
// Constant time in the key and the data (the AES is bitsliced; the subkey doubling and the
// padding use masks, not branches); the message length is public.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/secoc/aes128.hpp"

namespace hlad::secoc {

class Cmac {
 public:
  // The key schedule and the subkeys K1, K2 (SP 800-38B 6.1), once at start (cold: for size).
  [[gnu::cold]] void configure(const Key& key);
  // Forgets the key.
  [[gnu::cold]] void reset();
  // The 128-bit tag of msg[0 .. len) (SP 800-38B 6.2), any length.
  void tag(const uint8_t* msg, size_t len, Block* out) const;
  // The tags of two messages of at most one block each, in one AES call (the per-frame path).
  void tag2_short(const uint8_t* m0, size_t len0, const uint8_t* m1, size_t len1, Block* t0, Block* t1) const;
  // The first 24 bits of the tags of two 13-byte messages (the SecOC frames' inputs), one AES call.
  void tag2_13_first24(const uint8_t (&m0)[13], const uint8_t (&m1)[13], uint32_t* t0, uint32_t* t1) const;

 private:
  // The last block of a message: complete -> XOR K1, else padded with 10* -> XOR K2.
  void last_block(const uint8_t* part, size_t len, Block* out) const;
  Aes128 aes_;
  Block k1_{};
  Block k2_{};
};

}  // namespace hlad::secoc
