// isqrt64_words (the supervisor's square roots in 32-bit words): the nearest root by its
// definition in 128-bit integers, (2r - 1)^2 <= 4v < (2r + 1)^2 (the oracle), and the same word
// as kernel::isqrt64, which fx::sqrt returns, over every v below 2^22, the squares and their
// neighbours and 3,000,000 random words of every magnitude. It prints the count.
#include <cstdio>
#include <random>

#include "firmware/fixed/fixmath.hpp"
#include "firmware/fixed/isqrt_words.hpp"
#include "tests/cmocka_cxx.hpp"

namespace k = hlad::fx::kernel;

namespace {

bool nearest_root(uint64_t v, uint32_t r) {
  const unsigned __int128 four_v = static_cast<unsigned __int128>(v) * 4U;
  const unsigned __int128 lo = r == 0U ? 0U : static_cast<unsigned __int128>(2ULL * r - 1U) * (2ULL * r - 1U);
  const unsigned __int128 hi = static_cast<unsigned __int128>(2ULL * r + 1U) * (2ULL * r + 1U);
  // isqrt64 caps the root at 2^32 - 1 (v above (2^32 - 1/2)^2 would round to 2^32).
  return four_v >= lo && (four_v < hi || r == 0xFFFFFFFFU);
}

void test_isqrt64_words_is_the_nearest_root(void**) {
  long checked = 0, wrong = 0, differs = 0;
  const auto check = [&](uint64_t v) {
    const uint32_t r = k::isqrt64_words(v);
    ++checked;
    wrong += nearest_root(v, r) ? 0 : 1;
    differs += r == k::isqrt64(v) ? 0 : 1;
  };
  for (uint64_t v = 0; v < (uint64_t{1} << 22); ++v) {
    check(v);
  }
  std::mt19937_64 rng(20261218);
  for (int i = 0; i < 3000000; ++i) {
    check(rng() >> (rng() % 64));
    const uint64_t s = rng() >> (32 + rng() % 32);
    for (const uint64_t v : {s * s, s * s - 1, s * s + 1, s * s + s - 1, s * s + s, s * s + s + 1}) {
      check(v);
    }
  }
  const uint64_t m = 0xFFFFFFFFULL;
  for (const uint64_t v : {~uint64_t{0}, ~uint64_t{0} - 1, uint64_t{1} << 63, (uint64_t{1} << 63) - 1, m * m,
                           m * m - 1, m * m + m, m * m + m + 1}) {
    check(v);
  }
  std::printf("isqrt64_words: %ld words, %ld not the nearest root, %ld unlike isqrt64\n", checked, wrong,
              differs);
  assert_int_equal(wrong, 0);
  assert_int_equal(differs, 0);
}

}  // namespace

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_isqrt64_words_is_the_nearest_root),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
