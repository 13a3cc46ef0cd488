// Aggressiveness estimation: the firmware's fixed-point table lookup against the exact
// double Mamdani inference (tools/gen/fuzzy_mamdani.hpp, itself checked against fuzzylite in
// test_fuzzy_vs_fuzzylite), the override, out-of-range inputs, monotonicity, the low-pass
// estimator against its analytic step response, and the track bank.
#include <algorithm>
#include <cmath>
#include <vector>

#include "firmware/aggressiveness/aggressiveness.hpp"
#include "hlad/kappa_table.hpp"
#include "tests/cmocka_cxx.hpp"
#include "tools/gen/fuzzy_mamdani.hpp"

namespace agg = hlad::aggressiveness;
namespace fz = hlad::fuzzy;
using hlad::MetersPerSecond;
using hlad::Q16;
using hlad::RadiansPerSecond;

namespace {

constexpr int kDenseV = 400;  // the dense check grid, both ends included
constexpr int kDenseR = 240;
constexpr double kTableTol = 0.005;  // the table's accuracy target (firmware/aggressiveness/module.cmake)

double lookup(double v, double r) {
  return agg::kappa_lookup(MetersPerSecond::from_double(v), RadiansPerSecond::from_double(r)).to_double();
}
// The exact value at the inputs as the firmware sees them (after quantisation to Q16 / Q24).
double exact_q(double v, double r) {
  return fz::kappa_exact(MetersPerSecond::from_double(v).to_double(),
                         RadiansPerSecond::from_double(r).to_double());
}
double dense_v(int i) {
  return fz::kVMax * i / (kDenseV - 1);
}
double dense_r(int j) {
  return fz::kRMax * j / (kDenseR - 1);
}

// The firmware table on the dense grid, computed once (used by several tests).
const std::vector<double>& dense_table() {
  static std::vector<double> k;
  if (k.empty()) {
    k.resize(kDenseV * kDenseR);
    for (int i = 0; i < kDenseV; ++i)
      for (int j = 0; j < kDenseR; ++j)
        k[static_cast<size_t>(i * kDenseR + j)] = lookup(dense_v(i), dense_r(j));
  }
  return k;
}

}  // namespace

static void test_table_matches_exact_inference_within_0_005_on_dense_grid(void** /*state*/) {
  const auto& k = dense_table();
  double worst = 0.0, wv = 0.0, wr = 0.0, sum = 0.0;
  for (int i = 0; i < kDenseV; ++i) {
    for (int j = 0; j < kDenseR; ++j) {
      const double e = std::fabs(k[static_cast<size_t>(i * kDenseR + j)] - exact_q(dense_v(i), dense_r(j)));
      sum += e;
      if (e > worst) {
        worst = e;
        wv = dense_v(i);
        wr = dense_r(j);
      }
    }
  }
  std::printf("table vs exact on %d x %d: worst %.5f at v=%.3f |r|=%.4f, mean %.6f\n", kDenseV, kDenseR,
              worst, wv, wr, sum / (kDenseV * kDenseR));
  assert_true(worst <= kTableTol);
}

static void test_every_node_reads_the_exact_inference_in_q14(void** /*state*/) {
  // The stored form (blocks alike up to symmetries stored once, indices into their values) read
  // back node by node: each is the exact inference at the node rounded to Q14, so the lookup
  // interpolates the same values for every input as a plain table of them would. Outside the grid
  // the read is 0.
  namespace tbl = agg::table;
  int wrong = 0;
  for (int i = 0; i <= tbl::kVIntervals; ++i) {
    for (int j = 0; j <= tbl::kRIntervals; ++j) {
      const double k =
          fz::kappa_inference(tbl::kVMax * i / tbl::kVIntervals, tbl::kRMax * j / tbl::kRIntervals);
      wrong += tbl::node(i, j) == std::lround(k * (1 << tbl::kFracBits)) ? 0 : 1;
    }
  }
  std::printf("nodes read back: %d of %d differ from the exact inference in Q14; table %u B\n", wrong,
              (tbl::kVIntervals + 1) * (tbl::kRIntervals + 1), tbl::kFlashBytes);
  assert_int_equal(wrong, 0);
  // cell(), which the lookup reads, gives each cell's four corners as node() does.
  for (int i = 0; i < tbl::kVIntervals; ++i) {
    for (int j = 0; j < tbl::kRIntervals; ++j) {
      int16_t q[4];
      tbl::cell(i, j, q);
      wrong += q[0] == tbl::node(i, j) && q[1] == tbl::node(i + 1, j) && q[2] == tbl::node(i, j + 1) &&
                       q[3] == tbl::node(i + 1, j + 1)
                   ? 0
                   : 1;
    }
  }
  assert_int_equal(wrong, 0);
  for (int o : {-1, tbl::kVIntervals, 1000}) {
    int16_t q[4] = {1, 1, 1, 1};
    tbl::cell(o, 0, q);
    assert_true(q[0] == 0 && q[1] == 0 && q[2] == 0 && q[3] == 0);
  }
  for (int o : {-1, tbl::kVIntervals + 1, 1000}) {
    assert_int_equal(tbl::node(o, o), 0);
    assert_int_equal(tbl::node(o, 0), 0);
    assert_int_equal(tbl::node(0, o), 0);
  }
}

