// The exact host inference (tools/gen/fuzzy_mamdani.hpp, the source of the firmware table)
// against fuzzylite 6, an independent Mamdani implementation, built here through its own API from
// the membership functions of docs/model.md "Aggressiveness" and the paper's Table I (rules as fuzzylite rule
// text, not from our arrays). Host only: fuzzylite is LGPL and uses exceptions and the heap. fuzzylite before
// CMocka: cmocka.h defines a _fail macro that breaks fl/Operation.h.
#include <fl/Headers.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "tests/cmocka_cxx.hpp"
#include "tests/reference/kappa_fuzzylite_reference.hpp"
#include "tools/gen/fuzzy_mamdani.hpp"

namespace fz = hlad::fuzzy;
using hlad::reference::FuzzyliteKappa;

namespace {

// Both centroids are the midpoint rule, so at the same resolution they agree to rounding, except
// that fuzzylite by default ignores rule activations below its machine epsilon (1e-6) and compares
// with that tolerance: at generic points that changes kappa by up to about 1e-7 (measured 8e-8).
constexpr int kResolution = 2000;
constexpr double kSameResolutionTol = 1e-6;
// With fuzzylite's epsilon set to 1e-15 its comparisons are exact: then agreement to rounding.
constexpr double kExactEpsilonTol = 1e-9;
// Ours at the table's resolution (4000) against fuzzylite at 2000: the quadrature error of the
// piecewise-linear output, measured below 1e-6 at 1000 points; tolerance with a margin.
constexpr double kCrossResolutionTol = 1e-5;

}  // namespace

static void test_fuzzylite_engine_is_ready(void** /*state*/) {
  FuzzyliteKappa fl_kappa(kResolution);
  std::string status;
  const bool ready = fl_kappa.engine.isReady(&status);
  if (!ready) std::printf("fuzzylite: %s\n", status.c_str());
  assert_true(ready);
  assert_int_equal(static_cast<int>(fl_kappa.engine.getRuleBlock(0)->numberOfRules()), 25);
}

static void test_inference_matches_fuzzylite_on_a_grid_through_every_breakpoint(void** /*state*/) {
  // 81 x 49: v in steps of 0.25 m/s and |r| in steps of 0.005 rad/s, both through every
  // membership breakpoint (multiples of 5 and 0.06), plus the points midway between.
  FuzzyliteKappa fl_kappa(kResolution);
  double worst_same = 0.0, worst_cross = 0.0;
  int n = 0;
  for (int i = 0; i <= 160; ++i) {
    for (int j = 0; j <= 96; ++j) {
      const double v = 20.0 * i / 160.0, r = 0.24 * j / 96.0;
      const double ref = fl_kappa(v, r);
      assert_false(std::isnan(ref));
      worst_same = std::max(worst_same, std::fabs(fz::kappa_inference(v, r, kResolution) - ref));
      worst_cross = std::max(worst_cross, std::fabs(fz::kappa_inference(v, r) - ref));
      ++n;
    }
  }
  std::printf("ours vs fuzzylite on %d points: same resolution %d: %.3g; ours at %d: %.3g\n", n, kResolution,
              worst_same, fz::kExactResolution, worst_cross);
  assert_true(worst_same <= kSameResolutionTol);
  assert_true(worst_cross <= kCrossResolutionTol);
}

static void test_inference_matches_fuzzylite_at_irregular_points(void** /*state*/) {
  FuzzyliteKappa fl_kappa(kResolution);
  double worst = 0.0;
  unsigned seed = 12345U;  // a fixed LCG: reproducible points off any grid
  for (int k = 0; k < 2000; ++k) {
    seed = seed * 1664525U + 1013904223U;
    const double v = 20.0 * (seed >> 8) / 16777216.0;
    seed = seed * 1664525U + 1013904223U;
    const double r = 0.24 * (seed >> 8) / 16777216.0;
    worst = std::max(worst, std::fabs(fz::kappa_inference(v, r, kResolution) - fl_kappa(v, r)));
  }
  std::printf("ours vs fuzzylite at 2000 random points: %.3g\n", worst);
  assert_true(worst <= kSameResolutionTol);
}

static void test_inference_matches_fuzzylite_with_exact_comparisons(void** /*state*/) {
  const double eps = fl::fuzzylite::macheps();
  fl::fuzzylite::setMachEps(1e-15);
  FuzzyliteKappa fl_kappa(kResolution);
  double worst = 0.0;
  unsigned seed = 777U;
  for (int k = 0; k < 2000; ++k) {
    seed = seed * 1664525U + 1013904223U;
    const double v = 20.0 * (seed >> 8) / 16777216.0;
    seed = seed * 1664525U + 1013904223U;
    const double r = 0.24 * (seed >> 8) / 16777216.0;
    worst = std::max(worst, std::fabs(fz::kappa_inference(v, r, kResolution) - fl_kappa(v, r)));
  }
  fl::fuzzylite::setMachEps(eps);
  std::printf("ours vs fuzzylite (epsilon 1e-15) at 2000 random points: %.3g\n", worst);
  assert_true(worst <= kExactEpsilonTol);
}

static void test_membership_functions_match_fuzzylite_terms(void** /*state*/) {
  fl::ZShape z("z", 0.0, 5.0);
  fl::Triangle t("t", 5.0, 10.0, 15.0);
  fl::Triangle c("c", 0.0, 0.0, 0.5);
  for (int k = -10; k <= 260; ++k) {
    const double x = 0.1 * k;
    HLAD_ASSERT_NEAR(fz::kVVerySmall(x), z.membership(x), 1e-12);
    HLAD_ASSERT_NEAR(fz::kVTriangles[1](x), t.membership(x), 1e-12);
    HLAD_ASSERT_NEAR(fz::kOutputSets[0](x / 25.0), c.membership(x / 25.0), 1e-12);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_fuzzylite_engine_is_ready),
      cmocka_unit_test(test_membership_functions_match_fuzzylite_terms),
      cmocka_unit_test(test_inference_matches_fuzzylite_on_a_grid_through_every_breakpoint),
      cmocka_unit_test(test_inference_matches_fuzzylite_at_irregular_points),
      cmocka_unit_test(test_inference_matches_fuzzylite_with_exact_comparisons),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
