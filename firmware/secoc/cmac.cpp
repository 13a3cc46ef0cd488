// AES-128-CMAC (firmware/secoc/cmac.hpp).
#include "firmware/secoc/cmac.hpp"

namespace hlad::secoc {
namespace {

// x * 2 in GF(2^128) (SP 800-38B 6.1): shift left one bit, XOR R_128 = 0x87 when the top bit was
// set; the XOR is masked so that no branch depends on the key.
Block doubled(const Block& x) {
  Block y;
  const uint8_t carry_mask = static_cast<uint8_t>(0U - (static_cast<unsigned>(x.b[0]) >> 7));
  for (int i = 0; i < kBlockBytes - 1; ++i) {
    y.b[i] = static_cast<uint8_t>((x.b[i] << 1) | (x.b[i + 1] >> 7));
  }
  y.b[kBlockBytes - 1] =
      static_cast<uint8_t>((static_cast<unsigned>(x.b[kBlockBytes - 1]) << 1U) ^ (carry_mask & 0x87U));
  return y;
}

void wipe(Block* x) {
  for (uint8_t& byte : x->b) *static_cast<volatile uint8_t*>(&byte) = 0U;
}

void xor_into(Block* x, const Block& y) {
  for (int i = 0; i < kBlockBytes; ++i) x->b[i] = static_cast<uint8_t>(x->b[i] ^ y.b[i]);
}

}  // namespace

void Cmac::configure(const Key& key) {
  aes_.configure(key);
  const Block zero{};
  Block l;
  aes_.encrypt(zero, &l);
  k1_ = doubled(l);
  k2_ = doubled(k1_);
  wipe(&l);
}

void Cmac::reset() {
  aes_.reset();
  wipe(&k1_);
  wipe(&k2_);
}

void Cmac::last_block(const uint8_t* part, size_t len, Block* out) const {
  // len <= 16; len == 16 only for a complete last block of a non-empty message.
  for (size_t i = 0; i < static_cast<size_t>(kBlockBytes); ++i) {
    out->b[i] = i < len ? part[i] : (i == len ? 0x80U : 0x00U);
  }
  xor_into(out, len == static_cast<size_t>(kBlockBytes) ? k1_ : k2_);
}

void Cmac::tag(const uint8_t* msg, size_t len, Block* out) const {
  constexpr size_t kBlock = kBlockBytes;
  // n blocks, at least one; the last is complete only when len is a non-zero multiple of 16.
  const size_t n = len == 0U ? 1U : (len + kBlock - 1U) / kBlock;
  Block x{};
  for (size_t i = 0; i + 1U < n; ++i) {  // bounded by the message length
    for (size_t j = 0; j < kBlock; ++j) x.b[j] = static_cast<uint8_t>(x.b[j] ^ msg[i * kBlock + j]);
    aes_.encrypt(x, &x);
  }
  Block last;
  const size_t done = (n - 1U) * kBlock;
  last_block(msg + done, len - done, &last);
  xor_into(&last, x);
  aes_.encrypt(last, out);
}

void Cmac::tag2_short(const uint8_t* m0, size_t len0, const uint8_t* m1, size_t len1, Block* t0,
                      Block* t1) const {
  Block b0, b1;
  constexpr size_t kBlock = kBlockBytes;
  last_block(m0, len0 > kBlock ? kBlock : len0, &b0);
  last_block(m1, len1 > kBlock ? kBlock : len1, &b1);
  aes_.encrypt2(b0, b1, t0, t1);
}

void Cmac::tag2_13_first24(const uint8_t (&m0)[13], const uint8_t (&m1)[13], uint32_t* t0,
                           uint32_t* t1) const {
  Block b0, b1;  // one incomplete block each: padded 10*, XOR K2
  for (int i = 0; i < 13; ++i) {
    b0.b[i] = static_cast<uint8_t>(m0[i] ^ k2_.b[i]);
    b1.b[i] = static_cast<uint8_t>(m1[i] ^ k2_.b[i]);
  }
  b0.b[13] = b1.b[13] = static_cast<uint8_t>(0x80U ^ k2_.b[13]);
  b0.b[14] = b1.b[14] = k2_.b[14];
  b0.b[15] = b1.b[15] = k2_.b[15];
  aes_.encrypt2_first3(b0, b1, t0, t1);
}

}  // namespace hlad::secoc
