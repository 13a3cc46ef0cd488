// Q-format fixed point with the fraction bits in the type: Fixed<int32_t, 16> is Q15.16.
//
// Rules (they hold for every operation below):
// - saturating: a result outside the raw range is clamped to min()/max(), never wraps;
// - round to nearest, ties away from zero, for every shift or division that drops bits;
// - division by zero is defined: x/0 = max() for x > 0, min() for x < 0, 0 for x = 0;
// - no implicit conversion to or from floating point. from_double() is constexpr and meant for
//   compile-time constants (firmware) and for host code; to_double() exists for host tools and
//   tests. The cross build proves firmware never converts at run time: the image links no
//   __aeabi_d* soft-double routine.
// Right shifts of negative values are arithmetic (GCC and Clang define it; C++20 mandates it).
#pragma once

#include <cstdint>
#include <limits>
#include <type_traits>

#include "firmware/fixed/compile_time.hpp"

namespace hlad {

namespace fixed_detail {

template <typename Raw>
struct Wide;
template <>
struct Wide<int16_t> {
  using type = int32_t;
};
template <>
struct Wide<int32_t> {
  using type = int64_t;
};

constexpr uint64_t magnitude(int64_t v) {
  return v < 0 ? uint64_t{0} - static_cast<uint64_t>(v) : static_cast<uint64_t>(v);
}

constexpr int64_t with_sign(uint64_t mag, bool negative) {
  // Clamp to the int64 range before the sign is applied (|INT64_MIN| is representable as mag).
  constexpr uint64_t kMaxPos = static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
  if (negative) {
    return mag > kMaxPos ? std::numeric_limits<int64_t>::min() : -static_cast<int64_t>(mag);
  }
  return mag > kMaxPos ? std::numeric_limits<int64_t>::max() : static_cast<int64_t>(mag);
}

// v / 2^s rounded to nearest, ties away from zero; s in [0, 63].
constexpr int64_t shift_right_round(int64_t v, int s) {
  if (s <= 0) {
    return v;
  }
  if (s > 63) {
    return 0;
  }
  const uint64_t mag = magnitude(v);
  const uint64_t half = uint64_t{1} << (s - 1);
  const uint64_t rounded = (mag >> s) + (((mag & ((uint64_t{1} << s) - 1U)) >= half) ? 1U : 0U);
  return with_sign(rounded, v < 0);
}

// v * 2^s saturated to the int64 range; s in [0, 62].
constexpr int64_t shift_left_saturate(int64_t v, int s) {
  if (s <= 0 || v == 0) {
    return v;
  }
  if (s > 62) {
    return v > 0 ? std::numeric_limits<int64_t>::max() : std::numeric_limits<int64_t>::min();
  }
  const int64_t limit = std::numeric_limits<int64_t>::max() >> s;
  if (v > limit) {
    return std::numeric_limits<int64_t>::max();
  }
  if (v < -limit) {
    return std::numeric_limits<int64_t>::min();
  }
  return static_cast<int64_t>(static_cast<uint64_t>(v) << s);
}

// round(v / 2^s), ties away from zero, for s in [1, 62] and |v| + 2^(s-1) < 2^63 (every product of
// two 32-bit raws): shift_right_round's value as floor((v + 2^(s-1) - [v < 0]) / 2^s) (for v = -m
// that is -floor((m + 2^(s-1)) / 2^s)), an add and a shift instead of the magnitude form.
[[gnu::always_inline]] constexpr int64_t add_shift_round(int64_t v, int s) {
  return (v + ((int64_t{1} << (s - 1)) - (v < 0 ? 1 : 0))) >> s;
}
static_assert(add_shift_round(1, 1) == 1 && add_shift_round(-1, 1) == -1 && add_shift_round(3, 1) == 2 &&
                  add_shift_round(-3, 1) == -2 && add_shift_round(-5, 2) == -1 &&
                  add_shift_round(-6, 2) == -2 && add_shift_round(6, 2) == 2 &&
                  add_shift_round((int64_t{1} << 23) - 1, 24) == 0 &&
                  add_shift_round(-(int64_t{1} << 23), 24) == -1 &&
                  add_shift_round(1 - (int64_t{1} << 23), 24) == 0,
              "ties away from zero, as shift_right_round");
static_assert(add_shift_round(int64_t{1} << 62, 24) == shift_right_round(int64_t{1} << 62, 24) &&
                  add_shift_round(-(int64_t{1} << 62), 24) == shift_right_round(-(int64_t{1} << 62), 24),
              "the product range's ends");

// v * 2^s for any signed s (right shifts round).
constexpr int64_t shift_round(int64_t v, int s) {
  return s >= 0 ? shift_left_saturate(v, s) : shift_right_round(v, -s);
}

// n / d rounded to nearest, ties away from zero; d = 0 saturates by the sign of n (0/0 = 0).
constexpr int64_t divide_round(int64_t n, int64_t d) {
  if (d == 0) {
    return n > 0 ? std::numeric_limits<int64_t>::max() : (n < 0 ? std::numeric_limits<int64_t>::min() : 0);
  }
  const uint64_t mn = magnitude(n);
  const uint64_t md = magnitude(d);
  if (((mn | md) >> 32) == 0) {  // both within 32 bits: the M4's UDIV, not libgcc's 64-bit divide
    const uint32_t n32 = static_cast<uint32_t>(mn);
    const uint32_t d32 = static_cast<uint32_t>(md);
    const uint32_t q32 = n32 / d32;
    const uint32_t r32 = n32 - q32 * d32;
    const uint64_t rounded32 = uint64_t{q32} + ((r32 >= d32 - r32) ? 1U : 0U);
    return with_sign(rounded32, (n < 0) != (d < 0));
  }
  const uint64_t q = mn / md;
  const uint64_t r = mn % md;
  const uint64_t rounded = q + ((r >= md - r) ? 1U : 0U);  // r >= d/2 without overflow
  return with_sign(rounded, (n < 0) != (d < 0));
}

// v saturated to Raw's range: v fits exactly when its truncation to Raw gives v back (one compare of
// the high word with the low word's sign on a 32-bit core, instead of two 64-bit compares).
template <typename Raw>
constexpr Raw saturate(int64_t v) {
  const Raw low = static_cast<Raw>(v);  // modulo 2^bits (C++20's rule, GCC's and Clang's before it)
  if (low == v) {
    return low;
  }
  return v < 0 ? std::numeric_limits<Raw>::min() : std::numeric_limits<Raw>::max();
}

}  // namespace fixed_detail

template <typename RawT, int FracBits>
class Fixed {
  static_assert(std::is_same_v<RawT, int16_t> || std::is_same_v<RawT, int32_t>,
                "Fixed stores int16_t or int32_t; products are computed in int64_t");
  static_assert(FracBits >= 0 && FracBits < static_cast<int>(sizeof(RawT) * 8),
                "fraction bits must leave the sign bit");