static void test_table_matches_exact_inference_at_cell_centres(void** /*state*/) {
  // Off the dense grid too: the midpoints between its points, where a coarse table is worst.
  double worst = 0.0;
  for (int i = 0; i < kDenseV - 1; i += 3) {
    for (int j = 0; j < kDenseR - 1; j += 3) {
      const double v = 0.5 * (dense_v(i) + dense_v(i + 1)), r = 0.5 * (dense_r(j) + dense_r(j + 1));
      worst = std::max(worst, std::fabs(lookup(v, r) - exact_q(v, r)));
    }
  }
  std::printf("table vs exact at cell centres: worst %.5f\n", worst);
  assert_true(worst <= kTableTol);
}

static void test_table_is_exact_on_the_rule_peaks(void** /*state*/) {
  // At v = 5a, |r| = 0.06b exactly one rule fires at strength 1: kappa = the centroid of its set,
  // C = 1/6, N = 1/2, A = 5/6 (worked out by hand from the triangles). Only Q14 rounding is left.
  const double centroid[3] = {1.0 / 6.0, 0.5, 5.0 / 6.0};
  for (int a = 0; a < 5; ++a) {
    for (int b = 0; b < 5; ++b) {
      const double v = 5.0 * a, r = 0.06 * b;
      if (v >= 20.0 || r >= 0.24) continue;  // the override (tested below)
      HLAD_ASSERT_NEAR(lookup(v, r), centroid[fz::kRules[a][b]], 1e-4);
    }
  }
}

static void test_override_gives_exactly_one_at_or_beyond_the_maxima(void** /*state*/) {
  assert_true(agg::kappa_lookup(agg::kVMax, RadiansPerSecond::zero()) == Q16::one());
  assert_true(agg::kappa_lookup(MetersPerSecond::from_double(5.0), agg::kRMax) == Q16::one());
  assert_true(agg::kappa_lookup(MetersPerSecond::from_double(5.0), -agg::kRMax) == Q16::one());
  assert_true(agg::kappa_lookup(MetersPerSecond::from_double(30.0), RadiansPerSecond::from_double(0.01)) ==
              Q16::one());
  assert_true(agg::kappa_lookup(MetersPerSecond::max(), RadiansPerSecond::min()) == Q16::one());
  assert_true(agg::kappa_lookup(MetersPerSecond::from_double(3.0), RadiansPerSecond::max()) == Q16::one());
  // One step below each maximum: no override, the interpolated value (the limit from below).
  const MetersPerSecond v_below = agg::kVMax - MetersPerSecond::epsilon();
  const double k_v = agg::kappa_lookup(v_below, RadiansPerSecond::zero()).to_double();
  HLAD_ASSERT_NEAR(k_v, fz::kappa_exact(v_below.to_double(), 0.0), kTableTol);
  assert_true(k_v < 0.9);  // VL/VS -> N: 0.5, so the jump to 1 is real, not interpolated away
  const RadiansPerSecond r_below = agg::kRMax - RadiansPerSecond::epsilon();
  assert_true(r_below.to_double() < 0.24);
  const double k_r = agg::kappa_lookup(MetersPerSecond::zero(), r_below).to_double();
  HLAD_ASSERT_NEAR(k_r, fz::kappa_exact(0.0, r_below.to_double()), kTableTol);
  assert_true(k_r < 0.9);
}

