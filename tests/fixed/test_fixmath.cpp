// Accuracy of the fixed-point transcendental functions: dense sweeps of each domain against
// std:: in double (the oracle), and the defined values at and beyond the range ends.
// Each test prints the worst error it measured.
#include <cmath>
#include <random>

#include "firmware/fixed/fixmath.hpp"
#include "tests/cmocka_cxx.hpp"

using hlad::Q16;
using hlad::Q24;
using hlad::Q30;
using hlad::Radians;
namespace fx = hlad::fx;

namespace {

constexpr double kStepQ16 = 1.0 / 65536.0;
constexpr double kStepQ30 = 1.0 / 1073741824.0;

struct Worst {
  double error = 0.0;
  double at = 0.0;
  void take(double e, double x) {
    if (e > error) {
      error = e;
      at = x;
    }
  }
};

}  // namespace

static void test_exp_matches_std_over_its_range(void** /*state*/) {
  // Q16 in, Q16 out over [-12, 10.3] (e^10.3 = 29732 is near Q16's top): the error budget is the
  // kernel's relative error plus half an output step of rounding.
  Worst rel;
  Worst abs_err;
  for (int i = 0; i <= 223000; ++i) {
    const double x = -12.0 + i * 1e-4;
    const Q16 xf = Q16::from_double(x);
    const double exact = std::exp(xf.to_double());
    const double got = fx::exp(xf).to_double();
    abs_err.take(std::fabs(got - exact) - 0.5 * kStepQ16 - 1e-8 * exact, x);
    if (exact >= 0.01) rel.take(std::fabs(got - exact) / exact, x);
  }
  std::printf(
      "exp Q16: max relative error %.3g (x=%.4f) where e^x >= 0.01; "
      "excess over half a step %.3g\n",
      rel.error, rel.at, abs_err.error);
  assert_true(rel.error <= 1e-3);     // the required accuracy
  assert_true(abs_err.error <= 0.0);  // i.e. |error| <= half a step + 1e-8 relative
}

static void test_exp_of_negative_arguments_in_q30(void** /*state*/) {
  // The APF's Gaussian: e^-u for u in [0, 20] delivered in Q30 (tiny values stay resolved).
  Worst rel;
  for (int i = 0; i <= 200000; ++i) {
    const double x = -i * 1e-4;
    const Q16 xf = Q16::from_double(x);
    const double exact = std::exp(xf.to_double());
    const double got = fx::exp<Q30>(xf).to_double();
    if (exact >= 1e-6) rel.take((std::fabs(got - exact) - 0.5 * kStepQ30) / exact, x);
  }
  std::printf("exp Q16->Q30: max relative error beyond rounding %.3g (x=%.4f) for e^x >= 1e-6\n", rel.error,
              rel.at);
  assert_true(rel.error <= 1e-8);
}

static void test_exp_saturates_and_underflows(void** /*state*/) {
  assert_true(fx::exp(Q16::from_double(10.5)) == Q16::max());  // e^10.5 = 36316 > 32768
  assert_true(fx::exp(Q16::max()) == Q16::max());
  assert_true(fx::exp(Q16::from_double(-12.0)) == Q16::zero());  // e^-12 = 6e-6 < half a step
  assert_true(fx::exp(Q16::min()) == Q16::zero());
  assert_true(fx::exp<Q30>(Q16::from_double(1.0)) == Q30::max());  // e > 2: Q30 saturates
  assert_true(fx::exp(Q16::zero()) == Q16::one());
}

static void test_sqrt_matches_std_and_rounds(void** /*state*/) {
  Worst rel;
  Worst steps;
  for (int i = 1; i <= 400000; ++i) {
    const double x = std::pow(10.0, -4.0 + 8.5 * i / 400000.0);  // 1e-4 .. 3.2e4
    const Q16 xf = Q16::from_double(x);
    const double exact = std::sqrt(xf.to_double());
    const double got = fx::sqrt(xf).to_double();
    if (exact >= 0.1) rel.take(std::fabs(got - exact) / exact, x);  // below, rounding dominates
    steps.take(std::fabs(got - exact) / kStepQ16, x);
  }
  std::printf("sqrt Q16: max relative error %.3g (x=%.4g) where sqrt >= 0.1, max %.3f output steps\n",
              rel.error, rel.at, steps.error);
  assert_true(rel.error <= 1e-4);   // the required accuracy
  assert_true(steps.error <= 0.5);  // correctly rounded
  assert_true(fx::sqrt(Q16::zero()) == Q16::zero());
  assert_true(fx::sqrt(Q16::from_double(-4.0)) == Q16::zero());  // out of domain: defined 0
  HLAD_ASSERT_NEAR(fx::sqrt(Q16::max()).to_double(), std::sqrt(Q16::max().to_double()), kStepQ16);
  HLAD_ASSERT_NEAR(fx::sqrt(Q30::from_double(0.25)).to_double(), 0.5, kStepQ30);
}