 public:
  using Raw = RawT;
  static constexpr int kFracBits = FracBits;
  static constexpr int64_t kOneRaw = int64_t{1} << FracBits;

  constexpr Fixed() = default;

  static constexpr Fixed from_raw(Raw raw) {
    Fixed f;
    f.raw_ = raw;
    return f;
  }
  // Saturating construction from a wide raw value with the same fraction bits.
  static constexpr Fixed from_wide_raw(int64_t raw) { return from_raw(fixed_detail::saturate<Raw>(raw)); }
  static constexpr Fixed from_int(int64_t v) {
    return from_wide_raw(fixed_detail::shift_left_saturate(v, FracBits));
  }
  // Compile-time constants (and host code): nearest representable value, saturated.
  static constexpr Fixed from_double(double v) {
    const double scaled = v * ct::pow2(FracBits);
    constexpr double kMax = static_cast<double>(std::numeric_limits<Raw>::max());
    constexpr double kMin = static_cast<double>(std::numeric_limits<Raw>::min());
    if (!(scaled == scaled)) {  // NaN has no value: zero is the defined answer
      return Fixed{};
    }
    if (scaled >= kMax) {
      return max();
    }
    if (scaled <= kMin) {
      return min();
    }
    const double rounded = scaled >= 0.0 ? scaled + 0.5 : scaled - 0.5;
    return from_raw(static_cast<Raw>(static_cast<int64_t>(rounded)));
  }
  static constexpr Fixed max() { return from_raw(std::numeric_limits<Raw>::max()); }
  static constexpr Fixed min() { return from_raw(std::numeric_limits<Raw>::min()); }
  static constexpr Fixed zero() { return Fixed{}; }
  static constexpr Fixed one() { return from_int(1); }
  // Smallest positive step: 2^-FracBits.
  static constexpr Fixed epsilon() { return from_raw(1); }

  constexpr Raw raw() const { return raw_; }
  // Host tools and tests only (see the file comment).
  constexpr double to_double() const { return static_cast<double>(raw_) / ct::pow2(FracBits); }
  // Truncation toward negative infinity of the integer part.
  constexpr int32_t floor_int() const { return static_cast<int32_t>(raw_ >> FracBits); }

  // Only the most negative raw has no negation in its own width: it saturates to max().
  constexpr Fixed operator-() const {
    return raw_ == std::numeric_limits<Raw>::min() ? max() : from_raw(static_cast<Raw>(-raw_));
  }
  // The wide sum saturated, in one word: a sum or difference overflows only towards raw_'s sign.
  constexpr Fixed operator+(Fixed o) const {
    Raw r{};
    if (__builtin_add_overflow(raw_, o.raw_, &r)) {
      return raw_ < 0 ? min() : max();
    }
    return from_raw(r);
  }
  constexpr Fixed operator-(Fixed o) const {
    Raw r{};
    if (__builtin_sub_overflow(raw_, o.raw_, &r)) {
      return raw_ < 0 ? min() : max();
    }
    return from_raw(r);
  }
  constexpr Fixed operator*(Fixed o) const {
    return from_wide_raw(fixed_detail::shift_right_round(static_cast<int64_t>(raw_) * o.raw_, FracBits));
  }
  constexpr Fixed operator/(Fixed o) const {
    if (o.raw_ == 0) {
      return raw_ > 0 ? max() : (raw_ < 0 ? min() : Fixed{});
    }
    return from_wide_raw(fixed_detail::divide_round(fixed_detail::shift_left_saturate(raw_, FracBits),
                                                    static_cast<int64_t>(o.raw_)));
  }
  constexpr Fixed& operator+=(Fixed o) { return *this = *this + o; }
  constexpr Fixed& operator-=(Fixed o) { return *this = *this - o; }
  constexpr Fixed& operator*=(Fixed o) { return *this = *this * o; }
  constexpr Fixed& operator/=(Fixed o) { return *this = *this / o; }

