// The aggressiveness fuzzy system (paper Sec. III-B, Table I; docs/model.md, "Aggressiveness") as an exact
// double-precision Mamdani inference. HOST ONLY (doubles, std): the table generator
// (hlad-kappagen), the tests and the benchmarks use it; the firmware only reads the table that
// hlad-kappagen builds from it.
//
// Inputs: speed v (m/s) and the absolute yaw rate |r| (rad/s); output kappa in [0, 1].
// AND = min, implication = min, aggregation = max, defuzzification = centroid (midpoint rule on
// `resolution` points over the output universe, as fuzzylite's Centroid computes it).
// Override (the paper's words): v >= 20 or |r| >= 0.24 gives kappa = 1.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

namespace hlad::fuzzy {

// Universe maxima: the inputs are clamped to [0, max]; at or beyond max the override holds.
inline constexpr double kVMax = 20.0;  // m/s
inline constexpr double kRMax = 0.24;  // rad/s

// The centroid is computed on at least this many points.
inline constexpr int kMinResolution = 1000;
// Resolution used to build the firmware table and as the tests' "exact" value: the midpoint
// rule's error on this piecewise-linear output is below 1e-6 at 1000 points (measured against
// 100000 points by `hlad-kappagen --search`), so 4000 leaves a wide margin at a trivial cost.
inline constexpr int kExactResolution = 4000;

// fuzzylite's Triangle(a, b, c): 0 outside [a, c], 1 at b, linear between (a == b or b == c
// give a right-angled edge, as for the output sets C and A).
struct Triangle {
  double a, b, c;
  double operator()(double x) const {
    if (x < a || x > c) return 0.0;
    if (x == b) return 1.0;
    if (x < b) return (x - a) / (b - a);
    return (c - x) / (c - b);
  }
};

// fuzzylite's ZShape(start, end): 1 at or below start, 0 at or above end, the quadratic spline
// 1 - 2((x-s)/(e-s))^2 up to the midpoint and 2((x-e)/(e-s))^2 after it.
struct ZShape {
  double start, end;
  double operator()(double x) const {
    if (x <= start) return 1.0;
    if (x <= 0.5 * (start + end)) {
      const double t = (x - start) / (end - start);
      return 1.0 - 2.0 * t * t;
    }
    if (x < end) {
      const double t = (x - end) / (end - start);
      return 2.0 * t * t;
    }
    return 0.0;
  }
};

// Input terms VS S M L VL ([choice]: the paper's Fig. 4 is not in the text).
inline constexpr int kInputTerms = 5;
inline constexpr ZShape kVVerySmall{0.0, 5.0};
inline constexpr std::array<Triangle, kInputTerms - 1> kVTriangles{
    {{0.0, 5.0, 10.0}, {5.0, 10.0, 15.0}, {10.0, 15.0, 20.0}, {15.0, 20.0, 25.0}}};
inline constexpr ZShape kRVerySmall{0.0, 0.06};
inline constexpr std::array<Triangle, kInputTerms - 1> kRTriangles{
    {{0.0, 0.06, 0.12}, {0.06, 0.12, 0.18}, {0.12, 0.18, 0.24}, {0.18, 0.24, 0.30}}};

// Output terms on [0, 1]: conservative, normal, aggressive.
enum Output : int { kC = 0, kN = 1, kA = 2 };
inline constexpr int kOutputTerms = 3;
inline constexpr std::array<Triangle, kOutputTerms> kOutputSets{
    {{0.0, 0.0, 0.5}, {0.25, 0.5, 0.75}, {0.5, 1.0, 1.0}}};
inline constexpr double kOutMin = 0.0;
inline constexpr double kOutMax = 1.0;

// Table I: kRules[velocity term][yaw-rate term] (rows VS..VL of v, columns VS..VL of |r|).
inline constexpr int kRules[kInputTerms][kInputTerms] = {
    {kC, kC, kC, kN, kN}, {kC, kC, kN, kN, kA}, {kC, kN, kN, kA, kA},
    {kN, kN, kA, kA, kA}, {kN, kA, kA, kA, kA},
};

inline std::array<double, kInputTerms> fuzzify_v(double v) {
  return {kVVerySmall(v), kVTriangles[0](v), kVTriangles[1](v), kVTriangles[2](v), kVTriangles[3](v)};
}
inline std::array<double, kInputTerms> fuzzify_r(double r) {
  return {kRVerySmall(r), kRTriangles[0](r), kRTriangles[1](r), kRTriangles[2](r), kRTriangles[3](r)};
}

// Rule evaluation: the activation (clip level) of each output term, AND = min, aggregation = max.
inline std::array<double, kOutputTerms> activations(double v, double r_abs) {
  const auto mv = fuzzify_v(v);
  const auto mr = fuzzify_r(r_abs);
  std::array<double, kOutputTerms> w{0.0, 0.0, 0.0};
  for (int i = 0; i < kInputTerms; ++i) {
    for (int j = 0; j < kInputTerms; ++j) {
      const double firing = std::min(mv[static_cast<size_t>(i)], mr[static_cast<size_t>(j)]);
      double& slot = w[static_cast<size_t>(kRules[i][j])];
      slot = std::max(slot, firing);
    }
  }
  return w;
}

// Implication min, aggregation max, centroid by the midpoint rule on `resolution` points.
inline double centroid(const std::array<double, kOutputTerms>& w, int resolution) {
  const double dx = (kOutMax - kOutMin) / resolution;
  double area = 0.0;
  double moment = 0.0;
  for (int k = 0; k < resolution; ++k) {
    const double y = kOutMin + (k + 0.5) * dx;
    double mu = 0.0;
    for (int t = 0; t < kOutputTerms; ++t) {
      mu = std::max(mu, std::min(w[static_cast<size_t>(t)], kOutputSets[static_cast<size_t>(t)](y)));
    }
    area += mu;
    moment += mu * y;
  }
  return area > 0.0 ? moment / area : 0.5 * (kOutMin + kOutMax);  // no rule fires: never on [0,max]
}

// The inference alone (no override), inputs clamped to the universe: the table's node values,
// including the nodes on the maxima, which are the limits from below of the map.
inline double kappa_inference(double v, double r_abs, int resolution = kExactResolution) {
  const double vc = std::clamp(v, 0.0, kVMax);
  const double rc = std::clamp(r_abs, 0.0, kRMax);
  return centroid(activations(vc, rc), resolution);
}

// The instantaneous aggressiveness as the firmware defines it: |r| as input, a negative speed
// treated as 0 (standstill), and the override kappa = 1 at v >= 20 or |r| >= 0.24.
inline double kappa_exact(double v, double r, int resolution = kExactResolution) {
  const double r_abs = std::fabs(r);
  if (v >= kVMax || r_abs >= kRMax) return 1.0;
  return kappa_inference(std::max(v, 0.0), r_abs, resolution);
}

}  // namespace hlad::fuzzy