static void test_hypot_has_no_overflow_of_the_squares(void** /*state*/) {
  HLAD_ASSERT_NEAR(fx::hypot(Q16::from_double(3.0), Q16::from_double(-4.0)).to_double(), 5.0, kStepQ16);
  // 300^2 overflows Q16, the 64-bit sum of squares does not.
  HLAD_ASSERT_NEAR(fx::hypot(Q16::from_double(300.0), Q16::from_double(400.0)).to_double(), 500.0, kStepQ16);
  assert_true(fx::hypot(Q16::max(), Q16::max()) == Q16::max());
}

static void test_atan_and_atan2_match_std(void** /*state*/) {
  Worst e1;
  for (int i = 0; i <= 200000; ++i) {
    const double x = -1000.0 + 2000.0 * std::pow(i / 200000.0, 3.0) * (i % 2 ? 1 : -1);
    const Q16 xf = Q16::from_double(x);
    e1.take(std::fabs(fx::atan(xf).to_double() - std::atan(xf.to_double())), x);
  }
  Worst e2;
  for (int i = 0; i < 720; ++i) {
    for (int j = 0; j < 40; ++j) {
      const double a = -M_PI + (i + 0.5) * (2.0 * M_PI / 720.0);
      const double r = 0.01 * std::pow(1.3, j);  // radii 0.01 .. 280
      const Q16 y = Q16::from_double(r * std::sin(a));
      const Q16 x = Q16::from_double(r * std::cos(a));
      e2.take(std::fabs(fx::atan2(y, x).to_double() - std::atan2(y.to_double(), x.to_double())), a);
    }
  }
  std::printf("atan: max abs error %.3g rad (x=%.4g); atan2: %.3g rad (angle %.4f)\n", e1.error, e1.at,
              e2.error, e2.at);
  assert_true(e1.error <= 2e-4 && e2.error <= 2e-4);                    // the required accuracy
  assert_true(e1.error <= 1e-7 && e2.error <= 1e-7);                    // what the kernel delivers
  assert_true(fx::atan2(Q16::zero(), Q16::zero()) == Radians::zero());  // defined
  HLAD_ASSERT_NEAR(fx::atan(Q16::max()).to_double(), M_PI / 2, 1e-4);
  HLAD_ASSERT_NEAR(fx::atan2(Q16::zero(), -Q16::one()).to_double(), M_PI, 1e-7);
  HLAD_ASSERT_NEAR(fx::atan2(-Q16::one(), Q16::zero()).to_double(), -M_PI / 2, 1e-7);
}

static void test_sin_cos_match_std_over_many_turns(void** /*state*/) {
  Worst es;
  Worst ec;
  for (int i = 0; i <= 400000; ++i) {
    const double a = -120.0 + 240.0 * i / 400000.0;
    const Radians af = Radians::from_double(a);
    const fx::SinCos sc = fx::sincos(af);
    es.take(std::fabs(sc.sin.to_double() - std::sin(af.to_double())), a);
    ec.take(std::fabs(sc.cos.to_double() - std::cos(af.to_double())), a);
  }
  std::printf("sin: max abs error %.3g (a=%.4f); cos: %.3g (a=%.4f)\n", es.error, es.at, ec.error, ec.at);
  assert_true(es.error <= 1e-8 && ec.error <= 1e-8);
  assert_true(fx::sin(Radians::zero()) == Q30::zero() && fx::cos(Radians::zero()) == Q30::one());
}

static void test_tan_matches_std_and_saturates_at_the_pole(void** /*state*/) {
  Worst rel;
  for (int i = 0; i <= 100000; ++i) {
    const double a = -1.5 + 3.0 * i / 100000.0;
    const Radians af = Radians::from_double(a);
    const double exact = std::tan(af.to_double());
    const double got = fx::tan(af).to_double();
    rel.take((std::fabs(got - exact) - 0.5 * kStepQ16) / std::fabs(exact), a);
  }
  std::printf("tan: max relative error beyond Q16 rounding %.3g (|x| <= 1.5, a=%.4f)\n", rel.error, rel.at);
  assert_true(rel.error <= 1e-6);
  // cos(pi/2) in Q30 is at most a few steps: the quotient saturates instead of trapping.
  assert_true(fx::tan(fx::kHalfPi) >= Q16::from_double(1e4));
}