  // Multiplication and division by an integer (exact or rounded, saturating).
  constexpr Fixed mul_int(int32_t k) const { return from_wide_raw(static_cast<int64_t>(raw_) * k); }
  constexpr Fixed div_int(int32_t k) const {
    if (k == 0) {
      return raw_ > 0 ? max() : (raw_ < 0 ? min() : Fixed{});
    }
    return from_wide_raw(fixed_detail::divide_round(raw_, k));
  }

  friend constexpr bool operator==(Fixed a, Fixed b) { return a.raw_ == b.raw_; }
  friend constexpr bool operator!=(Fixed a, Fixed b) { return a.raw_ != b.raw_; }
  friend constexpr bool operator<(Fixed a, Fixed b) { return a.raw_ < b.raw_; }
  friend constexpr bool operator<=(Fixed a, Fixed b) { return a.raw_ <= b.raw_; }
  friend constexpr bool operator>(Fixed a, Fixed b) { return a.raw_ > b.raw_; }
  friend constexpr bool operator>=(Fixed a, Fixed b) { return a.raw_ >= b.raw_; }

 private:
  Raw raw_ = 0;
};

template <typename T>
struct is_fixed : std::false_type {};
template <typename R, int F>
struct is_fixed<Fixed<R, F>> : std::true_type {};
template <typename T>
inline constexpr bool is_fixed_v = is_fixed<T>::value;

// Format conversion: rounds when bits are dropped, saturates when the range shrinks.
template <typename To, typename R, int F>
constexpr To fixed_cast(Fixed<R, F> v) {
  static_assert(is_fixed_v<To>, "fixed_cast converts between Fixed formats");
  constexpr int kShift = F - To::kFracBits;
  if constexpr (kShift >= 1) {
    return To::from_wide_raw(fixed_detail::add_shift_round(v.raw(), kShift));  // |raw| <= 2^31
  } else {
    return To::from_wide_raw(fixed_detail::shift_round(v.raw(), To::kFracBits - F));
  }
}

// a * b in any formats, delivered in format Out (one rounding, saturating).
template <typename Out, typename Ra, int Fa, typename Rb, int Fb>
constexpr Out mul(Fixed<Ra, Fa> a, Fixed<Rb, Fb> b) {
  const int64_t product = static_cast<int64_t>(a.raw()) * static_cast<int64_t>(b.raw());
  constexpr int kShift = Fa + Fb - Out::kFracBits;
  if constexpr (kShift >= 1 && kShift <= 62) {
    return Out::from_wide_raw(fixed_detail::add_shift_round(product, kShift));  // |product| <= 2^62
  } else {
    return Out::from_wide_raw(fixed_detail::shift_round(product, Out::kFracBits - Fa - Fb));
  }
}

// a / b in any formats, delivered in format Out (one rounding, saturating; b = 0 saturates).
template <typename Out, typename Ra, int Fa, typename Rb, int Fb>
constexpr Out div(Fixed<Ra, Fa> a, Fixed<Rb, Fb> b) {
  constexpr int kShift = Out::kFracBits + Fb - Fa;  // numerator scale so the quotient has Out's bits
  static_assert(kShift >= -31 && kShift <= 62, "format combination out of the supported range");
  if (b.raw() == 0) {
    return a.raw() > 0 ? Out::max() : (a.raw() < 0 ? Out::min() : Out::zero());
  }
  int64_t numerator = a.raw();
  int64_t denominator = b.raw();
  if constexpr (kShift >= 0) {
    numerator = fixed_detail::shift_left_saturate(numerator, kShift);
  } else {
    denominator = fixed_detail::shift_left_saturate(denominator, -kShift);
  }
  return Out::from_wide_raw(fixed_detail::divide_round(numerator, denominator));
}

template <typename R, int F>
constexpr Fixed<R, F> abs(Fixed<R, F> v) {
  return v.raw() < 0 ? -v : v;
}
template <typename R, int F>
constexpr Fixed<R, F> min(Fixed<R, F> a, Fixed<R, F> b) {
  return b < a ? b : a;
}
template <typename R, int F>
constexpr Fixed<R, F> max(Fixed<R, F> a, Fixed<R, F> b) {
  return a < b ? b : a;
}
template <typename R, int F>
constexpr Fixed<R, F> clamp(Fixed<R, F> v, Fixed<R, F> lo, Fixed<R, F> hi) {
  return v < lo ? lo : (hi < v ? hi : v);
}

}  // namespace hlad
