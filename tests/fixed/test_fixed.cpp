// The Q-format type: construction, rounding, saturation, defined division by zero, conversions.
// Expected values are worked out by hand from the raw representation.
#include <random>

#include "firmware/fixed/fixed.hpp"
#include "firmware/fixed/mul_smlal.hpp"
#include "firmware/fixed/units.hpp"
#include "tests/cmocka_cxx.hpp"

using hlad::Fixed;
using hlad::Q16;
using hlad::Q24;
using hlad::Q30;
using Q8s = Fixed<int16_t, 8>;

static_assert(Q16::from_double(1.5).raw() == 98304, "constexpr construction");
static_assert(Q16::one().raw() == 65536, "one");

static void test_from_double_rounds_to_nearest_ties_away(void** /*state*/) {
  // 2^-16 = 1.52587890625e-5; half a step rounds away from zero.
  assert_int_equal(Q16::from_double(0.5 / 65536.0).raw(), 1);
  assert_int_equal(Q16::from_double(-0.5 / 65536.0).raw(), -1);
  assert_int_equal(Q16::from_double(0.49 / 65536.0).raw(), 0);
  assert_int_equal(Q16::from_double(-2.25).raw(), -147456);
}

static void test_from_double_saturates_and_maps_nan_to_zero(void** /*state*/) {
  assert_int_equal(Q16::from_double(1e9).raw(), INT32_MAX);
  assert_int_equal(Q16::from_double(-1e9).raw(), INT32_MIN);
  assert_int_equal(Q16::from_double(std::nan("")).raw(), 0);
  assert_int_equal(Q8s::from_double(200.0).raw(), INT16_MAX);
}

static void test_add_subtract_saturate(void** /*state*/) {
  const Q16 big = Q16::from_double(30000.0);
  assert_true(big + big == Q16::max());
  assert_true(-big - big == Q16::min());
  assert_true(-Q16::min() == Q16::max());  // negating the most negative value saturates
  assert_int_equal((Q16::from_double(1.25) - Q16::from_double(2.5)).raw(), -81920);
}

// saturate's one compare (the truncation gives v back) against the two-compare clamp it replaces:
// the range ends, their neighbours and random values of every width and sign.
static_assert(hlad::fixed_detail::saturate<int32_t>(int64_t{INT32_MAX} + 1) == INT32_MAX &&
                  hlad::fixed_detail::saturate<int32_t>(int64_t{INT32_MIN} - 1) == INT32_MIN &&
                  hlad::fixed_detail::saturate<int32_t>(INT64_MIN) == INT32_MIN &&
                  hlad::fixed_detail::saturate<int16_t>(int64_t{1} << 32) == INT16_MAX,
              "saturation at the ends");
template <typename Raw>
static long saturate_mismatches(std::mt19937_64& rng) {
  const auto clamp_form = [](int64_t v) {
    constexpr int64_t kMax = std::numeric_limits<Raw>::max(), kMin = std::numeric_limits<Raw>::min();
    return static_cast<Raw>(v > kMax ? kMax : (v < kMin ? kMin : v));
  };
  long bad = 0;
  const auto check = [&](int64_t v) {
    if (hlad::fixed_detail::saturate<Raw>(v) != clamp_form(v)) {
      if (bad++ < 5) print_error("saturate(%lld) differs\n", static_cast<long long>(v));
    }
  };
  constexpr int64_t kMax = std::numeric_limits<Raw>::max(), kMin = std::numeric_limits<Raw>::min();
  for (int64_t d = -2; d <= 2; ++d) {
    check(kMax + d);
    check(kMin + d);
    check(d);
  }
  check(INT64_MAX);
  check(INT64_MIN);
  check(INT64_MIN + 1);
  for (int i = 0; i < 1000000; ++i) {
    const int bits = 1 + static_cast<int>(rng() % 64);
    const int64_t v = static_cast<int64_t>(rng() >> (64 - bits));
    check(v);
    check(static_cast<int64_t>(0U - static_cast<uint64_t>(v)));
  }
  return bad;
}
static void test_saturate_matches_the_clamp(void** /*state*/) {
  std::mt19937_64 rng(64);
  assert_int_equal(saturate_mismatches<int32_t>(rng), 0);
  assert_int_equal(saturate_mismatches<int16_t>(rng), 0);
}

