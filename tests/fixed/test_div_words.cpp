// The 32-bit-word quotients of firmware/fixed/div_words.hpp against divide_round (the Fixed
// arithmetic's 64-bit rounded division, ties away from zero) over their whole domains' edges, the
// ties and 3,000,000 random operands each. It prints the counts.
#include <cstdio>
#include <random>

#include "firmware/fixed/div_words.hpp"
#include "firmware/fixed/fixed.hpp"
#include "tests/cmocka_cxx.hpp"

namespace k = hlad::fx::kernel;
using hlad::fixed_detail::divide_round;

namespace {

template <int S>
long unit_differs(long* checked) {
  long differs = 0;
  const auto check = [&](uint32_t num, uint32_t den) {
    if (den == 0U || num > den) {
      return;
    }
    ++*checked;
    const int64_t want = divide_round(static_cast<int64_t>(num) << S, static_cast<int64_t>(den));
    differs += static_cast<int64_t>(k::div_unit_words<S>(num, den)) == want ? 0 : 1;
  };
  std::mt19937_64 rng(20261218 + S);
  for (int i = 0; i < 3000000; ++i) {
    const uint32_t den = static_cast<uint32_t>(rng() >> (32 + rng() % 32)) | 1U;
    const uint32_t num = static_cast<uint32_t>(rng() % (uint64_t{den} + 1));
    check(num, den);
    check(den, den);
    check(den - 1U, den);
    check(num >> (rng() % 32), den);
  }
  for (uint32_t den = 1; den < 300; ++den) {
    for (uint32_t num = 0; num <= den; ++num) {
      check(num, den);
    }
  }
  for (const uint32_t den : {0xFFFFFFFFU, 0x80000000U, 0x7FFFFFFFU, 1U << 30, (1U << 30) - 1U, 0x3B7D0000U}) {
    for (const uint32_t num : {0U, 1U, den / 2U, den / 2U + 1U, den - 1U, den}) {
      check(num, den);
    }
  }
  return differs;
}

void test_div_unit_words_is_divide_round(void**) {
  long checked = 0;
  const long d24 = unit_differs<24>(&checked);
  const long d30 = unit_differs<30>(&checked);
  const long d16 = unit_differs<16>(&checked);
  std::printf("div_unit_words: %ld quotients, %ld / %ld / %ld unlike divide_round (S = 24, 30, 16)\n",
              checked, d24, d30, d16);
  assert_int_equal(d24, 0);
  assert_int_equal(d30, 0);
  assert_int_equal(d16, 0);
}

void test_div_shift16_words_is_divide_round(void**) {
  long checked = 0, differs = 0;
  const auto check = [&](uint32_t num, uint32_t den) {
    if (num >= (1U << 30) || den < (1U << 15) || den >= (1U << 24)) {
      return;
    }
    ++checked;
    const int64_t want = divide_round(static_cast<int64_t>(num) << 16, static_cast<int64_t>(den));
    differs += static_cast<int64_t>(k::div_shift16_words(num, den)) == want ? 0 : 1;
  };
  std::mt19937_64 rng(20261219);
  for (int i = 0; i < 3000000; ++i) {
    const uint32_t den = (1U << 15) + static_cast<uint32_t>(rng() % ((1U << 24) - (1U << 15)));
    const uint32_t num = static_cast<uint32_t>(rng() >> (34 + rng() % 30));
    check(num, den);
    check((1U << 30) - 1U - num, den);
    // A tie: num 2^16 = (2q + 1) den / 2 for even den.
    const uint32_t even = den & ~1U;
    const uint64_t tie = (2 * (rng() % 1024) + 1) * (uint64_t{even} / 2);
    if ((tie & 0xFFFFU) == 0U) {
      check(static_cast<uint32_t>(tie >> 16), even);
    }
  }
  for (const uint32_t den : {1U << 15, (1U << 15) + 1U, (1U << 24) - 1U, 92275U, 65536U * 3U / 2U}) {
    for (const uint32_t num : {0U, 1U, den / 2U, den - 1U, den, (1U << 30) - 1U, (1U << 29) + 12345U}) {
      check(num, den);
    }
  }
  std::printf("div_shift16_words: %ld quotients, %ld unlike divide_round\n", checked, differs);
  assert_int_equal(differs, 0);
}

}  // namespace

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_div_unit_words_is_divide_round),
      cmocka_unit_test(test_div_shift16_words_is_divide_round),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
