// AES-128, bitsliced and fixsliced (firmware/secoc/aes128.hpp; README.md, "Constant time").
#include "firmware/secoc/aes128.hpp"

namespace hlad::secoc {
namespace {

using Planes = uint32_t[Aes128::kPlanes];

constexpr uint32_t rotr(uint32_t x, unsigned n) {
  return (x >> n) | (x << ((32U - n) & 31U));
}

uint32_t load_le32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}

void store_le32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
  p[2] = static_cast<uint8_t>(v >> 16);
  p[3] = static_cast<uint8_t>(v >> 24);
}

// Exchanges the bits of a at the positions (mask << n) with the bits of b at the positions mask.
inline void swapmove(uint32_t& a, uint32_t& b, uint32_t mask, unsigned n) {
  const uint32_t t = ((a >> n) ^ b) & mask;
  b ^= t;
  a ^= t << n;
}

// Word w of the input holds column c = w / 2 of block b = w % 2 (byte r at bit 8r + i for bit i).
// Stage k exchanges bit k of the word index with bit k of the bit position, so that afterwards word
// i holds bit i of every byte, the byte of word w, row r at bit 8r + w = 8r + 2c + b.
void transpose(Planes s) {
  for (int w = 0; w < 8; w += 2) swapmove(s[w], s[w + 1], 0x55555555U, 1U);
  for (int h = 0; h < 8; h += 4) {  // the pairs (0, 2), (1, 3), (4, 6), (5, 7)
    for (int w = h; w < h + 2; ++w) swapmove(s[w], s[w + 2], 0x33333333U, 2U);
  }
  for (int w = 0; w < 4; ++w) swapmove(s[w], s[w + 4], 0x0F0F0F0FU, 4U);
}

// The inverse of transpose(): the same stages in the opposite order.
void untranspose(Planes s) {
  for (int w = 0; w < 4; ++w) swapmove(s[w], s[w + 4], 0x0F0F0F0FU, 4U);
  for (int h = 0; h < 8; h += 4) {  // the pairs (0, 2), (1, 3), (4, 6), (5, 7)
    for (int w = h; w < h + 2; ++w) swapmove(s[w], s[w + 2], 0x33333333U, 2U);
  }
  for (int w = 0; w < 8; w += 2) swapmove(s[w], s[w + 1], 0x55555555U, 1U);
}

// The planes of the two blocks plus the planes k (a round key, or zero for the blocks alone); k
// and s are distinct arrays (restrict: no aliasing check and no second copy of the code).
void pack(const uint8_t* b0, const uint8_t* b1, const uint32_t* __restrict k, uint32_t* __restrict s) {
  uint32_t w[Aes128::kPlanes];
  for (int c = 0; c < 4; ++c) {
    w[2 * c] = load_le32(b0 + 4 * c);
    w[2 * c + 1] = load_le32(b1 + 4 * c);
  }
  transpose(w);
  for (int i = 0; i < Aes128::kPlanes; ++i) s[i] = w[i] ^ k[i];
}

void unpack(Planes s, uint8_t* b0, uint8_t* b1) {
  untranspose(s);
  for (int c = 0; c < 4; ++c) {
    store_le32(b0 + 4 * c, s[2 * c]);
    store_le32(b1 + 4 * c, s[2 * c + 1]);
  }
}