// +, - and the negation in one word against the wide result saturated: the ends and random
// operands of every width and sign.
template <typename F>
static long add_sub_mismatches(std::mt19937_64& rng) {
  using Raw = typename F::Raw;
  using WideRaw = typename hlad::fixed_detail::Wide<Raw>::type;
  long bad = 0;
  const auto check = [&](Raw a, Raw b) {
    const F x = F::from_raw(a), y = F::from_raw(b);
    const Raw sum = hlad::fixed_detail::saturate<Raw>(static_cast<int64_t>(WideRaw{a} + WideRaw{b}));
    const Raw diff = hlad::fixed_detail::saturate<Raw>(static_cast<int64_t>(WideRaw{a} - WideRaw{b}));
    const Raw neg = hlad::fixed_detail::saturate<Raw>(-static_cast<int64_t>(a));
    if ((x + y).raw() != sum || (x - y).raw() != diff || (-x).raw() != neg) {
      if (bad++ < 5) print_error("%d +- %d differs\n", static_cast<int>(a), static_cast<int>(b));
    }
  };
  constexpr Raw kMax = std::numeric_limits<Raw>::max(), kMin = std::numeric_limits<Raw>::min();
  const Raw edges[] = {kMin, static_cast<Raw>(kMin + 1), -1, 0, 1, static_cast<Raw>(kMax - 1), kMax};
  for (Raw a : edges) {
    for (Raw b : edges) {
      check(a, b);
    }
  }
  constexpr int kBits = static_cast<int>(sizeof(Raw) * 8);
  for (int i = 0; i < 1000000; ++i) {
    const int ba = 1 + static_cast<int>(rng() % kBits), bb = 1 + static_cast<int>(rng() % kBits);
    const Raw a = static_cast<Raw>(static_cast<int64_t>(rng() >> (64 - ba)) - (int64_t{1} << (ba - 1)));
    const Raw b = static_cast<Raw>(static_cast<int64_t>(rng() >> (64 - bb)) - (int64_t{1} << (bb - 1)));
    check(a, b);
  }
  return bad;
}
static void test_add_subtract_match_the_wide_sum(void** /*state*/) {
  std::mt19937_64 rng(32);
  assert_int_equal(add_sub_mismatches<Q16>(rng), 0);
  assert_int_equal(add_sub_mismatches<Q8s>(rng), 0);
}

// mul<>'s and fixed_cast's add-and-shift rounding against shift_round (the magnitude form) and the
// saturation, for shifts of 8 to 32 bits: the ends, ties of both signs and random operands.
template <typename Out, typename A, typename B>
static long mul_mismatches(std::mt19937_64& rng) {
  long bad = 0;
  const auto check = [&](int32_t a, int32_t b) {
    const A x = A::from_raw(static_cast<typename A::Raw>(a));
    const B y = B::from_raw(static_cast<typename B::Raw>(b));
    const int64_t p = static_cast<int64_t>(x.raw()) * y.raw();
    const Out want =
        Out::from_wide_raw(hlad::fixed_detail::shift_round(p, Out::kFracBits - A::kFracBits - B::kFracBits));
    if (hlad::mul<Out>(x, y) != want) {
      if (bad++ < 5) print_error("mul(%d, %d) differs\n", a, b);
    }
  };
  const int32_t edges[] = {INT32_MIN, INT32_MIN + 1, -(1 << 23), -(1 << 15),    -1,       0, 1,
                           1 << 7,    1 << 15,       1 << 23,    INT32_MAX - 1, INT32_MAX};
  for (int32_t a : edges) {
    for (int32_t b : edges) {
      check(a, b);
    }
  }
  for (int i = 0; i < 500000; ++i) {
    const int ba = 1 + static_cast<int>(rng() % 32), bb = 1 + static_cast<int>(rng() % 32);
    const int32_t a =
        static_cast<int32_t>(static_cast<int64_t>(rng() >> (64 - ba)) - (int64_t{1} << (ba - 1)));
    const int32_t b =
        static_cast<int32_t>(static_cast<int64_t>(rng() >> (64 - bb)) - (int64_t{1} << (bb - 1)));
    check(a, b);
  }
  return bad;
}
template <typename To, typename From>
static long cast_mismatches(std::mt19937_64& rng) {
  long bad = 0;
  const auto check = [&](int32_t a) {
    const From x = From::from_raw(static_cast<typename From::Raw>(a));
    const To want =
        To::from_wide_raw(hlad::fixed_detail::shift_round(x.raw(), To::kFracBits - From::kFracBits));
    if (hlad::fixed_cast<To>(x) != want) {
      if (bad++ < 5) print_error("fixed_cast(%d) differs\n", a);
    }
  };
  for (int32_t a : {INT32_MIN, INT32_MIN + 1, -(1 << 7), -(1 << 15), -1, 0, 1, 1 << 7, INT32_MAX}) {
    check(a);
  }
  for (int i = 0; i < 500000; ++i) {
    const int bits = 1 + static_cast<int>(rng() % 32);
    check(static_cast<int32_t>(static_cast<int64_t>(rng() >> (64 - bits)) - (int64_t{1} << (bits - 1))));
  }
  return bad;
}

