// The wide-integer helpers: the 96-bit mul_shift against a 128-bit product, Dot's sums against a
// 128-bit sum, the half-up product shift, the saturating sum and the clamp on hand-worked values;
// the rounding shift of fixed.hpp against a 128-bit oracle at its edges (the add-and-shift path and
// the one near INT64_MAX).
#include <cstdint>
#include <random>

#include "firmware/fixed/fixed.hpp"
#include "firmware/fixed/wide.hpp"
#include "tests/cmocka_cxx.hpp"

using hlad::wide::add_sat;
using hlad::wide::clamp;
using hlad::wide::mul_round_up;

static void test_mul_shift_matches_a_128_bit_product(void** /*state*/) {
  const int64_t as[] = {0,
                        1,
                        -1,
                        3,
                        -3,
                        INT64_MAX,
                        INT64_MIN,
                        INT64_MIN + 1,
                        0x123456789ABCDEFLL,
                        -0x7EDCBA9876543210LL,
                        int64_t{1} << 40,
                        -(int64_t{1} << 50) + 7};
  const int32_t bs[] = {0, 1, -1, 2, INT32_MAX, INT32_MIN, 0x40000000, -123456789, 1126999418};
  const int ss[] = {0, 1, 16, 31, 32, 33, 48, 55, 62, 63, 64, 80, 94, 95};
  for (int64_t a : as) {
    for (int32_t b : bs) {
      for (int s : ss) {
        const __int128 p = static_cast<__int128>(a) * b;
        const unsigned __int128 mag =
            p < 0 ? static_cast<unsigned __int128>(-p) : static_cast<unsigned __int128>(p);
        unsigned __int128 r = s == 0 ? mag : ((mag >> s) + ((mag >> (s - 1)) & 1U));
        __int128 expect = p < 0 ? -static_cast<__int128>(r) : static_cast<__int128>(r);
        if (expect > INT64_MAX) expect = INT64_MAX;
        if (expect < INT64_MIN) expect = INT64_MIN;
        const int64_t got = hlad::wide::mul_shift(a, b, s);
        if (got != static_cast<int64_t>(expect)) {
          print_error("mul_shift(%lld, %d, %d) = %lld, expected %lld\n", static_cast<long long>(a), b, s,
                      static_cast<long long>(got), static_cast<long long>(expect));
          fail();
        }
      }
    }
  }
}
// round(v / 2^s), ties away from zero, in 128-bit arithmetic.
static int64_t shift_oracle(int64_t v, int s) {
  if (s <= 0) return v;
  if (s > 63) return 0;
  const __int128 w = v;
  const unsigned __int128 mag =
      w < 0 ? static_cast<unsigned __int128>(-w) : static_cast<unsigned __int128>(w);
  const unsigned __int128 r = (mag >> s) + ((mag >> (s - 1)) & 1U);
  return static_cast<int64_t>(w < 0 ? -static_cast<__int128>(r) : static_cast<__int128>(r));
}

static void test_shift_right_round_matches_a_128_bit_oracle(void** /*state*/) {
  std::mt19937_64 rng(20261218);
  int checked = 0;
  for (int s = -1; s <= 64; ++s) {
    const int64_t half = s >= 1 && s <= 63 ? int64_t{1} << (s - 1) : 0;
    const int64_t triple = s <= 62 ? 3 * half : half + half / 2;  // 1.5 steps, no overflow
    // The edges: ties of either sign, INT64_MIN/MAX, and around INT64_MAX - half (s = 63: 3 * half
    // would overflow, 1.5 half instead).
    const int64_t edges[] = {0,
                             1,
                             -1,
                             half,
                             -half,
                             half - 1,
                             -half + 1,
                             triple,
                             -triple,
                             INT64_MAX,
                             INT64_MIN,
                             INT64_MIN + 1,
                             INT64_MAX - half,
                             half > 0 ? INT64_MAX - half + 1 : INT64_MAX,
                             INT64_MAX - 1};
    for (int64_t v : edges) {
      assert_true(hlad::fixed_detail::shift_right_round(v, s) == shift_oracle(v, s));
      ++checked;
    }
    for (int i = 0; i < 20000; ++i) {
      const int64_t v = static_cast<int64_t>(rng()) >> (i % 64);
      if (hlad::fixed_detail::shift_right_round(v, s) != shift_oracle(v, s)) {
        print_error("shift_right_round(%lld, %d)\n", static_cast<long long>(v), s);
        fail();
      }
      ++checked;
    }
  }
  assert_true(checked > 1000000);
}

static void test_mul_round_up_rounds_half_towards_plus_infinity(void** /*state*/) {
  assert_int_equal(mul_round_up(7, 3, 2), 5);    // 21/4 = 5.25
  assert_int_equal(mul_round_up(-7, 3, 2), -5);  // -21/4 = -5.25
  assert_int_equal(mul_round_up(1, 2, 2), 1);    // 2/4 = 0.5: up
  assert_int_equal(mul_round_up(-1, 2, 2), 0);   // -2/4 = -0.5: up, towards +infinity
  assert_int_equal(mul_round_up(3, 2, 2), 2);    // 6/4 = 1.5: up
  // Q16 * Q16 -> Q16: 1.5 * -2.25 = -3.375 exactly.
  assert_int_equal(mul_round_up(98304, -147456, 16), -221184);
}

static void test_add_sat_saturates_at_both_ends(void** /*state*/) {
  assert_true(add_sat(INT64_MAX, 1) == INT64_MAX);
  assert_true(add_sat(INT64_MIN, -1) == INT64_MIN);
  assert_true(add_sat(INT64_MAX - 5, 5) == INT64_MAX);
  assert_true(add_sat(INT64_MAX, INT64_MIN) == -1);
  assert_int_equal(add_sat(5, -7), -2);
}