// ---- SubBytes ----------------------------------------------------------------------------------
// S(x) + 0x63 for every byte at once (the constant 0x63 is folded into the round keys: it passes
// ShiftRows and MixColumns unchanged). The circuit of Boyar and Peralta (New logic minimization
// techniques with applications to cryptology, 2009: the inversion in a tower field between two
// linear layers) without its four NOTs: 32 AND + 83 XOR. x0 is the most significant bit (plane
// 7). Checked on all 256 inputs by `tools/gen/aes_sbox.py --check firmware/secoc/aes128.cpp`.
[[gnu::noinline]] void sub_bytes(Planes s) {
  const uint32_t x0 = s[7], x1 = s[6], x2 = s[5], x3 = s[4], x4 = s[3], x5 = s[2], x6 = s[1], x7 = s[0];
  // top linear layer: 23 XOR
  const uint32_t y14 = x3 ^ x5;
  const uint32_t y13 = x0 ^ x6;
  const uint32_t y9 = x0 ^ x3;
  const uint32_t y8 = x0 ^ x5;
  const uint32_t t0 = x1 ^ x2;
  const uint32_t y1 = t0 ^ x7;
  const uint32_t y4 = y1 ^ x3;
  const uint32_t y12 = y13 ^ y14;
  const uint32_t y2 = y1 ^ x0;
  const uint32_t y5 = y1 ^ x6;
  const uint32_t y3 = y5 ^ y8;
  const uint32_t t1 = x4 ^ y12;
  const uint32_t y15 = t1 ^ x5;
  const uint32_t y20 = t1 ^ x1;
  const uint32_t y6 = y15 ^ x7;
  const uint32_t y10 = y15 ^ t0;
  const uint32_t y11 = y20 ^ y9;
  const uint32_t y7 = x7 ^ y11;
  const uint32_t y17 = y10 ^ y11;
  const uint32_t y19 = y10 ^ y8;
  const uint32_t y16 = t0 ^ y11;
  const uint32_t y21 = y13 ^ y16;
  const uint32_t y18 = x0 ^ y16;
  // the nonlinear middle: the inversion and the eighteen output products, 32 AND + 30 XOR
  const uint32_t t2 = y12 & y15;
  const uint32_t t3 = y3 & y6;
  const uint32_t t4 = t3 ^ t2;
  const uint32_t t5 = y4 & x7;
  const uint32_t t6 = t5 ^ t2;
  const uint32_t t7 = y13 & y16;
  const uint32_t t8 = y5 & y1;
  const uint32_t t9 = t8 ^ t7;
  const uint32_t t10 = y2 & y7;
  const uint32_t t11 = t10 ^ t7;
  const uint32_t t12 = y9 & y11;
  const uint32_t t13 = y14 & y17;
  const uint32_t t14 = t13 ^ t12;
  const uint32_t t15 = y8 & y10;
  const uint32_t t16 = t15 ^ t12;
  const uint32_t t17 = t4 ^ t14;
  const uint32_t t18 = t6 ^ t16;
  const uint32_t t19 = t9 ^ t14;
  const uint32_t t20 = t11 ^ t16;
  const uint32_t t21 = t17 ^ y20;
  const uint32_t t22 = t18 ^ y19;
  const uint32_t t23 = t19 ^ y21;
  const uint32_t t24 = t20 ^ y18;
  const uint32_t t25 = t21 ^ t22;
  const uint32_t t26 = t21 & t23;
  const uint32_t t27 = t24 ^ t26;
  const uint32_t t28 = t25 & t27;
  const uint32_t t29 = t28 ^ t22;
  const uint32_t t30 = t23 ^ t24;
  const uint32_t t31 = t22 ^ t26;
  const uint32_t t32 = t31 & t30;
  const uint32_t t33 = t32 ^ t24;
  const uint32_t t34 = t23 ^ t33;
  const uint32_t t35 = t27 ^ t33;
  const uint32_t t36 = t24 & t35;
  const uint32_t t37 = t36 ^ t34;
  const uint32_t t38 = t27 ^ t36;
  const uint32_t t39 = t29 & t38;
  const uint32_t t40 = t25 ^ t39;
  const uint32_t t41 = t40 ^ t37;
  const uint32_t t42 = t29 ^ t33;
  const uint32_t t43 = t29 ^ t40;
  const uint32_t t44 = t33 ^ t37;
  const uint32_t t45 = t42 ^ t41;
  const uint32_t z0 = t44 & y15;
  const uint32_t z1 = t37 & y6;
  const uint32_t z2 = t33 & x7;
  const uint32_t z3 = t43 & y16;
  const uint32_t z4 = t40 & y1;
  const uint32_t z5 = t29 & y7;
  const uint32_t z6 = t42 & y11;
  const uint32_t z7 = t45 & y17;
  const uint32_t z8 = t41 & y10;
  const uint32_t z9 = t44 & y12;
  const uint32_t z10 = t37 & y3;
  const uint32_t z11 = t33 & y4;
  const uint32_t z12 = t43 & y13;
  const uint32_t z13 = t40 & y5;
  const uint32_t z14 = t29 & y2;
  const uint32_t z15 = t42 & y9;
  const uint32_t z16 = t45 & y14;
  const uint32_t z17 = t41 & y8;
  // bottom linear layer with the affine matrix (its NOTs in the round keys): 30 XOR
  const uint32_t t46 = z15 ^ z16;
  const uint32_t t47 = z10 ^ z11;
  const uint32_t t48 = z5 ^ z13;
  const uint32_t t49 = z9 ^ z10;
  const uint32_t t50 = z2 ^ z12;
  const uint32_t t51 = z2 ^ z5;
  const uint32_t t52 = z7 ^ z8;
  const uint32_t t53 = z0 ^ z3;
  const uint32_t t54 = z6 ^ z7;
  const uint32_t t55 = z16 ^ z17;
  const uint32_t t56 = z12 ^ t48;
  const uint32_t t57 = t50 ^ t53;
  const uint32_t t58 = z4 ^ t46;
  const uint32_t t59 = z3 ^ t54;
  const uint32_t t60 = t46 ^ t57;
  const uint32_t t61 = z14 ^ t57;
  const uint32_t t62 = t52 ^ t58;
  const uint32_t t63 = t49 ^ t58;
  const uint32_t t64 = z4 ^ t59;
  const uint32_t t65 = t61 ^ t62;
  const uint32_t t66 = z1 ^ t63;
  const uint32_t t67 = t64 ^ t65;
  const uint32_t r3 = t53 ^ t66;
  s[7] = t59 ^ t63;
  s[6] = t64 ^ r3;
  s[5] = t55 ^ t67;
  s[4] = r3;
  s[3] = t51 ^ t66;
  s[2] = t47 ^ t65;
  s[1] = t56 ^ t62;
  s[0] = t48 ^ t60;
}