static void test_multiply_matches_the_magnitude_rounding(void** /*state*/) {
  std::mt19937_64 rng(24);
  assert_int_equal((cast_mismatches<Q16, Q24>(rng)), 0);
  assert_int_equal((cast_mismatches<Q8s, Q16>(rng)), 0);
  assert_int_equal((cast_mismatches<Q16, Q30>(rng)), 0);
  assert_int_equal((mul_mismatches<Q16, Q24, Q16>(rng)), 0);
  assert_int_equal((mul_mismatches<Q16, Q16, Q16>(rng)), 0);
  assert_int_equal((mul_mismatches<Q24, Q24, Q24>(rng)), 0);
  assert_int_equal((mul_mismatches<Q16, Q24, Q24>(rng)), 0);
  assert_int_equal((mul_mismatches<Q8s, Q8s, Q8s>(rng)), 0);
}

static void test_multiply_rounds_and_saturates(void** /*state*/) {
  // 3 * 2^-16 times 0.5 = 1.5 steps: rounds away from zero to 2 steps.
  assert_int_equal((Q16::from_raw(3) * Q16::from_double(0.5)).raw(), 2);
  assert_int_equal((Q16::from_raw(-3) * Q16::from_double(0.5)).raw(), -2);
  assert_int_equal((Q16::from_double(1.5) * Q16::from_double(-2.0)).raw(), -196608);
  assert_true(Q16::from_double(300.0) * Q16::from_double(300.0) == Q16::max());
  assert_true(Q16::from_double(-300.0) * Q16::from_double(300.0) == Q16::min());
}

static void test_divide_rounds_and_defines_division_by_zero(void** /*state*/) {
  assert_int_equal((Q16::one() / Q16::from_int(3)).raw(), 21845);        // 65536/3 = 21845.33
  assert_int_equal((Q16::from_int(2) / Q16::from_int(3)).raw(), 43691);  // 43690.67
  assert_int_equal((-Q16::from_int(2) / Q16::from_int(3)).raw(), -43691);
  assert_true(Q16::one() / Q16::zero() == Q16::max());
  assert_true(-Q16::one() / Q16::zero() == Q16::min());
  assert_true(Q16::zero() / Q16::zero() == Q16::zero());
  assert_true(Q16::from_int(30000) / Q16::from_double(0.001) == Q16::max());
  assert_true(Q16::one().div_int(0) == Q16::max());
}

