// The compile-time math that folds the parameter file: exp and ln against the C library in
// double, pow2 and round_nonneg on hand-worked values, and that all of it is constexpr.
#include <cmath>

#include "firmware/fixed/compile_time.hpp"
#include "tests/cmocka_cxx.hpp"

namespace ct = hlad::ct;

static_assert(ct::pow2(10) == 1024.0 && ct::pow2(-3) == 0.125 && ct::pow2(0) == 1.0, "pow2 is exact");
static_assert(ct::round_nonneg(2.5) == 3 && ct::round_nonneg(2.4999) == 2 && ct::round_nonneg(0.0) == 0,
              "a half rounds up");
static_assert(ct::exp(0.0) == 1.0 && ct::ln(1.0) == 0.0, "exp and ln fold at compile time");

static void test_exp_matches_the_c_library(void** /*state*/) {
  double worst_unit = 0.0;
  double worst_wide = 0.0;
  for (int i = -40000; i <= 40000; ++i) {
    const double x = i * 1e-3;
    const double rel = std::fabs(ct::exp(x) - std::exp(x)) / std::exp(x);
    if (std::fabs(x) <= 1.0) {
      worst_unit = std::fmax(worst_unit, rel);
    } else {
      worst_wide = std::fmax(worst_wide, rel);
    }
  }
  std::printf("ct::exp vs std::exp: worst relative error %.2e (|x| <= 1), %.2e (|x| <= 40)\n", worst_unit,
              worst_wide);
  assert_true(worst_unit < 2e-14);
  assert_true(worst_wide < 1e-12);
}

static void test_ln_matches_the_c_library(void** /*state*/) {
  double worst = 0.0;
  for (int i = -12000; i <= 12000; ++i) {
    const double x = std::pow(10.0, i * 1e-3);
    worst = std::fmax(worst, std::fabs(ct::ln(x) - std::log(x)));
  }
  std::printf("ct::ln vs std::log: worst absolute error %.2e on [1e-12, 1e12]\n", worst);
  assert_true(worst < 1e-14);
  assert_true(ct::ln(0.0) == -1e300 && ct::ln(-2.0) == -1e300);  // the defined answer outside the domain
}

static void test_pow2_and_round_nonneg(void** /*state*/) {
  assert_true(ct::pow2(-16) * 65536.0 == 1.0);
  assert_true(ct::pow2(62) == 4611686018427387904.0);
  assert_int_equal(ct::round_nonneg(99.5), 100);
  assert_int_equal(ct::round_nonneg(0.01 / 0.01), 1);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_exp_matches_the_c_library),
      cmocka_unit_test(test_ln_matches_the_c_library),
      cmocka_unit_test(test_pow2_and_round_nonneg),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
