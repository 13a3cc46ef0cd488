// Compile-time double arithmetic for folding the parameter file into fixed-point constants
// (std::exp and std::log are not constexpr in C++17). Firmware calls these only in constant
// expressions: the cross build proves it, the image links no soft-double routine. Host code (the
// calibration's run-time parameter sets, tests) may call them at run time. Every loop is bounded.
#pragma once

#include <cstdint>

namespace hlad::ct {

// 2^e, exact for |e| <= 400.
constexpr double pow2(int e) {
  double r = 1.0;
  for (int i = 0; i < (e < 0 ? -e : e) && i < 400; ++i) {  // bounded
    r = e < 0 ? r * 0.5 : r * 2.0;
  }
  return r;
}

// e^x: halve x until |x| <= 1/16 (at most 16 halvings), Taylor to 20 terms there, square back.
// Relative error below 2e-14 for |x| <= 1 and below 1e-12 for |x| <= 40 (each squaring doubles
// the rounding error; tests/fixed/test_compile_time.cpp), far below a Q30 step.
constexpr double exp(double x) {
  int halvings = 0;
  for (int i = 0; i < 16 && (x > 0.0625 || x < -0.0625); ++i) {
    x *= 0.5;
    ++halvings;
  }
  double term = 1.0;
  double sum = 1.0;
  for (int n = 1; n < 20; ++n) {
    term *= x / n;
    sum += term;
  }
  for (int i = 0; i < halvings; ++i) {
    sum *= sum;
  }
  return sum;
}

// ln x for x > 0 (x <= 0 gives -1e300): x = m 2^e with m in [1, 2], ln m = 2 atanh((m-1)/(m+1)).
// Absolute error below 1e-14 for x in [1e-12, 1e12].
constexpr double ln(double x) {
  if (x <= 0.0) return -1e300;
  int e = 0;
  while (x > 2.0 && e < 2000) {  // bounded
    x /= 2.0;
    ++e;
  }
  while (x < 1.0 && e > -2000) {  // bounded
    x *= 2.0;
    --e;
  }
  const double z = (x - 1.0) / (x + 1.0);
  double term = z;
  double sum = 0.0;
  for (int k = 1; k < 60; k += 2) {  // bounded: z <= 1/3, 30 terms reach 1e-16
    sum += term / k;
    term *= z * z;
  }
  return 2.0 * sum + e * 0.69314718055994530942;
}

// Nearest integer of a non-negative x (a half rounds up).
constexpr int round_nonneg(double x) {
  const int whole = static_cast<int>(x);
  return x - static_cast<double>(whole) >= 0.5 ? whole + 1 : whole;
}

// The same in 64 bits, for scale factors beyond int (x below 2^63).
constexpr int64_t round_nonneg_wide(double x) {
  const int64_t whole = static_cast<int64_t>(x);
  return x - static_cast<double>(whole) >= 0.5 ? whole + 1 : whole;
}

}  // namespace hlad::ct