// The rounded quotient on both sides of the 32-bit fast path (UDIV) and at its ties.
static void test_divide_round_across_the_32_bit_boundary(void** /*state*/) {
  using hlad::fixed_detail::divide_round;
  assert_true(divide_round(7, 2) == 4);  // 3.5, ties away from zero
  assert_true(divide_round(-7, 2) == -4);
  assert_true(divide_round(7, -2) == -4);
  assert_true(divide_round(5, 3) == 2);  // 1.67
  assert_true(divide_round(4, 3) == 1);  // 1.33
  assert_true(divide_round(4294967295LL, 1) == 4294967295LL);
  assert_true(divide_round(4294967295LL, 4294967295LL) == 1);
  assert_true(divide_round(4294967295LL, 2) == 2147483648LL);    // 2147483647.5
  assert_true(divide_round(-4294967295LL, 2) == -2147483648LL);  // the same magnitude, negative
  assert_true(divide_round(4294967296LL, 2) == 2147483648LL);    // numerator past 32 bits
  assert_true(divide_round(4294967297LL, 2) == 2147483649LL);    // 2147483648.5
  assert_true(divide_round(2147483648LL, 4294967295LL) == 1);    // just above one half
  assert_true(divide_round(2147483647LL, 4294967295LL) == 0);    // just below one half
  assert_true(divide_round(3, 4294967296LL) == 0);               // denominator past 32 bits
  assert_true(divide_round(6442450944LL, 4294967296LL) == 2);    // 1.5 in the 64-bit path
}

static void test_format_conversion_rounds_and_saturates(void** /*state*/) {
  // Q24 -> Q16 drops 8 bits: raw 384 = 1.5 Q16 steps rounds to 2.
  assert_int_equal(hlad::fixed_cast<Q16>(Q24::from_raw(384)).raw(), 2);
  assert_int_equal(hlad::fixed_cast<Q16>(Q24::from_raw(-384)).raw(), -2);
  assert_int_equal(hlad::fixed_cast<Q24>(Q16::from_raw(3)).raw(), 768);
  assert_true(hlad::fixed_cast<Q30>(Q16::from_int(5)) == Q30::max());  // Q30 holds +-2 only
  assert_true(hlad::fixed_cast<Q8s>(Q16::from_double(-1000.0)) == Q8s::min());
}

static void test_mixed_format_multiply_and_divide(void** /*state*/) {
  const Q16 speed = Q16::from_double(12.0);
  const Q24 dt = Q24::from_double(0.01);
  // 12 * 0.01 = 0.12 m: one rounding from the exact product.
  HLAD_ASSERT_NEAR(hlad::mul<Q16>(speed, dt).to_double(), 0.12, 1.0 / 65536.0);
  const Q16 b_r = Q16::from_double(1.6);
  const Q16 wheelbase = Q16::from_double(2.8);
  HLAD_ASSERT_NEAR(hlad::div<Q24>(b_r, wheelbase).to_double(), b_r.to_double() / wheelbase.to_double(),
                   0.5 / 16777216.0);
  assert_true(hlad::div<Q30>(Q16::one(), Q16::zero()) == Q30::max());
  assert_true(hlad::div<Q16>(Q24::from_double(-1.0), Q24::zero()) == Q16::min());
}

static void test_comparisons_and_helpers(void** /*state*/) {
  const Q16 a = Q16::from_double(-1.5);
  const Q16 b = Q16::from_double(2.0);
  assert_true(a < b && b > a && a <= a && a >= a && a != b);
  assert_true(hlad::abs(a) == Q16::from_double(1.5));
  assert_true(hlad::min(a, b) == a && hlad::max(a, b) == b);
  assert_true(hlad::clamp(Q16::from_int(5), a, b) == b);
  assert_int_equal(Q16::from_double(-1.5).floor_int(), -2);
}