// ---- MixColumns on the state permuted by ShiftRows^-n ------------------------------------------
// Output byte (r, c) = 2 y(r, c) + 3 y(r+1, c+n) + y(r+2, c+2n) + y(r+3, c+3n) (indices mod 4).
// rotate<n>(x) brings byte (r+1, c+n) to (r, c): a word rotation by one row, then a rotation of
// each byte by n columns, folded into two rotations and a bit select.
// Per n (compile-time index): the bit rotation of n columns, and the bits that stay in their byte.
constexpr unsigned kColumnShift[4] = {0U, 2U, 4U, 6U};
constexpr uint32_t kStayMask[4] = {0xFFFFFFFFU, 0x3F3F3F3FU, 0x0F0F0F0FU, 0x03030303U};
constexpr uint32_t rotl(uint32_t x, unsigned n) {
  return (x << n) | (x >> ((32U - n) & 31U));
}
// With v = rotr(x, k): v ^ ((v ^ rotr(v, 8)) & m) = rotr(x ^ ((x ^ rotr(x, 8)) & rotl(m, k)), k),
// the rotation by k last, so that it folds into the operand of the next XOR.
template <unsigned N>
inline uint32_t next_diagonal(uint32_t x) {
  constexpr uint32_t kSelect = rotl(kStayMask[N], kColumnShift[N]);
  return rotr(x ^ ((x ^ rotr(x, 8U)) & kSelect), kColumnShift[N]);
}
template <>
inline uint32_t next_diagonal<0U>(uint32_t x) {
  return rotr(x, 8U);  // no column rotation: one row
}
// Two steps of next_diagonal (two rows, 2n columns): for odd n two columns, for even n none.
template <unsigned N>
inline uint32_t second_diagonal(uint32_t x) {
  constexpr uint32_t kSelect = rotl(0x0F0F0F0FU, 12U);
  return rotr(x ^ ((x ^ rotr(x, 8U)) & kSelect), 12U);
}
template <>
inline uint32_t second_diagonal<0U>(uint32_t x) {
  return rotr(x, 16U);
}
template <>
inline uint32_t second_diagonal<2U>(uint32_t x) {
  return rotr(x, 16U);
}