static void test_negative_speed_is_standstill_and_yaw_rate_enters_as_magnitude(void** /*state*/) {
  for (double r : {0.0, 0.03, 0.07, 0.15, 0.2399}) {
    const RadiansPerSecond rq = RadiansPerSecond::from_double(r);
    const Q16 at_zero = agg::kappa_lookup(MetersPerSecond::zero(), rq);
    assert_true(agg::kappa_lookup(MetersPerSecond::from_double(-3.0), rq) == at_zero);
    assert_true(agg::kappa_lookup(MetersPerSecond::min(), rq) == at_zero);
    for (double v : {0.0, 4.0, 12.5, 19.9}) {
      const MetersPerSecond vq = MetersPerSecond::from_double(v);
      assert_true(agg::kappa_lookup(vq, -rq) == agg::kappa_lookup(vq, rq));
    }
  }
}

static void test_kappa_stays_in_unit_interval_for_any_raw_input(void** /*state*/) {
  // A sweep of raw CAN-like values over the whole Q16 x Q24 range, including the extremes.
  for (int i = -40; i <= 40; ++i) {
    for (int j = -40; j <= 40; ++j) {
      const MetersPerSecond v = MetersPerSecond::from_raw(static_cast<int32_t>(int64_t{INT32_MAX} / 40 * i));
      const RadiansPerSecond r =
          RadiansPerSecond::from_raw(static_cast<int32_t>(int64_t{INT32_MAX} / 40 * j));
      const Q16 k = agg::kappa_lookup(v, r);
      assert_true(k >= Q16::zero() && k <= Q16::one());
    }
  }
}

static void test_map_is_not_strictly_monotone_but_bounded_and_monotone_on_average(void** /*state*/) {
  // The paper's Fig. 5 claim (kappa grows with v and |r|) does NOT hold pointwise with the
  // membership functions: e.g. at v = 0, kappa(|r| = 0.03) > kappa(|r| = 0.06), because between
  // the peaks the Z-shape and the triangles both fire C at partial strength and the clipped C set
  // has its centroid further right. Asserted here so a change of the definitions is noticed:
  assert_true(fz::kappa_exact(0.0, 0.03) > fz::kappa_exact(0.0, 0.06) + 0.02);
  // What is true: (1) on the 25 rule peaks kappa is non-decreasing along both axes (Table I is
  // monotone); (2) on the dense grid no value falls below the running maximum along v or |r| by
  // more than 0.05 (measured about 0.04); (3) the mean over one input is non-decreasing in the
  // other; (4) the override corner value 1 is the maximum.
  for (int a = 0; a < 5; ++a) {
    for (int b = 0; b < 5; ++b) {
      if (a + 1 < 5) assert_true(fz::kRules[a + 1][b] >= fz::kRules[a][b]);
      if (b + 1 < 5) assert_true(fz::kRules[a][b + 1] >= fz::kRules[a][b]);
    }
  }
  const auto& k = dense_table();
  const auto at = [&](int i, int j) { return k[static_cast<size_t>(i * kDenseR + j)]; };
  double regress_v = 0.0, regress_r = 0.0;
  for (int j = 0; j < kDenseR; ++j) {
    double run = 0.0;
    for (int i = 0; i < kDenseV; ++i) {
      run = std::max(run, at(i, j));
      regress_v = std::max(regress_v, run - at(i, j));
    }
  }
  for (int i = 0; i < kDenseV; ++i) {
    double run = 0.0;
    for (int j = 0; j < kDenseR; ++j) {
      run = std::max(run, at(i, j));
      regress_r = std::max(regress_r, run - at(i, j));
    }
  }
  std::printf("largest fall below the running maximum: along v %.4f, along |r| %.4f\n", regress_v, regress_r);
  assert_true(regress_v <= 0.05);
  assert_true(regress_r <= 0.05);
  assert_true(regress_v > 0.0 || regress_r > 0.0);  // the claim above: not strictly monotone
  double prev = -1.0;
  for (int i = 0; i < kDenseV; ++i) {
    double mean = 0.0;
    for (int j = 0; j < kDenseR; ++j) mean += at(i, j) / kDenseR;
    assert_true(mean >= prev - 1e-4);  // 1e-4: Q14 and interpolation rounding
    prev = mean;
  }
  prev = -1.0;
  for (int j = 0; j < kDenseR; ++j) {
    double mean = 0.0;
    for (int i = 0; i < kDenseV; ++i) mean += at(i, j) / kDenseV;
    assert_true(mean >= prev - 1e-4);
    prev = mean;
  }
  for (double x : k) assert_true(x <= 1.0);
}