static void test_acos_matches_std_and_clamps(void** /*state*/) {
  Worst e;
  for (int i = 0; i <= 200000; ++i) {
    const double u = -1.0 + 2.0 * i / 200000.0;
    const Q30 uf = Q30::from_double(u);
    e.take(std::fabs(fx::acos(uf).to_double() - std::acos(std::min(1.0, uf.to_double()))), u);
  }
  std::printf("acos: max abs error %.3g rad (u=%.6f)\n", e.error, e.at);
  assert_true(e.error <= 2e-4);
  HLAD_ASSERT_NEAR(fx::acos(Q30::max()).to_double(), 0.0, 1e-4);   // beyond 1: clamped
  HLAD_ASSERT_NEAR(fx::acos(Q30::min()).to_double(), M_PI, 1e-7);  // below -1: clamped
}

static void test_wrap_pi(void** /*state*/) {
  Worst e;
  for (int i = 0; i <= 100000; ++i) {
    const double a = -120.0 + 240.0 * i / 100000.0;
    const Radians af = Radians::from_double(a);
    const double got = fx::wrap_pi(af).to_double();
    const double exact = std::remainder(af.to_double(), 2.0 * M_PI);
    assert_true(got >= -M_PI - 1e-7 && got < M_PI + 1e-7);
    e.take(std::fabs(std::remainder(got - exact, 2.0 * M_PI)), a);
  }
  assert_true(e.error <= 1e-7);
  // The ends of the word test (|a| < pi returns a itself); kPi's raw is 0.35 of a step above pi,
  // so it wraps to 0.65 of a step above -pi, rounded: -(kPi - 1), and -kPi to kPi - 1.
  const int32_t pi = fx::kPi.raw();
  for (int32_t k = -3; k <= 3; ++k) {
    const int32_t inside = pi - 1 - (k < 0 ? -k : k);
    assert_true(fx::wrap_pi(Radians::from_raw(inside)).raw() == inside);
    assert_true(fx::wrap_pi(Radians::from_raw(-inside)).raw() == -inside);
  }
  assert_true(fx::wrap_pi(fx::kPi).raw() == -(pi - 1));
  assert_true(fx::wrap_pi(-fx::kPi).raw() == pi - 1);
  assert_true(fx::wrap_pi(Radians::from_raw(pi + 1)).raw() == -(pi - 2));
}

// atan2's t = num / den in 32-bit words against the 64-bit division it replaces (ties up): the
// edges of the long division (den a power of two, 2^32 - 1, num = den, num = 0, exact halves)
// and random operands of every width.
static void test_div_unit_q30_matches_the_64_bit_division(void** /*state*/) {
  const auto expect = [](uint32_t num, uint32_t den) {
    const uint64_t n = uint64_t{num} << 30;
    const uint64_t q = n / den, r = n % den;
    return q + (r >= den - r ? 1U : 0U);
  };
  long bad = 0;
  const auto check = [&](uint32_t num, uint32_t den) {
    const uint32_t got = fx::kernel::div_unit_q30(num, den);
    if (got != expect(num, den)) {
      if (bad++ < 5) print_error("div_unit_q30(%u, %u) = %u\n", num, den, got);
    }
  };
  const uint32_t edges[] = {1U,          2U,          3U,          7U,          0xFFFFU,
                            0x10000U,    0x10001U,    0x7FFFFFFFU, 0x80000000U, 0x80000001U,
                            0xFFFFFFFEU, 0xFFFFFFFFU, 0x00018000U, 12345678U};
  for (uint32_t den : edges) {
    for (uint32_t num : {0U, 1U, den / 3, den / 2, (den + 1) / 2, den - 1, den}) {
      check(num, den);
    }
  }
  for (uint32_t den = 1; den < 600; ++den) {
    for (uint32_t num = 0; num <= den; ++num) {
      check(num, den);
    }
  }
  std::mt19937_64 rng(18);
  for (int i = 0; i < 2000000; ++i) {
    const int bits = 1 + static_cast<int>(rng() % 32);
    const uint32_t den = static_cast<uint32_t>(rng() >> (64 - bits)) | 1U;
    const uint32_t num = static_cast<uint32_t>(rng() % (uint64_t{den} + 1));
    check(num, den);
    check(den - num, den);
  }
  assert_int_equal(bad, 0);
}

