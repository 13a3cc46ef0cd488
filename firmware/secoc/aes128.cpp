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
  for (int w = 0; w < 8; w += (w % 2 == 0) ? 1 : 3) swapmove(s[w], s[w + 2], 0x33333333U, 2U);
  for (int w = 0; w < 4; ++w) swapmove(s[w], s[w + 4], 0x0F0F0F0FU, 4U);
}

// The inverse of transpose(): the same stages in the opposite order.
void untranspose(Planes s) {
  for (int w = 0; w < 4; ++w) swapmove(s[w], s[w + 4], 0x0F0F0F0FU, 4U);
  for (int w = 0; w < 8; w += (w % 2 == 0) ? 1 : 3) swapmove(s[w], s[w + 2], 0x33333333U, 2U);
  for (int w = 0; w < 8; w += 2) swapmove(s[w], s[w + 1], 0x55555555U, 1U);
}

void pack(const uint8_t* b0, const uint8_t* b1, Planes s) {
  for (int c = 0; c < 4; ++c) {
    s[2 * c] = load_le32(b0 + 4 * c);
    s[2 * c + 1] = load_le32(b1 + 4 * c);
  }
  transpose(s);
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
// ShiftRows and MixColumns unchanged). Inversion in the tower GF(((2^2)^2)^2) with polynomial
// bases, GF(4) = GF(2)[W]/(W^2+W+1), GF(16) = GF(4)[Z]/(Z^2+Z+W), GF(256) = GF(16)[Y]/(Y^2+Y+nu):
// a = hi Y + lo has a^-1 = (hi Y + hi + lo) / d with d = nu hi^2 + lo^2 + hi lo, and
// d^-1 is found the same way one level down. Between the basis changes, three layers: the linear
// forms every product needs (t), the products and the GF(16) inversion (a..e), the two last
// products and the way back to the polynomial basis with the affine matrix (p, q). Written by
// tools/gen/aes_sbox.py, which derives the basis and checks the circuit on all 256 inputs,
// and prints it as these four functions.

// The linear forms t every product needs, from the input planes s.
void sbox_forms(const uint32_t* s, uint32_t* t) {
  t[0] = s[1] ^ s[6];
  t[1] = s[4] ^ s[7];
  t[2] = s[3] ^ t[0];
  t[3] = s[0] ^ s[2];
  t[4] = s[4] ^ s[5];
  t[5] = s[5] ^ s[7];
  t[6] = s[6] ^ t[1];
  t[7] = s[1] ^ t[3];
  t[8] = s[2] ^ t[2];
  t[9] = s[0] ^ s[5];
  t[10] = s[2] ^ s[3];
  t[11] = s[5] ^ t[6];
  t[12] = s[7] ^ t[0];
  t[13] = s[0] ^ t[4];
  t[14] = s[1] ^ t[5];
  t[15] = s[1] ^ t[10];
  t[16] = s[2] ^ s[5];
  t[17] = s[3] ^ s[6];
  t[18] = s[3] ^ t[3];
  t[19] = s[3] ^ t[9];
  t[20] = s[4] ^ t[2];
  t[21] = s[4] ^ t[7];
  t[22] = s[5] ^ t[1];
  t[23] = s[5] ^ t[2];
  t[24] = s[5] ^ t[7];
  t[25] = s[7] ^ t[2];
  t[26] = s[7] ^ t[17];
  t[27] = t[0] ^ t[1];
  t[28] = t[0] ^ t[4];
  t[29] = t[1] ^ t[2];
  t[30] = t[1] ^ t[8];
  t[31] = t[3] ^ t[12];
  t[32] = t[4] ^ t[8];
  t[33] = t[5] ^ t[7];
  t[34] = t[5] ^ t[8];
  t[35] = t[6] ^ t[10];
  t[36] = t[11] ^ t[18];
}

// e = d^-1 in GF(16), d = nu hi^2 + lo^2 + hi lo from the forms t and s.
void sbox_inverse(const uint32_t* s, const uint32_t* t, uint32_t* e) {
  const uint32_t a0 = t[32] & t[16];
  const uint32_t a1 = t[5] & t[25];
  const uint32_t a2 = t[30] & t[34];
  const uint32_t a3 = t[35] & t[9];
  const uint32_t a4 = t[27] & s[3];
  const uint32_t a5 = t[15] & t[19];
  const uint32_t a6 = t[14] & t[3];
  const uint32_t a7 = t[28] & t[12];
  const uint32_t a8 = t[6] & t[31];
  const uint32_t d0 = t[13] ^ a0 ^ a2 ^ a3 ^ a4;
  const uint32_t d1 = t[11] ^ a1 ^ a2 ^ a3 ^ a5;
  const uint32_t d2 = t[0] ^ a3 ^ a4 ^ a6 ^ a7;
  const uint32_t d3 = t[26] ^ a3 ^ a5 ^ a6 ^ a8;
  // e = d^-1 in GF(16)
  const uint32_t b0 = d2 & d0, b1 = d3 & d1, b2 = (d2 ^ d3) & (d0 ^ d1);
  const uint32_t f0 = d0 ^ d1 ^ d3 ^ b0 ^ b1;
  const uint32_t f1 = d1 ^ d2 ^ b0 ^ b2;
  const uint32_t g0 = f0 ^ f1;
  const uint32_t u0 = d0 ^ d2, u1 = d1 ^ d3;
  const uint32_t c0 = u0 & g0, c1 = u1 & f1, c2 = (u0 ^ u1) & f0;
  const uint32_t c3 = d2 & g0, c4 = d3 & f1, c5 = (d2 ^ d3) & f0;
  e[0] = c0 ^ c1;
  e[1] = c0 ^ c2;
  e[2] = c3 ^ c4;
  e[3] = c3 ^ c5;
}

// The products (hi + lo) e and hi e, and the way back to the polynomial basis with the
// affine matrix, into s.
void sbox_products(const uint32_t* t, const uint32_t* e, uint32_t* s) {
  const uint32_t e02 = e[0] ^ e[2], e13 = e[1] ^ e[3];
  const uint32_t p0 = t[20] & e[2];
  const uint32_t p1 = t[23] & e[3];
  const uint32_t p2 = t[4] & (e[2] ^ e[3]);
  const uint32_t p3 = t[36] & e[0];
  const uint32_t p4 = t[29] & e[1];
  const uint32_t p5 = t[24] & (e[0] ^ e[1]);
  const uint32_t p6 = t[33] & e02;
  const uint32_t p7 = t[22] & e13;
  const uint32_t p8 = t[21] & (e02 ^ e13);
  const uint32_t p9 = t[32] & e[2];
  const uint32_t p10 = t[5] & e[3];
  const uint32_t p11 = t[30] & (e[2] ^ e[3]);
  const uint32_t p12 = t[35] & e[0];
  const uint32_t p13 = t[27] & e[1];
  const uint32_t p14 = t[15] & (e[0] ^ e[1]);
  const uint32_t p15 = t[14] & e02;
  const uint32_t p16 = t[28] & e13;
  const uint32_t p17 = t[6] & (e02 ^ e13);
  // back to the polynomial basis, with the affine matrix
  const uint32_t q0 = p9 ^ p17;
  const uint32_t q1 = p0 ^ p3;
  const uint32_t q2 = p10 ^ q0;
  const uint32_t q3 = p2 ^ q1;
  const uint32_t q4 = p4 ^ q2;
  const uint32_t q5 = p7 ^ p8;
  const uint32_t q6 = p4 ^ p6;
  const uint32_t q7 = p5 ^ p16;
  const uint32_t q8 = p11 ^ p13;
  const uint32_t q9 = q3 ^ q4;
  const uint32_t q10 = q5 ^ q7;
  const uint32_t q11 = p0 ^ p1;
  const uint32_t q12 = p1 ^ p8;
  const uint32_t q13 = p3 ^ p7;
  const uint32_t q14 = p9 ^ p12;
  const uint32_t q15 = p12 ^ p13;
  const uint32_t q16 = p14 ^ p15;
  const uint32_t q17 = p15 ^ q9;
  const uint32_t q18 = p16 ^ q9;
  const uint32_t q19 = q0 ^ q8;
  const uint32_t q20 = q1 ^ q6;
  const uint32_t q21 = q2 ^ q3;
  const uint32_t q22 = q4 ^ q10;
  const uint32_t q23 = q5 ^ q11;
  const uint32_t q24 = q6 ^ q8;
  const uint32_t q25 = q10 ^ q21;
  const uint32_t q26 = q12 ^ q20;
  const uint32_t q27 = q13 ^ q14;
  const uint32_t q28 = q15 ^ q17;
  const uint32_t q29 = q16 ^ q19;
  const uint32_t q30 = q24 ^ q27;
  s[0] = q18;
  s[1] = q26;
  s[2] = q23;
  s[3] = q28;
  s[4] = q25;
  s[5] = q22;
  s[6] = q29;
  s[7] = q30;
}

// SubBytes on the eight planes: the three layers in turn.
void sub_bytes(Planes s) {
  // N = 2, nu = 10: 106 XOR + 36 AND
  uint32_t t[37];
  uint32_t e[4];
  sbox_forms(s, t);
  sbox_inverse(s, t, e);
  sbox_products(t, e, s);
}

// ---- MixColumns on the state permuted by ShiftRows^-n ------------------------------------------
// Output byte (r, c) = 2 y(r, c) + 3 y(r+1, c+n) + y(r+2, c+2n) + y(r+3, c+3n) (indices mod 4).
// rotate<n>(x) brings byte (r+1, c+n) to (r, c): a word rotation by one row, then a rotation of
// each byte by n columns, folded into two rotations and a bit select.
// Per n (compile-time index): the bit rotation of n columns, and the bits that stay in their byte.
constexpr unsigned kColumnShift[4] = {0U, 2U, 4U, 6U};
constexpr uint32_t kStayMask[4] = {0xFFFFFFFFU, 0x3F3F3F3FU, 0x0F0F0F0FU, 0x03030303U};
template <unsigned N>
inline uint32_t next_diagonal(uint32_t x) {
  const uint32_t v = rotr(x, kColumnShift[N]);
  return v ^ ((v ^ rotr(v, 8U)) & kStayMask[N]);
}
template <>
inline uint32_t next_diagonal<0U>(uint32_t x) {
  return rotr(x, 8U);  // no column rotation: one row
}
// Two steps of next_diagonal (two rows, 2n columns): for odd n two columns, for even n none.
template <unsigned N>
inline uint32_t second_diagonal(uint32_t x) {
  const uint32_t v = rotr(x, 12U);
  return v ^ ((v ^ rotr(v, 8U)) & 0x0F0F0F0FU);
}
template <>
inline uint32_t second_diagonal<0U>(uint32_t x) {
  return rotr(x, 16U);
}
template <>
inline uint32_t second_diagonal<2U>(uint32_t x) {
  return rotr(x, 16U);
}

// With t = y + next(y): out = 2 t + next(y) + next(next(t)); 2 t is xtime on the planes.
template <unsigned N>
void mix_columns(Planes s) {
  uint32_t y1[Aes128::kPlanes] = {}, t[Aes128::kPlanes] = {};
  for (int i = 0; i < Aes128::kPlanes; ++i) {
    y1[i] = next_diagonal<N>(s[i]);
    t[i] = s[i] ^ y1[i];
  }
  const uint32_t x7 = t[7];  // x^8 = x^4 + x^3 + x + 1
  const uint32_t twice[Aes128::kPlanes] = {x7, t[0] ^ x7, t[1], t[2] ^ x7, t[3] ^ x7, t[4], t[5], t[6]};
  for (int i = 0; i < Aes128::kPlanes; ++i) {
    s[i] = twice[i] ^ y1[i] ^ second_diagonal<N>(t[i]);
  }
}

inline void add_round_key(Planes s, const uint32_t* k) {
  for (int i = 0; i < Aes128::kPlanes; ++i) s[i] ^= k[i];
}

// Round j (1..9) works on the state permuted by ShiftRows^-j: its MixColumns variant is j mod 4.
template <unsigned N>
inline void round(Planes s, const uint32_t* k) {
  sub_bytes(s);
  mix_columns<N>(s);
  add_round_key(s, k);
}

constexpr uint8_t kRcon[Aes128::kRounds] = {0x01, 0x02, 0x04, 0x08, 0x10, 0x20, 0x40, 0x80, 0x1B, 0x36};

// S-box of the four bytes of w (the key schedule's SubWord), with the same circuit.
void sub_word(uint8_t w[4]) {
  uint8_t b[kBlockBytes] = {w[0], w[1], w[2], w[3]};
  Planes s;
  pack(b, b, s);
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
    pack(k, k, rk_[j]);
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
  pack(in0.b, in1.b, s);
  add_round_key(s, rk_[0]);
  for (int j = 1; j < 9; j += 4) {  // rounds 1..8: the four variants twice, one copy in flash
    round<1>(s, rk_[j]);
    round<2>(s, rk_[j + 1]);
    round<3>(s, rk_[j + 2]);
    round<0>(s, rk_[j + 3]);
  }
  round<1>(s, rk_[9]);
  sub_bytes(s);
  add_round_key(s, rk_[10]);
  untranspose(s);
}

// The state after the last round is permuted by ShiftRows^-10 = ShiftRows^-2: output byte (r, c)
// is state byte (r, c + 2r), which after untranspose() is byte r of word 2 ((c + 2r) mod 4) + b.
void Aes128::encrypt2(const Block& in0, const Block& in1, Block* out0, Block* out1) const {
  uint32_t s[kPlanes];
  rounds(in0, in1, s);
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
  // Bytes 0, 1, 2 of the output: (r, c) = (0, 0), (1, 0), (2, 0), i.e. byte 0 of word 0, byte 1 of
  // word 4 (column 2), byte 2 of word 0; the odd words are the second block.
  *head0 = ((s[0] & 0xFFU) << 16) | (((s[4] >> 8) & 0xFFU) << 8) | ((s[0] >> 16) & 0xFFU);
  *head1 = ((s[1] & 0xFFU) << 16) | (((s[5] >> 8) & 0xFFU) << 8) | ((s[1] >> 16) & 0xFFU);
}

void Aes128::encrypt(const Block& in, Block* out) const {
  Block other;
  encrypt2(in, in, out, &other);
}

}  // namespace hlad::secoc
