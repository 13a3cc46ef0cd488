// Deterministic noise for the tests' recorded input sequences: xorshift64 and Box-Muller, the same
// numbers on every host and run.
#pragma once

#include <cmath>
#include <cstdint>

namespace hlad::test {

struct Noise {
  uint64_t s = 0x9E3779B97F4A7C15ULL;
  double uniform() {  // [0, 1)
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return static_cast<double>(s >> 11) / 9007199254740992.0;
  }
  double in(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double gauss() {  // standard normal
    const double u1 = uniform() + 1e-12;
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
};

}  // namespace hlad::test
