// The BELCM study (host_sim/experiments/belcm_study): the runs' own invariants, and the shipped
// parameters reproduce the checked-in study, docs/belcm.md, byte for byte (`make belcm-study`
// refreshes it after a deliberate change of the steering's parameters or rule).
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "host_sim/experiments/belcm_study.hpp"
#include "host_sim/loop/run_files.hpp"
#include "tests/cmocka_cxx.hpp"

using namespace hlad::sim;

namespace {

std::vector<StudyRow> g_rows;

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int setup(void**) {
  BelcmStudyOptions o;
  o.threads = 2;
  g_rows = run_belcm_study(o);
  return g_rows.empty() ? -1 : 0;
}

}  // namespace

// Frozen: the weights never move; no disturbance: nothing to learn, on is off; every run of
// the shipped rule keeps its weights off their bounds and its lane changes within 0.3 m.
static void test_study_runs_keep_their_invariants(void**) {
  int frozen = 0, nominal = 0;
  for (const StudyRow& r : g_rows) {
    if (r.variant == Variant::kFrozen) {
      ++frozen;
      for (double x : r.xi_end) assert_true(x == 1.0);
      assert_true(r.projected == 0.0 && r.trim_limited == 0.0);
    }
    if (r.disturbance == "none" && r.manoeuvre == Manoeuvre::kKeep) {
      ++nominal;
      assert_true(r.steady == 0.0 && r.peak == 0.0);
    }
    if (r.variant == Variant::kLearning) {
      assert_true(r.projected == 0.0);
      if (r.manoeuvre == Manoeuvre::kChange) assert_true(r.overshoot <= 0.3);
    }
  }
  assert_true(frozen > 0 && nominal > 0);
}

static void test_shipped_parameters_reproduce_docs_belcm_md(void**) {
  const std::string want = belcm_study_markdown(g_rows);
  const std::string have = slurp(HLAD_BELCM_MD);
  if (want != have) {
    make_dirs(HLAD_TEST_TMP);
    write_text(std::string(HLAD_TEST_TMP) + "/belcm.md", want);
    std::fprintf(
        stderr,
        "%s differs from what the shipped parameters produce (%s/belcm.md); after a deliberate change "
        "run `make belcm-study`\n",
        HLAD_BELCM_MD, HLAD_TEST_TMP);
  }
  assert_true(want == have);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_study_runs_keep_their_invariants),
      cmocka_unit_test(test_shipped_parameters_reproduce_docs_belcm_md),
  };
  return cmocka_run_group_tests(tests, setup, nullptr);
}
