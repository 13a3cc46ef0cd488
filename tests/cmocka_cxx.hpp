// CMocka from C++: its header needs these C headers first, and its macros (fail(), ...) clash with
// the iostreams, so the stream headers are included before it (later includes are then no-ops).
#pragma once
#include <fstream>
#include <iostream>
#include <sstream>
// clang-format off
#include <cstdarg>
#include <cstddef>
#include <csetjmp>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}
// clang-format on
#include <cmath>
#include <cstdio>

// assert_true with a message on failure: prints both values and the tolerance.
#define HLAD_ASSERT_NEAR(actual, expected, tol)                                                  \
  do {                                                                                           \
    const double hlad_a_ = (actual), hlad_e_ = (expected), hlad_t_ = (tol);                      \
    if (!(std::fabs(hlad_a_ - hlad_e_) <= hlad_t_)) {                                            \
      print_error("%s = %.9g, expected %.9g within %.3g\n", #actual, hlad_a_, hlad_e_, hlad_t_); \
      fail();                                                                                    \
    }                                                                                            \
  } while (0)