// With t = y + next(y): out = 2 t + next(y) + next(next(t)); 2 t is xtime on the planes. The
// round key k is added in the same pass (each plane stored once).
template <unsigned N>
inline void mix_columns_add_key(Planes s, const uint32_t* k) {
  uint32_t y1[Aes128::kPlanes] = {}, t[Aes128::kPlanes] = {};
  for (int i = 0; i < Aes128::kPlanes; ++i) {
    y1[i] = next_diagonal<N>(s[i]);
    t[i] = s[i] ^ y1[i];
  }
  const uint32_t x7 = t[7];  // x^8 = x^4 + x^3 + x + 1
  const uint32_t twice[Aes128::kPlanes] = {x7, t[0] ^ x7, t[1], t[2] ^ x7, t[3] ^ x7, t[4], t[5], t[6]};
  for (int i = 0; i < Aes128::kPlanes; ++i) {
    s[i] = twice[i] ^ y1[i] ^ second_diagonal<N>(t[i]) ^ k[i];
  }
}

inline void add_round_key(Planes s, const uint32_t* k) {
  for (int i = 0; i < Aes128::kPlanes; ++i) s[i] ^= k[i];
}

// Round j (1..9) works on the state permuted by ShiftRows^-j: its MixColumns variant is j mod 4.
template <unsigned N>
inline void round(Planes s, const uint32_t* k) {
  sub_bytes(s);
  mix_columns_add_key<N>(s, k);
}

constexpr uint8_t kRcon[Aes128::kRounds] = {0x01, 0x02, 0x04, 0x08, 0x10, 0x20, 0x40, 0x80, 0x1B, 0x36};

// S-box of the four bytes of w (the key schedule's SubWord), with the same circuit.
void sub_word(uint8_t w[4]) {
  uint8_t b[kBlockBytes] = {w[0], w[1], w[2], w[3]};
  const uint32_t none[Aes128::kPlanes] = {};
  Planes s;
  pack(b, b, none, s);
  sub_bytes(s);
  uint8_t other[kBlockBytes];
  unpack(s, b, other);
  for (int i = 0; i < 4; ++i) w[i] = static_cast<uint8_t>(b[i] ^ 0x63U);
}

}  // namespace

void Aes128::configure(const Key& key) {
  uint8_t w[4 * (kRounds + 1)][4];  // FIPS-197 5.2: the expanded key, word by word
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) w[i][j] = key.b[4 * i + j];
  }
  for (int i = 4; i < 4 * (kRounds + 1); ++i) {
    uint8_t temp[4] = {w[i - 1][0], w[i - 1][1], w[i - 1][2], w[i - 1][3]};
    if (i % 4 == 0) {
      uint8_t rot[4] = {temp[1], temp[2], temp[3], temp[0]};
      sub_word(rot);
      for (int j = 0; j < 4; ++j) temp[j] = rot[j];
      temp[0] = static_cast<uint8_t>(temp[0] ^ kRcon[i / 4 - 1]);
    }
    for (int j = 0; j < 4; ++j) w[i][j] = static_cast<uint8_t>(w[i - 4][j] ^ temp[j]);
  }
  for (int j = 0; j <= kRounds; ++j) {
    // Round key j permuted by ShiftRows^-j: byte (r, c) is the key's byte (r, c - j r).
    uint8_t k[kBlockBytes];
    const unsigned n = static_cast<unsigned>(j) & 3U;
    for (unsigned c = 0; c < 4U; ++c) {
      for (unsigned r = 0; r < 4U; ++r)
        k[4U * c + r] = w[4U * static_cast<unsigned>(j) + ((c - n * r) & 3U)][r];
    }
    const uint32_t none[kPlanes] = {};
    pack(k, k, none, rk_[j]);
    if (j > 0) {  // the S-box's constant 0x63 (bits 0, 1, 5, 6 of every byte)
      rk_[j][0] = ~rk_[j][0];
      rk_[j][1] = ~rk_[j][1];
      rk_[j][5] = ~rk_[j][5];
      rk_[j][6] = ~rk_[j][6];
    }
  }
  for (auto& word : w) {  // no copy of the key left on the stack
    for (uint8_t& byte : word) *static_cast<volatile uint8_t*>(&byte) = 0U;
  }
}

