// Deterministic fixed-point transcendental functions: no tables built at run time, no caches,
// every loop with a compile-time bound, so each call costs the same whatever the argument.
// Polynomials are Abramowitz & Stegun's (A&S) minimax fits, evaluated in Q30 with int64 Horner
// (kernel::atan2_oct_q24: a Chebyshev fit on the octant's reduced range, in 32 x 32 products).
// Out-of-domain arguments return a defined, saturated value and never trap:
//   sqrt(x <= 0) = 0; exp saturates to Out::max() and underflows to 0; tan near +-pi/2 saturates;
//   acos clamps its argument to [-1, 1]; atan2(0, 0) = 0.
// Accuracy, measured by tests/fixed/test_fixmath.cpp against std:: in double over dense grids:
//   exp: relative <= 1e-6 where the result is >= 2^12 output steps (else <= 1 output step);
//   atan, atan2, acos: absolute <= 1e-7 rad; sin, cos: absolute <= 1e-8; sqrt: relative <= 1e-6
//   (and <= half an output step); tan: relative <= 1e-6 for |x| <= 1.5 rad.
#pragma once

#include <cstdint>
#include <type_traits>

#include "firmware/fixed/fixed.hpp"
#include "firmware/fixed/units.hpp"

namespace hlad::fx {

// ---- kernels on raw Q30 values (see fixmath.cpp) ----
namespace kernel {
// e^-r for r in [0, ln 2], Q30 in and out (A&S 4.2.45, |error| <= 2e-10).
int64_t exp_neg_q30(int64_t r_q30);
// atan(t) for t in [0, 1] (clamped to it), Q30 in and out (A&S 4.4.49, |error| <= 2e-8).
int64_t atan_unit_q30(int64_t t_q30);
// sin(r) and cos(r) for |r| <= pi/4, Q30 in and out (A&S 4.3.97 / 4.3.99, |error| <= 2e-9).
int64_t sin_small_q30(int64_t r_q30);
int64_t cos_small_q30(int64_t r_q30);
// round(num * 2^30 / den), ties up, for 0 <= num <= den, den > 0 (atan2's t), in 32-bit words.
uint32_t div_unit_q30(uint32_t num, uint32_t den);
// Rounded integer square root of a 64-bit value (64 bounded iterations).
uint32_t isqrt64(uint64_t v);
// e^x with x in Q30 (int64), result scaled to 2^out_frac_bits and saturated to int32.
int32_t exp_q30_to(int64_t x_q30, int out_frac_bits);
// atan2 of two raw values of the same format, result in Q24 radians.
int32_t atan2_raw_q24(int64_t y, int64_t x);
// The same for 32-bit raws, in 32-bit words (the same result).
int32_t atan2_raw_q24_32(int32_t y, int32_t x);
// atan2 of two 32-bit raws of the same format in Q24 radians, reduced to [0, tan(pi/8)] and a
// degree-9 odd polynomial in 32 x 32 -> 64 products: |error| <= 4e-8 rad (the Q24 rounding
// included; the steering's preview angles).
int32_t atan2_oct_q24(int32_t y, int32_t x);
// sin and cos of a Q24 angle, Q30 results.
void sincos_q24(int32_t angle_q24, int32_t* sin_q30, int32_t* cos_q30);
}  // namespace kernel

// sqrt(x) in the format of x; x <= 0 gives 0.
template <typename R, int F>
Fixed<R, F> sqrt(Fixed<R, F> x) {
  static_assert(F <= 32, "sqrt needs raw << F to fit 63 bits");
  if (x.raw() <= 0) {
    return Fixed<R, F>::zero();
  }
  const uint64_t scaled = static_cast<uint64_t>(static_cast<int64_t>(x.raw())) << F;
  return Fixed<R, F>::from_wide_raw(static_cast<int64_t>(kernel::isqrt64(scaled)));
}

// sqrt(a^2 + b^2) in the format of a and b, computed on 64 bits: no overflow of the squares.
template <typename R, int F>
Fixed<R, F> hypot(Fixed<R, F> a, Fixed<R, F> b) {
  const uint64_t ma = fixed_detail::magnitude(a.raw());
  const uint64_t mb = fixed_detail::magnitude(b.raw());
  // |raw| <= 2^31, so each square <= 2^62 and the sum < 2^63.
  return Fixed<R, F>::from_wide_raw(static_cast<int64_t>(kernel::isqrt64(ma * ma + mb * mb)));
}

// e^x delivered in format Out (default: the format of x).
template <typename Out, typename R, int F>
Out exp(Fixed<R, F> x) {
  static_assert(F <= 30, "exp takes inputs with at most 30 fraction bits");
  const int64_t x_q30 = static_cast<int64_t>(x.raw()) * (int64_t{1} << (30 - F));
  return Out::from_raw(static_cast<typename Out::Raw>(
      fixed_detail::saturate<typename Out::Raw>(kernel::exp_q30_to(x_q30, Out::kFracBits))));
}
template <typename R, int F>
Fixed<R, F> exp(Fixed<R, F> x) {
  return exp<Fixed<R, F>>(x);
}

// atan(x) in Q24 radians, any input format.
template <typename R, int F>
Radians atan(Fixed<R, F> x) {
  if constexpr (std::is_signed_v<R> && sizeof(R) <= 4 && F <= 30) {
    return Radians::from_raw(kernel::atan2_raw_q24_32(x.raw(), int32_t{1} << F));
  } else {
    return Radians::from_raw(kernel::atan2_raw_q24(x.raw(), int64_t{1} << F));
  }
}

// atan2(y, x) in Q24 radians, range [-pi, pi]; y and x share a format.
template <typename R, int F>
Radians atan2(Fixed<R, F> y, Fixed<R, F> x) {
  if constexpr (std::is_signed_v<R> && sizeof(R) <= 4) {
    return Radians::from_raw(kernel::atan2_raw_q24_32(y.raw(), x.raw()));
  } else {
    return Radians::from_raw(kernel::atan2_raw_q24(y.raw(), x.raw()));
  }
}

// sin and cos of any Q24 angle (reduced modulo 2*pi), Q30 results.
inline UnitInterval sin(Radians a) {
  int32_t s = 0;
  int32_t c = 0;
  kernel::sincos_q24(a.raw(), &s, &c);
  return UnitInterval::from_raw(s);
}
inline UnitInterval cos(Radians a) {
  int32_t s = 0;
  int32_t c = 0;
  kernel::sincos_q24(a.raw(), &s, &c);
  return UnitInterval::from_raw(c);
}
struct SinCos {
  UnitInterval sin;
  UnitInterval cos;
};
inline SinCos sincos(Radians a) {
  int32_t s = 0;
  int32_t c = 0;
  kernel::sincos_q24(a.raw(), &s, &c);
  return SinCos{UnitInterval::from_raw(s), UnitInterval::from_raw(c)};
}

// tan(a) in Q16, saturated where cos(a) is (near) zero.
inline Q16 tan(Radians a) {
  const SinCos sc = sincos(a);
  return div<Q16>(sc.sin, sc.cos);
}

// acos(u) in Q24 radians for u in [-1, 1] (clamped), range [0, pi].
inline Radians acos(UnitInterval u) {
  const UnitInterval one = UnitInterval::one();
  const UnitInterval c = clamp(u, -one, one);
  const UnitInterval s = sqrt(UnitInterval::from_wide_raw(
      fixed_detail::shift_right_round((int64_t{1} << 60) - static_cast<int64_t>(c.raw()) * c.raw(), 30)));
  return atan2(s, c);
}

// Wrap an angle into [-pi, pi).
Radians wrap_pi(Radians a);

inline constexpr Radians kPi = Radians::from_double(3.14159265358979323846);
inline constexpr Radians kHalfPi = Radians::from_double(1.57079632679489661923);

}  // namespace hlad::fx