// mul_smlal against mul<> (rounding through the magnitude) for the format pairs of its callers, on
// the word edges, the ties and 3,000,000 random operands, wherever mul<> does not saturate; and
// hand-worked ties.
template <typename Out, typename A, typename B>
static int smlal_mismatches(std::mt19937_64* rng, int random_pairs, int* compared) {
  constexpr int kShift = A::kFracBits + B::kFracBits - Out::kFracBits;
  const int32_t half = int32_t{1} << (kShift - 1);
  const int32_t edges[] = {0,
                           1,
                           -1,
                           2,
                           -2,
                           3,
                           -3,
                           half,
                           -half,
                           half - 1,
                           1 - half,
                           half + 1,
                           -half - 1,
                           INT32_MAX,
                           INT32_MIN,
                           INT32_MAX - 1,
                           INT32_MIN + 1,
                           1 << 30,
                           -(1 << 30),
                           1 << 24,
                           -(1 << 24),
                           12345678,
                           -12345678};
  int bad = 0;
  const auto check = [&bad, compared](int32_t x, int32_t y) {
    const Out want = hlad::mul<Out>(A::from_raw(x), B::from_raw(y));
    if (want == Out::max() || want == Out::min()) {
      return;  // saturated (or at the very edge): outside mul_smlal's domain
    }
    ++*compared;
    if (hlad::fx::mul_smlal<kShift>(x, y) != want.raw()) {
      ++bad;
    }
  };
  for (const int32_t x : edges) {
    for (const int32_t y : edges) {
      check(x, y);
    }
  }
  for (int i = 0; i < random_pairs; ++i) {
    const uint64_t r = (*rng)();
    // Operands cut to random widths: small products, ties and full words alike.
    const int wx = 1 + static_cast<int>((r >> 58) & 31U);
    const int wy = 1 + static_cast<int>((r >> 53) & 31U);
    const int32_t x = static_cast<int32_t>(static_cast<uint32_t>(r)) >> (32 - wx);
    const int32_t y = static_cast<int32_t>(static_cast<uint32_t>(r >> 21)) >> (32 - wy);
    check(x, y);
  }
  return bad;
}

static void test_mul_smlal_equals_mul(void** /*state*/) {
  std::mt19937_64 rng(20261218);
  int compared = 0;
  assert_int_equal((smlal_mismatches<Q16, Q16, Q24>(&rng, 1000000, &compared)), 0);  // v x cos, v x along
  assert_int_equal((smlal_mismatches<Q24, Q30, Q24>(&rng, 1000000, &compared)), 0);  // sin x tan(beta)
  assert_int_equal((smlal_mismatches<Q24, Q16, Q24>(&rng, 1000000, &compared)), 0);  // v x tan(beta)
  assert_true(compared > 2000000);  // most pairs are inside the domain
  // 3 * 2^-16 times 0.5 = 1.5 steps: away from zero, either sign; 0 times a negative is 0.
  assert_int_equal(hlad::fx::mul_smlal<24>(3, 1 << 23), 2);
  assert_int_equal(hlad::fx::mul_smlal<24>(-3, 1 << 23), -2);
  assert_int_equal(hlad::fx::mul_smlal<24>(0, -5), 0);
  // 5 * (0.5 - 2^-24) = 2.5 - 5 * 2^-24 steps rounds to 2, either sign.
  assert_int_equal(hlad::fx::mul_smlal<24>(5, (1 << 23) - 1), 2);
  assert_int_equal(hlad::fx::mul_smlal<24>(-5, (1 << 23) - 1), -2);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_from_double_rounds_to_nearest_ties_away),
      cmocka_unit_test(test_from_double_saturates_and_maps_nan_to_zero),
      cmocka_unit_test(test_add_subtract_saturate),
      cmocka_unit_test(test_saturate_matches_the_clamp),
      cmocka_unit_test(test_add_subtract_match_the_wide_sum),
      cmocka_unit_test(test_multiply_rounds_and_saturates),
      cmocka_unit_test(test_multiply_matches_the_magnitude_rounding),
      cmocka_unit_test(test_divide_rounds_and_defines_division_by_zero),
      cmocka_unit_test(test_divide_round_across_the_32_bit_boundary),
      cmocka_unit_test(test_format_conversion_rounds_and_saturates),
      cmocka_unit_test(test_mixed_format_multiply_and_divide),
      cmocka_unit_test(test_comparisons_and_helpers),
      cmocka_unit_test(test_mul_smlal_equals_mul),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