static void test_clamp_keeps_values_inside(void** /*state*/) {
  assert_int_equal(clamp(-3, -2, 4), -2);
  assert_int_equal(clamp(9, -2, 4), 4);
  assert_int_equal(clamp(1, -2, 4), 1);
}

// The 32 x 32 -> 64 form against the same 128-bit oracle wherever its precondition holds
// (s in [1, 32], |a b / 2^s| < 2^62): random operands of every width, and exact ties of both signs.
static void test_mul_shift_le32_matches_a_128_bit_product(void** /*state*/) {
  std::mt19937_64 rng(62);
  long checked = 0, ties = 0, bad = 0;
  for (int i = 0; i < 3000000; ++i) {
    const int s = 1 + static_cast<int>(rng() % 32);
    int64_t a = static_cast<int64_t>(rng()) >> (rng() % 64);
    int32_t b = static_cast<int32_t>(static_cast<int64_t>(rng()) >> (32 + rng() % 32));
    if (i % 3 == 0) {  // a tie: a = k 2^s + 2^(s-1), b = +-1 or a power of two
      a = ((a >> s) * (int64_t{1} << s)) + (int64_t{1} << (s - 1));
      b = (i % 2 == 0 ? 1 : -1);
    }
    const __int128 p = static_cast<__int128>(a) * b;
    const unsigned __int128 mag =
        p < 0 ? static_cast<unsigned __int128>(-p) : static_cast<unsigned __int128>(p);
    const unsigned __int128 r = (mag >> s) + ((mag >> (s - 1)) & 1U);
    if (r >= (static_cast<unsigned __int128>(1) << 62)) {
      continue;
    }
    ++checked;
    ties += (mag & ((static_cast<unsigned __int128>(1) << s) - 1U)) ==
            (static_cast<unsigned __int128>(1) << (s - 1));
    const int64_t expect = p < 0 ? -static_cast<int64_t>(r) : static_cast<int64_t>(r);
    const int64_t got = hlad::wide::mul_shift_le32(a, b, s);
    if (got != expect && bad++ < 5) {
      print_error("mul_shift_le32(%lld, %d, %d) = %lld, expected %lld\n", static_cast<long long>(a), b, s,
                  static_cast<long long>(got), static_cast<long long>(expect));
    }
  }
  assert_true(checked > 2000000 && ties > 500000);
  assert_int_equal(bad, 0);
}

// Dot<24>: sums of one to four W48 x Q24 terms against a 128-bit sum rounded once, over the whole
// precondition (|w| < 2^62, |s| < 2^30, |sum / 2^24| < 2^62): random operands of every width, the
// range ends, and exact ties of both signs.
static void test_dot_matches_a_128_bit_sum(void** /*state*/) {
  std::mt19937_64 rng(24);
  constexpr int64_t kWMax = (int64_t{1} << 62) - 1;
  constexpr int32_t kSMax = (1 << 30) - 1;
  long checked = 0, ties = 0, bad = 0;
  for (int i = 0; i < 2000000; ++i) {
    const int n = 1 + static_cast<int>(rng() % 4);
    hlad::wide::Dot<24> d;
    __int128 sum = 0;
    for (int k = 0; k < n; ++k) {
      int64_t w = static_cast<int64_t>(rng()) >> (2 + rng() % 62);
      int32_t s = static_cast<int32_t>(static_cast<int64_t>(rng()) >> (34 + rng() % 30));
      if (i % 7 == 0) {  // the range ends: the largest weight, or the largest stimulus
        w = (rng() & 1U) != 0 ? kWMax : -kWMax;
        s = static_cast<int32_t>(static_cast<int64_t>(rng()) >> 40);
      } else if (i % 11 == 0) {
        s = (rng() & 1U) != 0 ? kSMax : -kSMax;
      }
      if (i % 5 == 0 && k == 0) {  // a tie: one term of 2^23 (mod 2^24) times +-1
        w = ((w >> 24) * (int64_t{1} << 24)) + (int64_t{1} << 23);
        s = (rng() & 1U) != 0 ? 1 : -1;
      }
      d.add(w, s);
      sum += static_cast<__int128>(w) * s;
    }
    const unsigned __int128 mag =
        sum < 0 ? static_cast<unsigned __int128>(-sum) : static_cast<unsigned __int128>(sum);
    const unsigned __int128 r = (mag >> 24) + ((mag >> 23) & 1U);
    if (r >= (static_cast<unsigned __int128>(1) << 62)) {
      continue;
    }
    ++checked;
    ties += (mag & 0xFFFFFFU) == 0x800000U;
    const int64_t expect = sum < 0 ? -static_cast<int64_t>(r) : static_cast<int64_t>(r);
    const int64_t got = d.result();
    if (got != expect && bad++ < 5) {
      print_error("Dot<24> of %d terms = %lld, expected %lld\n", n, static_cast<long long>(got),
                  static_cast<long long>(expect));
    }
  }
  assert_true(checked > 1000000 && ties > 50000);
  assert_int_equal(bad, 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_mul_shift_matches_a_128_bit_product),
      cmocka_unit_test(test_mul_shift_le32_matches_a_128_bit_product),
      cmocka_unit_test(test_dot_matches_a_128_bit_sum),
      cmocka_unit_test(test_shift_right_round_matches_a_128_bit_oracle),
      cmocka_unit_test(test_mul_round_up_rounds_half_towards_plus_infinity),
      cmocka_unit_test(test_add_sat_saturates_at_both_ends),
      cmocka_unit_test(test_clamp_keeps_values_inside),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