void Aes128::reset() {
  for (auto& k : rk_) {
    for (uint32_t& word : k) *static_cast<volatile uint32_t*>(&word) = 0U;
  }
}

void Aes128::rounds(const Block& in0, const Block& in1, uint32_t (&s)[kPlanes]) const {
  pack(in0.b, in1.b, rk_[0], s);
  for (int j = 1; j < 9; j += 4) {  // rounds 1..8: the four variants twice, one copy in flash
    round<1>(s, rk_[j]);
    round<2>(s, rk_[j + 1]);
    round<3>(s, rk_[j + 2]);
    round<0>(s, rk_[j + 3]);
  }
  round<1>(s, rk_[9]);
  sub_bytes(s);  // the last round's key is added by the caller, on its way out of the planes
}

// The state after the last round is permuted by ShiftRows^-10 = ShiftRows^-2: output byte (r, c)
// is state byte (r, c + 2r), which after untranspose() is byte r of word 2 ((c + 2r) mod 4) + b.
void Aes128::encrypt2(const Block& in0, const Block& in1, Block* out0, Block* out1) const {
  uint32_t s[kPlanes];
  rounds(in0, in1, s);
  add_round_key(s, rk_[kRounds]);
  untranspose(s);
  for (unsigned c = 0; c < 4U; ++c) {
    for (unsigned r = 0; r < 4U; ++r) {
      const unsigned w = 2U * ((c + 2U * r) & 3U);
      out0->b[4U * c + r] = static_cast<uint8_t>(s[w] >> (8U * r));
      out1->b[4U * c + r] = static_cast<uint8_t>(s[w + 1U] >> (8U * r));
    }
  }
}

void Aes128::encrypt2_first3(const Block& in0, const Block& in1, uint32_t* head0, uint32_t* head1) const {
  uint32_t s[kPlanes];
  rounds(in0, in1, s);
  // untranspose() reduced to the words 0, 1, 4, 5 the first 3 bytes are in: its first stage whole,
  // of the second the halves that land in them, of the third the two pairs that are them.
  const uint32_t* k = rk_[kRounds];  // the last round key, added here
  uint32_t w0 = s[0] ^ k[0], w1 = s[1] ^ k[1], w2 = s[2] ^ k[2], w3 = s[3] ^ k[3];
  uint32_t w4 = s[4] ^ k[4], w5 = s[5] ^ k[5], w6 = s[6] ^ k[6], w7 = s[7] ^ k[7];
  swapmove(w0, w4, 0x0F0F0F0FU, 4U);
  swapmove(w1, w5, 0x0F0F0F0FU, 4U);
  swapmove(w2, w6, 0x0F0F0F0FU, 4U);
  swapmove(w3, w7, 0x0F0F0F0FU, 4U);
  w0 ^= (((w0 >> 2U) ^ w2) & 0x33333333U) << 2U;
  w1 ^= (((w1 >> 2U) ^ w3) & 0x33333333U) << 2U;
  w4 ^= (((w4 >> 2U) ^ w6) & 0x33333333U) << 2U;
  w5 ^= (((w5 >> 2U) ^ w7) & 0x33333333U) << 2U;
  swapmove(w0, w1, 0x55555555U, 1U);
  swapmove(w4, w5, 0x55555555U, 1U);
  // Bytes 0, 1, 2 of the output: (r, c) = (0, 0), (1, 0), (2, 0), i.e. byte 0 of word 0, byte 1 of
  // word 4 (column 2), byte 2 of word 0; the odd words are the second block.
  *head0 = ((w0 & 0xFFU) << 16) | (((w4 >> 8) & 0xFFU) << 8) | ((w0 >> 16) & 0xFFU);
  *head1 = ((w1 & 0xFFU) << 16) | (((w5 >> 8) & 0xFFU) << 8) | ((w1 >> 16) & 0xFFU);
}

void Aes128::encrypt(const Block& in, Block* out) const {
  Block other;
  encrypt2(in, in, out, &other);
}

}  // namespace hlad::secoc
