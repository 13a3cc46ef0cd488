// The report (host_sim/experiments/report): its numbers are those of metrics.csv, and the shipped
// parameters reproduce the checked-in results document, docs/results.md, byte for byte.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>

#include "host_sim/experiments/report.hpp"
#include "host_sim/experiments/tables.hpp"
#include "host_sim/loop/run_files.hpp"
#include "tests/cmocka_cxx.hpp"

using namespace hlad::sim;

namespace {

const std::string kDir = std::string(HLAD_TEST_TMP) + "/report";
report::Report g_rep;
std::vector<report::CsvRow> g_rows;

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string f2(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

int setup(void**) {
  mkdir(HLAD_TEST_TMP, 0755);
  const std::vector<CaseResult> r = run_cases(all_cases(), 2, make_embedded_link, kDir, false);
  for (const auto& x : r) {
    if (!x.error.empty()) return -1;
  }
  if (!write_text(kDir + "/metrics.csv", metrics_csv(r))) return -1;
  if (!report::build(kDir, HLAD_PARAMS_FILE, &g_rep).empty()) return -1;
  if (!report::read_metrics_csv(kDir + "/metrics.csv", &g_rows).empty()) return -1;
  write_text(kDir + "/report.md", g_rep.markdown);
  write_text(kDir + "/results.md", g_rep.results);
  return 0;
}

const report::CsvRow* row(int comp, int c, const std::string& model) {
  for (const auto& r : g_rows) {
    if (r.set == "interaction" && r.competitor == comp && r.case_no == c && r.model == model) return &r;
  }
  return nullptr;
}

}  // namespace

// Every bold (simulated) number of the cell-by-cell tables, in order, is metrics.csv's value.
static void test_report_cells_are_the_numbers_of_metrics_csv(void**) {
  const std::string& md = g_rep.markdown;
  size_t pos = 0;
  int checked = 0;
  for (const char* model : {"HLM-A", "HLM-B"}) {
    pos = md.find(std::string("## Table V, cell by cell: ") + model, pos);
    assert_true(pos != std::string::npos);
    for (int comp = 1; comp <= 3; ++comp) {
      for (int mi = 0; mi < 6; ++mi) {
        for (int c = 1; c <= 3; ++c) {
          const report::CsvRow* r = row(comp, c, model);
          assert_non_null(r);
          std::string want;
          switch (mi) {
            case 0:
              want = r->ttl_s ? f2(*r->ttl_s) : "--";
              break;
            case 1:
              want = r->lct_s ? f2(*r->lct_s) : "--";
              break;
            case 2:
              want = r->sy_m ? f2(*r->sy_m) : "--";
              break;
            case 3:
              want = f2(r->vx_max_mps);
              break;
            case 4:
              want = f2(r->vx_avg_mps);
              break;
            default:
              want = f2(r->kappa_avg);
              break;
          }
          const size_t b = md.find("**", pos);
          assert_true(b != std::string::npos);
          const size_t e = md.find("**", b + 2);
          const std::string got = md.substr(b + 2, e - b - 2);
          if (got != want) {
            print_error("%s competitor %d case %d metric %d: report %s, metrics.csv %s\n", model, comp, c, mi,
                        got.c_str(), want.c_str());
            fail();
          }
          pos = e + 2;
          ++checked;
        }
      }
    }
  }
  std::printf("%d report cells equal metrics.csv\n", checked);
  assert_int_equal(checked, 2 * 3 * 6 * 3);
}

// The shipped parameters reproduce docs/results.md.
static void test_shipped_parameters_reproduce_docs_results_md(void**) {
  const std::string expected = slurp(HLAD_RESULTS_MD);
  std::printf("%s", g_rep.summary.c_str());
  if (g_rep.results != expected) {
    print_error(
        "%s differs from what the shipped parameters produce (%s/results.md); after a\n"
        "deliberate change of the parameters or the models run `make results`\n",
        HLAD_RESULTS_MD, kDir.c_str());
    fail();
  }
}

// The results document reads the same wherever the runs were written, and holds every run.
static void test_results_md_names_no_output_directory_and_lists_every_run(void**) {
  assert_true(g_rep.results.find(kDir) == std::string::npos);
  assert_true(g_rep.results.find(HLAD_TEST_TMP) == std::string::npos);
  size_t rows = 0;
  for (size_t p = g_rep.results.find("\n| constant-speed |"); p != std::string::npos;
       p = g_rep.results.find("\n| constant-speed |", p + 1)) {
    ++rows;
  }
  for (size_t p = g_rep.results.find("\n| interaction |"); p != std::string::npos;
       p = g_rep.results.find("\n| interaction |", p + 1)) {
    ++rows;
  }
  assert_int_equal(rows, 36);
  assert_true(g_rep.markdown.find(kDir) != std::string::npos);  // report.md says where its runs are
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_report_cells_are_the_numbers_of_metrics_csv),
      cmocka_unit_test(test_shipped_parameters_reproduce_docs_results_md),
      cmocka_unit_test(test_results_md_names_no_output_directory_and_lists_every_run),
  };
  return cmocka_run_group_tests(tests, setup, nullptr);
}