// The filter's time constant of the default parameters: the first [model] section's tau_kappa.
const double kTau = hlad::params::kModels[0]->tau_kappa;

static void test_filter_gain_is_the_exact_discretisation(void** /*state*/) {
  // dt = 0.01 s (hlad.params): gain = 1 - exp(-dt/tau), by std::exp here.
  HLAD_ASSERT_NEAR(agg::kDefaultParams.gain.to_double(), 1.0 - std::exp(-0.01 / kTau), 2e-9);
  HLAD_ASSERT_NEAR(agg::kDefaultParams.tau_kappa.to_double(), kTau, 1e-4);
  // Any model's set: the same exact discretisation.
  const agg::Params b = agg::make_params(hlad::params::kHlmB, hlad::params::kControl);
  HLAD_ASSERT_NEAR(b.gain.to_double(), 1.0 - std::exp(-0.01 / hlad::params::kHlmB.tau_kappa), 2e-9);
}

static void test_filter_step_response_reaches_63_percent_at_tau(void** /*state*/) {
  agg::Estimator e;
  e.step_instant(Q16::zero());  // starts at 0
  double worst = 0.0;
  for (int n = 1; n <= 200; ++n) {
    const double y = e.step_instant(Q16::one()).to_double();
    const double analytic = 1.0 - std::exp(-n * 0.01 / kTau);  // continuous first-order lag at t = n dt
    worst = std::max(worst, std::fabs(y - analytic));
  }
  std::printf("step response, worst deviation from the analytic lag over 2 s: %.2g\n", worst);
  assert_true(worst <= 1e-5);
}

static void test_estimator_starts_at_first_kappa_and_filters_lookup(void** /*state*/) {
  agg::Estimator e;
  const MetersPerSecond v0 = MetersPerSecond::from_double(0.0);
  const RadiansPerSecond r0 = RadiansPerSecond::zero();
  const Q16 k0 = agg::kappa_lookup(v0, r0);
  assert_false(e.started());
  assert_true(e.step(v0, r0) == k0);  // no ramp from 0
  HLAD_ASSERT_NEAR(k0.to_double(), 1.0 / 6.0, 1e-4);
  // Step the input to the override (kappa 1): normalised response 1 - exp(-t/tau).
  const MetersPerSecond v1 = MetersPerSecond::from_double(25.0);
  double y = 0.0;
  for (int n = 0; n < 50; ++n) y = e.step(v1, r0).to_double();
  HLAD_ASSERT_NEAR((y - k0.to_double()) / (1.0 - k0.to_double()), 1.0 - std::exp(-0.5 / kTau), 1e-4);
  e.reset();
  assert_false(e.started());
  assert_true(e.kappa() == Q16::zero());
  assert_true(e.step(v1, r0) == Q16::one());
}

static void test_track_bank_new_track_starts_from_its_first_kappa(void** /*state*/) {
  agg::TrackBank bank;
  const MetersPerSecond v = MetersPerSecond::from_double(12.0);
  const RadiansPerSecond r = RadiansPerSecond::from_double(0.1);
  bank.begin_cycle();
  const Q16 k = bank.update(7, v, r);
  assert_true(bank.last_status() == agg::TrackStatus::kNew);
  assert_true(k == agg::kappa_lookup(v, r));
  bank.end_cycle();
  assert_true(bank.has(7));
  assert_true(bank.kappa(7) == k);
  assert_int_equal(bank.size(), 1);
  assert_false(bank.has(8));
  assert_true(bank.kappa(8) == Q16::zero());
}

