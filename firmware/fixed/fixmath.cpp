#include "firmware/fixed/fixmath.hpp"

#include <cstddef>

#include "firmware/fixed/div_words.hpp"

namespace hlad::fx {
namespace {

using fixed_detail::divide_round;
using fixed_detail::magnitude;
using fixed_detail::shift_right_round;
using fixed_detail::shift_round;

// Compile-time Q30 constant (constexpr: no floating point at run time).
constexpr int64_t q30(double c) {
  return static_cast<int64_t>(c * 1073741824.0 + (c >= 0.0 ? 0.5 : -0.5));
}

constexpr int64_t kOneQ30 = int64_t{1} << 30;
constexpr int64_t kHalfPiQ30 = q30(1.57079632679489661923);
constexpr int64_t kPiQ30 = q30(3.14159265358979323846);
constexpr int64_t kQuarterPiQ30 = q30(0.78539816339744830962);
// ln 2 and pi/2 with more fraction bits for argument reduction (exact products of a power of 2).
constexpr int64_t kLn2Q40 = 762123384786;         // round(ln 2 * 2^40)
constexpr int64_t kHalfPiQ52 = 7074237752028440;  // round(pi/2 * 2^52)
constexpr int64_t kTwoPiQ52 = 4 * kHalfPiQ52;

// Q30 product of two Q30 values.
constexpr int64_t mul_q30(int64_t a, int64_t b) {
  return shift_right_round(a * b, 30);
}

// A&S 4.2.45: e^-x = 1 + a1 x + ... + a7 x^7 on [0, ln 2], |error| <= 2e-10.
constexpr int64_t kExpNeg[] = {q30(1.0),          q30(-0.9999999995), q30(0.4999999206), q30(-0.1666653019),
                               q30(0.0416573475), q30(-0.0083013598), q30(0.0013298820), q30(-0.0001413161)};
// A&S 4.4.49: atan(x)/x = 1 + a2 x^2 + ... + a16 x^16 on [0, 1], |error| <= 2e-8.
constexpr int64_t kAtan[] = {q30(1.0),           q30(-0.3333314528), q30(0.1999355085),
                             q30(-0.1420889944), q30(0.1065626393),  q30(-0.0752896400),
                             q30(0.0429096138),  q30(-0.0161657367), q30(0.0028662257)};
// A&S 4.3.97: sin(x)/x = 1 + a2 x^2 + ... + a10 x^10 on [0, pi/2], |error| <= 2e-9.
constexpr int64_t kSin[] = {q30(1.0),           q30(-0.1666666664), q30(0.0083333315),
                            q30(-0.0001984090), q30(0.0000027526),  q30(-0.0000000239)};
// A&S 4.3.99: cos(x) = 1 + a2 x^2 + ... + a10 x^10 on [0, pi/2], |error| <= 2e-9.
constexpr int64_t kCos[] = {q30(1.0),           q30(-0.4999999963), q30(0.0416666418),
                            q30(-0.0013888397), q30(0.0000247609),  q30(-0.0000002605)};

template <size_t N>
constexpr int64_t horner_q30(const int64_t (&c)[N], int64_t x) {
  int64_t acc = c[N - 1];
  // Not unrolled: the 64-bit Horner (exp's e^-r, the sin/cos fallback beyond |r| = 1) runs a few
  // times per solve; -O3's complete unroll of it costs 0.5 kB of flash for some 30 instructions.
#pragma GCC unroll 1
  for (size_t i = N - 1; i > 0; --i) {  // bounded: N - 1 steps
    acc = c[i - 1] + mul_q30(acc, x);
  }
  return acc;
}

// The same Horner scheme in 32-bit words for |x| <= 1 (Q30): SMULL and an add-and-shift rounding
// instead of 64 x 64 products and a rounding through the magnitude. Every accumulator Horner
// multiplies is then at most sum_{i>=1} |c_i| (each product's rounding keeps it within |acc|), so
// when that sum fits int32 (asserted per table) the 32-bit words give exactly the 64-bit results.
// round(a * b / 2^30), ties away from zero: floor((p + 2^29 - [p < 0]) / 2^30), |p| <= 2^62,
// as one multiply-accumulate (SMLAL) onto the rounding term; the term takes the signs' [a b < 0],
// which differs from [p < 0] only for p = 0, where both give 0.
// The empty asm keeps the result a 32-bit word: where GCC knows it fits, it drops the truncation
// and multiplies the 64-bit value in the next step (three multiplies instead of one SMULL).
inline int32_t mul_q30_32(int32_t a, int32_t b) {
  const int64_t acc = ((int64_t{1} << 29) + ((a ^ b) < 0 ? -1 : 0)) + static_cast<int64_t>(a) * b;
  int32_t r = static_cast<int32_t>(acc >> 30);
  __asm__("" : "+r"(r));
  return r;
}

template <size_t N>
constexpr bool horner_fits32(const int64_t (&c)[N]) {
  int64_t sum = 0;
  for (size_t i = 0; i < N; ++i) {  // bounded: N steps
    sum += c[i] < 0 ? -c[i] : c[i];
  }
  return sum <= INT32_MAX;
}
static_assert(horner_fits32(kSin) && horner_fits32(kCos) && horner_fits32(kAtan),
              "the 32-bit Horner needs sum |c_i| within int32");

template <size_t N>
int32_t horner_q30_32(const int64_t (&c)[N], int32_t x) {
  int32_t acc = static_cast<int32_t>(c[N - 1]);
  for (size_t i = N - 1; i > 0; --i) {  // bounded: N - 1 steps
    acc = static_cast<int32_t>(c[i - 1]) + mul_q30_32(acc, x);
  }
  return acc;
}

// |v| <= 1 in Q30: the polynomials' values reach 1 + 2e-9.
inline int32_t clamp_one_q30(int32_t v) {
  constexpr int32_t kOne = int32_t{1} << 30;
  return v > kOne ? kOne : (v < -kOne ? -kOne : v);
}

constexpr bool within_one(int64_t x_q30) {
  return x_q30 >= -kOneQ30 && x_q30 <= kOneQ30;
}

// sin and cos for |r| <= 1 in 32-bit words (r^2 <= 1, the polynomials < 2: all within int32).
int32_t sin_q30_32(int32_t r) {
  return mul_q30_32(r, horner_q30_32(kSin, mul_q30_32(r, r)));
}
int32_t cos_q30_32(int32_t r) {
  return horner_q30_32(kCos, mul_q30_32(r, r));
}

}  // namespace

namespace kernel {

// round(num * 2^30 / den), ties up, for 0 <= num <= den and 0 < den < 2^32 (the quotient is at
// most 2^30): divide_round's result for these operands, in 32-bit words on the M4's UDIV instead of
// libgcc's 64-bit division (div_words.hpp's long division at S = 30), out of line for the sources
// built for size.
uint32_t div_unit_q30(uint32_t num, uint32_t den) {
  if (den == 0U) {
    return num == 0U ? 0U : (1U << 30);  // outside the domain: the ratio's bound, 1
  }
  return div_unit_words<30>(num, den);
}

int64_t exp_neg_q30(int64_t r_q30) {
  return horner_q30(kExpNeg, r_q30);
}

int64_t atan_unit_q30(int64_t t_q30) {
  // Its domain [0, 1] (atan2's t), clamped: t^2 <= 1 and |t| * sum |c_i| < 2^31, the 32-bit Horner.
  const int32_t t = static_cast<int32_t>(t_q30 < 0 ? 0 : (t_q30 > kOneQ30 ? kOneQ30 : t_q30));
  return mul_q30_32(t, horner_q30_32(kAtan, mul_q30_32(t, t)));
}

int64_t sin_small_q30(int64_t r_q30) {
  if (within_one(r_q30)) {
    return sin_q30_32(static_cast<int32_t>(r_q30));
  }
  return mul_q30(r_q30, horner_q30(kSin, mul_q30(r_q30, r_q30)));
}

int64_t cos_small_q30(int64_t r_q30) {
  if (within_one(r_q30)) {
    return cos_q30_32(static_cast<int32_t>(r_q30));
  }
  return horner_q30(kCos, mul_q30(r_q30, r_q30));
}

uint32_t isqrt64(uint64_t v) {
  uint64_t remainder = v;
  uint64_t root = 0;
  uint64_t bit = uint64_t{1} << 62;
  for (int i = 0; i < 32; ++i) {  // one result bit per step, always 32 steps
    if (remainder >= root + bit) {
      remainder -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  // Round to nearest: v >= (root + 1/2)^2 exactly when the remainder exceeds root.
  if (remainder > root && root < 0xFFFFFFFFULL) {
    ++root;
  }
  return static_cast<uint32_t>(root);
}

int32_t exp_q30_to(int64_t x_q30, int out_frac_bits) {
  // e^x = 2^k * e^-r with k = ceil(x / ln 2), r = k ln 2 - x in [0, ln 2).
  // Beyond these bounds the result saturates to int32 or rounds to zero anyway.
  const int64_t k_max = 33 - out_frac_bits;
  const int64_t k_min = -(out_frac_bits + 2);
  const int64_t ln2_q30 = shift_right_round(kLn2Q40, 10);
  if (x_q30 > k_max * ln2_q30) {
    return INT32_MAX;
  }
  if (x_q30 < k_min * ln2_q30) {
    return 0;
  }
  const int64_t x_q40 = x_q30 * 1024;  // |x| < 45 here, so this fits easily
  int64_t k = x_q40 / kLn2Q40;         // truncation: ceil for x < 0, floor for x > 0
  if (k * kLn2Q40 < x_q40) {
    ++k;
  }
  const int64_t r_q30 = shift_right_round(k * kLn2Q40 - x_q40, 10);
  const int64_t p_q30 = exp_neg_q30(r_q30);
  const int64_t scaled = shift_round(p_q30, out_frac_bits + static_cast<int>(k) - 30);
  return static_cast<int32_t>(scaled > INT32_MAX ? INT32_MAX : scaled);
}

int32_t atan2_raw_q24(int64_t y, int64_t x) {
  if (x == 0 && y == 0) {
    return 0;
  }
  uint64_t ax = magnitude(x);
  uint64_t ay = magnitude(y);
  const bool steep = ay > ax;  // reduce to the first octant: t = min/max in [0, 1]
  uint64_t num = steep ? ax : ay;
  uint64_t den = steep ? ay : ax;
  for (int i = 0; i < 32 && den >= (uint64_t{1} << 32); ++i) {  // keep num << 30 inside 63 bits
    num >>= 1;
    den >>= 1;
  }
  const int64_t t_q30 = div_unit_q30(static_cast<uint32_t>(num), static_cast<uint32_t>(den));  // num <= den
  int64_t angle = atan_unit_q30(t_q30);
  if (steep) {
    angle = kHalfPiQ30 - angle;
  }
  if (x < 0) {
    angle = kPiQ30 - angle;
  }
  if (y < 0) {
    angle = -angle;
  }
  return static_cast<int32_t>(shift_right_round(angle, 6));
}

// atan2_raw_q24 for 32-bit operands in 32-bit words: the magnitudes fit a word, so the halving loop
// does nothing, and the angle is non-negative until its sign (t's atan <= pi/4, then pi/2 - a, pi -
// a: at most pi 2^30 < 2^32), so the rounding is (a + 2^5) >> 6 on the magnitude, as
// shift_right_round's: the same result, bit for bit.
int32_t atan2_raw_q24_32(int32_t y, int32_t x) {
  if (x == 0 && y == 0) {
    return 0;
  }
  const uint32_t ax = x < 0 ? 0U - static_cast<uint32_t>(x) : static_cast<uint32_t>(x);
  const uint32_t ay = y < 0 ? 0U - static_cast<uint32_t>(y) : static_cast<uint32_t>(y);
  const bool steep = ay > ax;  // reduce to the first octant: t = min/max in [0, 1]
  const uint32_t t_q30 = div_unit_q30(steep ? ax : ay, steep ? ay : ax);
  uint32_t angle = static_cast<uint32_t>(atan_unit_q30(t_q30));
  if (steep) {
    angle = static_cast<uint32_t>(kHalfPiQ30) - angle;
  }
  if (x < 0) {
    angle = static_cast<uint32_t>(kPiQ30) - angle;
  }
  const int32_t r = static_cast<int32_t>((angle + 32U) >> 6);
  return y < 0 ? -r : r;
}

// The high word of a 32 x 32 -> 64 product (one SMULL): floor(a b / 2^32).
inline int32_t mul_hi32(int32_t a, int32_t b) {
  return static_cast<int32_t>((static_cast<int64_t>(a) * b) >> 32);
}

// atan(u) / u = P(u^2) on [0, tan(pi/8) (1 + 2e-4)], Q31: the Chebyshev fit of degree 4 in u^2
// (near minimax), |u P(u^2) - atan(u)| <= 6.8e-9 in exact arithmetic.
constexpr int32_t kAtanOct[] = {2147483608, -715816107, 428939554, -297387580, 171268077};
constexpr uint32_t kTanEighthPiQ32 = 1779033704U;  // round(tan(pi/8) 2^32)

// atan2 reduced to [0, tan(pi/8)]: with a = min(|x|, |y|) <= b = max, atan(a / b) directly when a
// <= tan(pi/8) b, else pi/4 - atan(u) with u = (b - a) / (b + a) <= tan(pi/8) (tan(pi/4 - t) =
// (1 - tan t) / (1 + tan t)); one division (div_unit_q30, u in Q30), then five SMULLs: z = u^2 in
// Q32 (u 2^2 < 2^31), the Horner steps in Q31 (|acc| <= 1, each step floors: <= 2^-31), atan(u)
// in Q30. Error before the Q24 rounding <= 7.6e-9 rad (the fit, the floors, u's rounding: an
// integer model of these steps at 200,001 u in [0, tan(pi/8)] against a 30-digit atan); the
// kernel with its rounding against std::atan2 in test_fixmath: 3.79e-8 (bound 4e-8).
int32_t atan2_oct_q24(int32_t y, int32_t x) {
  if (x == 0 && y == 0) {
    return 0;
  }
  const uint32_t ax = x < 0 ? 0U - static_cast<uint32_t>(x) : static_cast<uint32_t>(x);
  const uint32_t ay = y < 0 ? 0U - static_cast<uint32_t>(y) : static_cast<uint32_t>(y);
  const bool steep = ay > ax;
  uint32_t a = steep ? ax : ay;
  uint32_t b = steep ? ay : ax;  // > 0
  const bool upper = a > static_cast<uint32_t>((static_cast<uint64_t>(b) * kTanEighthPiQ32) >> 32);
  uint32_t num = a;
  uint32_t den = b;
  if (upper) {
    if (b >= (1U << 31)) {  // only |INT32_MIN|: b + a must fit a word
      a >>= 1;
      b >>= 1;
    }
    num = b - a;
    den = b + a;
  }
  const int32_t u30 = static_cast<int32_t>(div_unit_q30(num, den));  // <= 0.4143 2^30
  const int32_t z32 = mul_hi32(u30 * 4, u30 * 4);                    // u^2 in Q32
  int32_t acc = kAtanOct[4];
  for (int i = 3; i >= 0; --i) {  // bounded: four steps
    acc = kAtanOct[i] + mul_hi32(acc, z32);
  }
  const int32_t t30 = mul_hi32(acc, u30 * 2);  // atan(u) in Q30, in [0, 0.393 2^30]
  uint32_t angle =
      upper ? static_cast<uint32_t>(kQuarterPiQ30) - static_cast<uint32_t>(t30) : static_cast<uint32_t>(t30);
  if (steep) {
    angle = static_cast<uint32_t>(kHalfPiQ30) - angle;
  }
  if (x < 0) {
    angle = static_cast<uint32_t>(kPiQ30) - angle;  // <= pi 2^30 < 2^32
  }
  const int32_t r = static_cast<int32_t>((angle + 32U) >> 6);
  return y < 0 ? -r : r;
}

void sincos_q24(int32_t angle_q24, int32_t* sin_q30, int32_t* cos_q30) {
  // a = n * pi/2 + r with |r| <= pi/4. |a| < pi/4 (the usual yaw and steer angles), i.e.
  // 2 |a| 2^28 < pi/2 in Q52: n = 0 and r is the angle itself (angle_q24 * 2^6 exactly), in 32-bit
  // words; else the reduction in Q52 (|a| < 128 rad, so a * 2^52 < 2^59).
  constexpr uint32_t kSmallMax = static_cast<uint32_t>((kHalfPiQ52 - 1) / (int64_t{1} << 29));
  const uint32_t a_mag =
      angle_q24 < 0 ? 0U - static_cast<uint32_t>(angle_q24) : static_cast<uint32_t>(angle_q24);
  int32_t r_q30 = 0;
  int quadrant = 0;
  if (a_mag <= kSmallMax) {
    r_q30 = angle_q24 * 64;  // exact: |a| 2^6 < 2^31 below pi/4
  } else {
    const int64_t a_q52 = static_cast<int64_t>(angle_q24) * (int64_t{1} << 28);
    const int64_t n = divide_round(a_q52, kHalfPiQ52);
    r_q30 = static_cast<int32_t>(shift_right_round(a_q52 - n * kHalfPiQ52, 22));
    quadrant = static_cast<int>(((n % 4) + 4) % 4);
  }
  // |r| <= pi/4: the 32-bit polynomials; |value| <= 1 + 2e-9, clamped into Q1.30's range (the
  // clamp is symmetric, so before the quadrant's negations as after).
  const int32_t s = clamp_one_q30(sin_q30_32(r_q30));
  const int32_t c = clamp_one_q30(cos_q30_32(r_q30));
  int32_t sin_v = s;
  int32_t cos_v = c;
  if (quadrant == 1) {
    sin_v = c;
    cos_v = -s;
  } else if (quadrant == 2) {
    sin_v = -s;
    cos_v = -c;
  } else if (quadrant == 3) {
    sin_v = -c;
    cos_v = s;
  }
  *sin_q30 = sin_v;
  *cos_q30 = cos_v;
}

}  // namespace kernel

// |a| < pi in Q24, the usual case (a yaw, a yaw's change): wrap_pi's n = 0 and no half-open end,
// so a itself; decided in one word (the largest such raw is kPi's less one, asserted in Q52).
constexpr uint32_t kBelowPiQ24 = static_cast<uint32_t>(kPi.raw() - 1);
static_assert(2 * (uint64_t{kBelowPiQ24} << 28) < static_cast<uint64_t>(kTwoPiQ52) &&
                  2 * (uint64_t{kBelowPiQ24 + 1} << 28) >= static_cast<uint64_t>(kTwoPiQ52),
              "the word test is wrap_pi's |a| < pi");

Radians wrap_pi(Radians a) {
  const uint32_t mag = a.raw() < 0 ? 0U - static_cast<uint32_t>(a.raw()) : static_cast<uint32_t>(a.raw());
  if (mag <= kBelowPiQ24) {
    return a;
  }
  const int64_t a_q52 = static_cast<int64_t>(a.raw()) * (int64_t{1} << 28);
  const bool small = 2 * magnitude(a_q52) < static_cast<uint64_t>(kTwoPiQ52);  // |a| < pi: n = 0
  const int64_t n = small ? 0 : divide_round(a_q52, kTwoPiQ52);
  int64_t r_q24 = shift_right_round(a_q52 - n * kTwoPiQ52, 28);
  const int64_t pi_q24 = kPi.raw();
  if (r_q24 >= pi_q24) {  // the half-open end: +pi maps to -pi
    r_q24 -= 2 * pi_q24;
  }
  return Radians::from_raw(static_cast<int32_t>(r_q24));
}

}  // namespace hlad::fx