// The atan2 kernels' operand pairs: every pair of the int32 edges, then 2,000,000 random pairs of
// every width and sign, each also on the octants' edge (|y| = |x|, both signs) and on the octant
// reduction's edge (|y| = tan(pi/8) |x|).
template <typename Check>
static void for_atan2_operands(uint64_t seed, const Check& check) {
  const int32_t edges[] = {0,
                           1,
                           -1,
                           2,
                           -2,
                           3,
                           65536,
                           -65536,
                           INT32_MAX,
                           INT32_MIN,
                           INT32_MAX - 1,
                           INT32_MIN + 1,
                           1 << 30,
                           -(1 << 30),
                           12345678,
                           -12345678};
  for (int32_t y : edges) {
    for (int32_t x : edges) {
      check(y, x);
    }
  }
  std::mt19937_64 rng(seed);
  for (int i = 0; i < 2000000; ++i) {
    const int by = 1 + static_cast<int>(rng() % 32), bx = 1 + static_cast<int>(rng() % 32);
    const int32_t y = static_cast<int32_t>(static_cast<uint32_t>(rng() >> (64 - by)));
    const int32_t x = static_cast<int32_t>(static_cast<uint32_t>(rng() >> (64 - bx)));
    const int32_t sy = (rng() & 1U) != 0U ? y : static_cast<int32_t>(0U - static_cast<uint32_t>(y));
    const int32_t sx = (rng() & 1U) != 0U ? x : static_cast<int32_t>(0U - static_cast<uint32_t>(x));
    check(sy, sx);
    check(sy, sy);
    check(sy, static_cast<int32_t>(0U - static_cast<uint32_t>(sy)));
    const double t = std::tan(M_PI / 8) * static_cast<double>(sx);
    check(static_cast<int32_t>(t), sx);
    check(static_cast<int32_t>(t) + 1, sx);
  }
}

// The 32-bit atan2 against the 64-bit one on the same operands: the axes, the octant edges
// (|y| = |x|), the int32 ends and random operands of every width and sign.
static void test_atan2_32_matches_the_64_bit_atan2(void** /*state*/) {
  long bad = 0;
  const auto check = [&](int32_t y, int32_t x) {
    const int32_t got = fx::kernel::atan2_raw_q24_32(y, x);
    const int32_t want = fx::kernel::atan2_raw_q24(y, x);
    if (got != want) {
      if (bad++ < 5) print_error("atan2_raw_q24_32(%d, %d) = %d, 64-bit %d\n", y, x, got, want);
    }
  };
  for_atan2_operands(32, check);
  assert_int_equal(bad, 0);
}

// The octant-reduced atan2 against std::atan2 in double: the axes, the octant edges (|y| = |x|),
// the reduction's edge (|y| = tan(pi/8) |x|), the int32 ends and random operands of every width
// and sign. Its bound: the polynomial's 7.6e-9 plus half a Q24 step.
static void test_atan2_oct_matches_std(void** /*state*/) {
  double worst = 0.0;
  int32_t wy = 0, wx = 0;
  const auto check = [&](int32_t y, int32_t x) {
    const double got = fx::kernel::atan2_oct_q24(y, x) / 16777216.0;
    const double e = std::fabs(got - std::atan2(static_cast<double>(y), static_cast<double>(x)));
    if (e > worst) {
      worst = e;
      wy = y;
      wx = x;
    }
  };
  for_atan2_operands(33, check);
  std::printf("atan2_oct_q24: max abs error %.3g rad at (%d, %d)\n", worst, wy, wx);
  assert_true(worst <= 4e-8);
  assert_true(fx::kernel::atan2_oct_q24(0, 0) == 0);
  assert_true(fx::kernel::atan2_oct_q24(0, -1) == fx::kPi.raw());
  assert_true(fx::kernel::atan2_oct_q24(-1, 0) == -fx::kHalfPi.raw());
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_exp_matches_std_over_its_range),
      cmocka_unit_test(test_exp_of_negative_arguments_in_q30),
      cmocka_unit_test(test_exp_saturates_and_underflows),
      cmocka_unit_test(test_sqrt_matches_std_and_rounds),
      cmocka_unit_test(test_hypot_has_no_overflow_of_the_squares),
      cmocka_unit_test(test_atan_and_atan2_match_std),
      cmocka_unit_test(test_atan2_32_matches_the_64_bit_atan2),
      cmocka_unit_test(test_atan2_oct_matches_std),
      cmocka_unit_test(test_div_unit_q30_matches_the_64_bit_division),
      cmocka_unit_test(test_sin_cos_match_std_over_many_turns),
      cmocka_unit_test(test_tan_matches_std_and_saturates_at_the_pole),
      cmocka_unit_test(test_acos_matches_std_and_clamps),
      cmocka_unit_test(test_wrap_pi),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