static void test_track_bank_resets_a_lost_track(void** /*state*/) {
  agg::TrackBank bank;
  const MetersPerSecond fast = MetersPerSecond::from_double(25.0);  // kappa 1
  const MetersPerSecond slow = MetersPerSecond::from_double(0.0);   // kappa 1/6
  const RadiansPerSecond r = RadiansPerSecond::zero();
  for (int n = 0; n < 20; ++n) {
    bank.begin_cycle();
    bank.update(3, fast, r);
    bank.update(4, slow, r);
    bank.end_cycle();
  }
  // Track 3 is lost for one cycle while 4 goes on.
  bank.begin_cycle();
  const Q16 k4 = bank.update(4, fast, r);
  bank.end_cycle();
  assert_false(bank.has(3));
  assert_true(bank.has(4));
  assert_true(k4 > agg::kappa_lookup(slow, r) && k4 < Q16::one());  // 4 kept its filter state
  // Track 3 reappears slow: it starts from the slow kappa, not from its old filtered 1.
  bank.begin_cycle();
  const Q16 k3 = bank.update(3, slow, r);
  bank.update(4, fast, r);
  bank.end_cycle();
  assert_true(bank.last_status() == agg::TrackStatus::kOk);
  assert_true(k3 == agg::kappa_lookup(slow, r));
}

static void test_track_bank_full_returns_unfiltered_kappa_and_keeps_known_tracks(void** /*state*/) {
  agg::TrackBank bank;
  const RadiansPerSecond r = RadiansPerSecond::from_double(0.05);
  bank.begin_cycle();
  for (int id = 0; id < agg::kMaxTracks - 1; ++id) {
    bank.update(static_cast<uint8_t>(id), MetersPerSecond::from_double(5.0), r);
  }
  bank.update(agg::kEgoTrackId, MetersPerSecond::from_double(10.0), r);
  assert_int_equal(bank.size(), agg::kMaxTracks);
  const MetersPerSecond v_extra = MetersPerSecond::from_double(17.0);
  const Q16 k_extra = bank.update(200, v_extra, r);
  assert_true(bank.last_status() == agg::TrackStatus::kBankFull);
  assert_true(k_extra == agg::kappa_lookup(v_extra, r));
  assert_false(bank.has(200));
  assert_int_equal(static_cast<int>(bank.overflow_count()), 1);
  bank.end_cycle();
  assert_int_equal(bank.size(), agg::kMaxTracks);
  // Next cycle track 0 is gone: its slot is free at end_cycle, and 200 is admitted after it.
  bank.begin_cycle();
  for (int id = 1; id < agg::kMaxTracks - 1; ++id) {
    bank.update(static_cast<uint8_t>(id), MetersPerSecond::from_double(5.0), r);
  }
  bank.update(agg::kEgoTrackId, MetersPerSecond::from_double(10.0), r);
  bank.update(200, v_extra, r);
  assert_true(bank.last_status() == agg::TrackStatus::kBankFull);  // 0 is freed only at end_cycle
  bank.end_cycle();
  assert_false(bank.has(0));
  bank.begin_cycle();
  bank.update(200, v_extra, r);
  assert_true(bank.last_status() == agg::TrackStatus::kNew);
  bank.end_cycle();
  assert_true(bank.has(200));
  bank.reset();
  assert_int_equal(bank.size(), 0);
  assert_int_equal(static_cast<int>(bank.overflow_count()), 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_table_matches_exact_inference_within_0_005_on_dense_grid),
      cmocka_unit_test(test_every_node_reads_the_exact_inference_in_q14),
      cmocka_unit_test(test_table_matches_exact_inference_at_cell_centres),
      cmocka_unit_test(test_table_is_exact_on_the_rule_peaks),
      cmocka_unit_test(test_override_gives_exactly_one_at_or_beyond_the_maxima),
      cmocka_unit_test(test_negative_speed_is_standstill_and_yaw_rate_enters_as_magnitude),
      cmocka_unit_test(test_kappa_stays_in_unit_interval_for_any_raw_input),
      cmocka_unit_test(test_map_is_not_strictly_monotone_but_bounded_and_monotone_on_average),
      cmocka_unit_test(test_filter_gain_is_the_exact_discretisation),
      cmocka_unit_test(test_filter_step_response_reaches_63_percent_at_tau),
      cmocka_unit_test(test_estimator_starts_at_first_kappa_and_filters_lookup),
      cmocka_unit_test(test_track_bank_new_track_starts_from_its_first_kappa),
      cmocka_unit_test(test_track_bank_resets_a_lost_track),
      cmocka_unit_test(test_track_bank_full_returns_unfiltered_kappa_and_keeps_known_tracks),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
