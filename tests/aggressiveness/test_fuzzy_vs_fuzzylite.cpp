// The exact host inference (tools/gen/fuzzy_mamdani.hpp, the source of the firmware table)
// against fuzzylite 6, an independent Mamdani implementation, built here through its own API from
// the SPEC 2 numbers and the paper's Table I (rules as fuzzylite rule text, not from our arrays).
// Host only: fuzzylite is LGPL and uses exceptions and the heap.
#include <fl/Headers.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "tests/cmocka_cxx.hpp"
#include "tools/gen/fuzzy_mamdani.hpp"

namespace fz = hlad::fuzzy;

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

struct FuzzyliteKappa {
  fl::Engine engine;
  fl::InputVariable* v = nullptr;
  fl::InputVariable* r = nullptr;
  fl::OutputVariable* kappa = nullptr;

  explicit FuzzyliteKappa(int resolution) {
    v = new fl::InputVariable("v", 0.0, 20.0);
    v->addTerm(new fl::ZShape("VS", 0.0, 5.0));
    v->addTerm(new fl::Triangle("S", 0.0, 5.0, 10.0));
    v->addTerm(new fl::Triangle("M", 5.0, 10.0, 15.0));
    v->addTerm(new fl::Triangle("L", 10.0, 15.0, 20.0));
    v->addTerm(new fl::Triangle("VL", 15.0, 20.0, 25.0));
    engine.addInputVariable(v);
    r = new fl::InputVariable("r", 0.0, 0.24);
    r->addTerm(new fl::ZShape("VS", 0.0, 0.06));
    r->addTerm(new fl::Triangle("S", 0.0, 0.06, 0.12));
    r->addTerm(new fl::Triangle("M", 0.06, 0.12, 0.18));
    r->addTerm(new fl::Triangle("L", 0.12, 0.18, 0.24));
    r->addTerm(new fl::Triangle("VL", 0.18, 0.24, 0.30));
    engine.addInputVariable(r);
    kappa = new fl::OutputVariable("kappa", 0.0, 1.0);
    kappa->addTerm(new fl::Triangle("C", 0.0, 0.0, 0.5));
    kappa->addTerm(new fl::Triangle("N", 0.25, 0.5, 0.75));
    kappa->addTerm(new fl::Triangle("A", 0.5, 1.0, 1.0));
    kappa->setAggregation(new fl::Maximum);
    kappa->setDefuzzifier(new fl::Centroid(resolution));
    kappa->setDefaultValue(fl::nan);
    engine.addOutputVariable(kappa);
    auto* rules = new fl::RuleBlock("table_I");
    rules->setConjunction(new fl::Minimum);
    rules->setDisjunction(new fl::Maximum);
    rules->setImplication(new fl::Minimum);
    rules->setActivation(new fl::General);
    // Paper Table I, row = velocity, column = yaw rate VS S M L VL.
    const char* table[5][6] = {{"VS", "C", "C", "C", "N", "N"},
                               {"S", "C", "C", "N", "N", "A"},
                               {"M", "C", "N", "N", "A", "A"},
                               {"L", "N", "N", "A", "A", "A"},
                               {"VL", "N", "A", "A", "A", "A"}};
    const char* r_terms[5] = {"VS", "S", "M", "L", "VL"};
    for (auto& row : table) {
      for (int j = 0; j < 5; ++j) {
        rules->addRule(fl::Rule::parse(std::string("if v is ") + row[0] + " and r is " + r_terms[j] +
                                           " then kappa is " + row[j + 1],
                                       &engine));
      }
    }
    engine.addRuleBlock(rules);
  }

  double operator()(double vv, double rr) {
    v->setValue(vv);
    r->setValue(rr);
    engine.process();
    return kappa->getValue();
  }
};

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
