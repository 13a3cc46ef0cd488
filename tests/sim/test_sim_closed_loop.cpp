// Closed-loop runs of the paper's scenarios with the firmware ECU cycle (embedded default):
// determinism, no collision in any case, and the paper's qualitative findings as asserted facts
// (Sec. V): in the constant-speed set HLM-B changes lanes earlier (TTL), faster (LCT) and drives
// faster (v_x avg) than HLM-A; in the interaction set's tightest case (3) the host yields to the
// assertive Competitor-1 and Competitor-2 more often than to the cautious Competitor-3.
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "host_sim/experiments/tables.hpp"
#include "host_sim/loop/simulation.hpp"
#include "tests/cmocka_cxx.hpp"

using namespace hlad::sim;

namespace {

std::vector<CaseResult> g_all;  // every case, run once for the whole group

const CaseResult& find(ScenarioSet s, int c, int comp, const char* model) {
  for (const auto& r : g_all) {
    if (r.id.set == s && r.id.case_no == c && r.id.competitor == comp && r.id.model == model) return r;
  }
  fail_msg("case not run");
  return g_all.front();
}

int setup_all(void** /*state*/) {
  g_all = run_cases(all_cases(), 2, make_embedded_link, "", false);
#if HLAD_SIM_FINDINGS
  std::printf("%s\n%s", format_table_iii(g_all).c_str(), format_table_v(g_all).c_str());
#endif
  return 0;
}

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

[[maybe_unused]] void test_scenario_run_is_deterministic_two_runs_identical_files(void** /*state*/) {
  const std::string base = std::string(HLAD_TEST_TMP) + "/determinism";
  ScenarioId id{ScenarioSet::kInteraction, 3, 1, "HLM-A"};
  for (int k = 0; k < 2; ++k) {
    RunOptions opt;
    opt.id = id;
    opt.out_dir = base + "/run" + std::to_string(k);
    auto link = make_embedded_link();
    RunResult r = run_scenario(opt, *link);
    assert_true(r.error.empty());
    std::string err;
    assert_true(write_run_files(opt, r, &err));
  }
  // The same case run on the table's 2 threads gives the same metrics as the sequential runs.
  {
    RunOptions opt;
    opt.id = id;
    auto link = make_embedded_link();
    const RunResult r = run_scenario(opt, *link);
    const CaseResult& t = find(id.set, id.case_no, id.competitor, id.model.c_str());
    assert_string_equal(metrics_json(id, r.metrics, r.facts).c_str(),
                        metrics_json(id, t.metrics, t.facts).c_str());
  }
  for (const char* f : {"trajectory.csv", "metrics.json", "can.log"}) {
    const std::string a = slurp(base + "/run0/" + f), b = slurp(base + "/run1/" + f);
    assert_true(a.size() > 100);
    if (a != b) fail_msg("%s differs between two identical runs", f);
    std::printf("determinism: %s identical (%zu bytes)\n", f, a.size());
  }
}

[[maybe_unused]] void test_every_case_runs_with_a_clean_e2e_stream_and_no_missed_cycle(void** /*state*/) {
  assert_int_equal(g_all.size(), 36);
  for (const auto& r : g_all) {
    if (!r.error.empty()) fail_msg("%s: %s", run_name(r.id).c_str(), r.error.c_str());
    // The actuator side saw a clean E2E stream from the ECU, every cycle.
    assert_int_equal(r.facts.e2e_checksum_errors + r.facts.e2e_counter_errors, 0);
    assert_int_equal(r.facts.command_timeouts + r.facts.missed_cycles, 0);
  }
}

[[maybe_unused]] void test_no_collision_in_any_case(void** /*state*/) {
  int collisions = 0;
  for (const auto& r : g_all) {
    std::printf("%-22s min_gap_m %.3f\n", run_name(r.id).c_str(), r.metrics.min_gap_m);
    if (!(r.metrics.min_gap_m > 0.0)) {
      std::printf("COLLISION %s: min_gap_m = %.3f\n", run_name(r.id).c_str(), r.metrics.min_gap_m);
      ++collisions;
    }
  }
  assert_int_equal(collisions, 0);
}

[[maybe_unused]] void test_hlm_b_changes_lanes_earlier_faster_and_drives_faster_than_hlm_a(void** /*state*/) {
  int ttl_ok = 0, lct_ok = 0, vx_ok = 0;
  for (int c = 1; c <= 9; ++c) {
    const Metrics& a = find(ScenarioSet::kConstantSpeed, c, 0, "HLM-A").metrics;
    const Metrics& b = find(ScenarioSet::kConstantSpeed, c, 0, "HLM-B").metrics;
    const bool ttl = b.ttl_s && (!a.ttl_s || *b.ttl_s < *a.ttl_s);
    const bool lct = b.lct_s && (!a.lct_s || *b.lct_s < *a.lct_s);
    const bool vx = b.vx_avg_mps > a.vx_avg_mps;
    ttl_ok += ttl, lct_ok += lct, vx_ok += vx;
    std::printf(
        "case %d: TTL A %s B %s | LCT A %s B %s | vx avg A %.2f B %.2f %s\n", c,
        a.ttl_s ? std::to_string(*a.ttl_s).c_str() : "--", b.ttl_s ? std::to_string(*b.ttl_s).c_str() : "--",
        a.lct_s ? std::to_string(*a.lct_s).c_str() : "--", b.lct_s ? std::to_string(*b.lct_s).c_str() : "--",
        a.vx_avg_mps, b.vx_avg_mps, ttl && lct && vx ? "" : "<- finding does not hold");
  }
  std::printf("HLM-B < HLM-A: TTL in %d/9 cases, LCT in %d/9, vx avg larger in %d/9\n", ttl_ok, lct_ok,
              vx_ok);
  assert_int_equal(ttl_ok, 9);
  assert_int_equal(lct_ok, 9);
  assert_int_equal(vx_ok, 9);
}

[[maybe_unused]] void test_host_yields_to_assertive_competitors_more_often_in_case_3(void** /*state*/) {
  int yields[4] = {0, 0, 0, 0};
  for (int comp = 1; comp <= 3; ++comp) {
    for (const char* m : {"HLM-A", "HLM-B"}) {
      const Metrics& x = find(ScenarioSet::kInteraction, 3, comp, m).metrics;
      yields[comp] += x.yielded;
      std::printf("case 3, Competitor-%d vs %s: %s (TTL %s)\n", comp, m, x.yielded ? "yields" : "goes first",
                  x.ttl_s ? std::to_string(*x.ttl_s).c_str() : "--");
    }
  }
  std::printf("yields in case 3 (of 2 models): C1 %d, C2 %d, C3 %d\n", yields[1], yields[2], yields[3]);
  // The finding asserted here: the host yields to the assertive competitors (Competitors 1 and 2 together,
  // 4 runs) more often than to the cautious one (Competitor 3, 2 runs): compare the rates.
  assert_true((yields[1] + yields[2]) * 2 > yields[3] * 4);
  // Competitor-1, the most assertive, is yielded to at least as often as the cautious one. The
  // paper's stricter pattern (HLM-A yields to both 1 and 2) is a calibration target (docs/results.md).
  assert_true(yields[1] > yields[3]);
}

}  // namespace

// Two executables from this file: test_sim_closed_loop (determinism, clean runs) and
// test_sim_findings (HLAD_SIM_FINDINGS: no collision, the paper's findings).
int main() {
  const struct CMUnitTest tests[] = {
#if HLAD_SIM_FINDINGS
    cmocka_unit_test(test_no_collision_in_any_case),
    cmocka_unit_test(test_hlm_b_changes_lanes_earlier_faster_and_drives_faster_than_hlm_a),
    cmocka_unit_test(test_host_yields_to_assertive_competitors_more_often_in_case_3),
#else
    cmocka_unit_test(test_scenario_run_is_deterministic_two_runs_identical_files),
    cmocka_unit_test(test_every_case_runs_with_a_clean_e2e_stream_and_no_missed_cycle),
#endif
  };
  return cmocka_run_group_tests(tests, setup_all, nullptr);
}
