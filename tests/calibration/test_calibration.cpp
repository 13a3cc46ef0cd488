// Calibration (host_sim/experiments/calibrate): the same seed and budget give the same fit; the
// trigger's anchors (docs/model.md, "Collision risk and trigger") hold for the shipped sets and
// reject a candidate that breaks them; the writer changes only the fitted entries and their note,
// in the shipped file's format; the paper's Table V is in the code as the paper prints it.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/stat.h>

#include "host_sim/experiments/calibrate.hpp"
#include "tests/cmocka_cxx.hpp"
#include "tools/gen/params_file.hpp"

namespace calib = hlad::sim::calib;

static void test_table_v_is_the_papers(void**) {
  assert_int_equal(sizeof(calib::kTableV) / sizeof(calib::kTableV[0]), 36);
  const calib::PaperCell* a = calib::paper_cell(1, 3, "HLM-A");
  assert_non_null(a);
  HLAD_ASSERT_NEAR(a->ttl_s, 7.48, 1e-12);
  assert_true(std::isnan(a->lct_s) && std::isnan(a->sy_m));  // the paper's "--"
  HLAD_ASSERT_NEAR(calib::paper_cell(2, 1, "HD-A")->sy_m, 1.39, 1e-12);
  HLAD_ASSERT_NEAR(calib::paper_cell(3, 3, "HLM-B")->vx_avg_mps, 16.15, 1e-12);
  HLAD_ASSERT_NEAR(calib::paper_cell(2, 3, "HD-B")->kappa_avg, 0.61, 1e-12);
  assert_true(calib::paper_yields("HLM-A", 2, 3));
  assert_false(calib::paper_yields("HLM-A", 3, 3));
  assert_false(calib::paper_yields("HLM-B", 1, 3));
}

static void test_shipped_sets_meet_spec4_anchors_and_a_short_field_does_not(void**) {
  for (const char* m : {"HLM-A", "HLM-B"}) {
    calib::ModelSet s;
    assert_true(calib::shipped_model(m, &s));
    hlad::ecu::Config c{};
    assert_string_equal(calib::config_of(s, &c).c_str(), "");
    assert_int_equal(calib::anchor_violations(c), 0);
    // sigma_x far too short: alongside at one car length no longer fires.
    s.m.apf_b_x = 0.05;
    assert_string_equal(calib::config_of(s, &c).c_str(), "");
    const int bad = calib::anchor_violations(c);
    std::printf("%s with b_x = 0.05: %d anchor violations\n", m, bad);
    assert_true(bad > 0);
  }
}

static void test_gain_knob_moves_the_weight_and_its_box_together(void**) {
  calib::ModelSet s;
  assert_true(calib::shipped_model("HLM-A", &s));
  const double ratio_lo = s.m.W_A1_min / s.m.W_A1_0, ratio_p = s.m.W_P1_max / s.m.W_A1_0;
  calib::set_knob(&s.m, "g_1", 0.006);
  HLAD_ASSERT_NEAR(s.m.eta_1 * s.m.W_A1_0, 0.006, 1e-15);
  HLAD_ASSERT_NEAR(s.m.W_A1_min / s.m.W_A1_0, ratio_lo, 1e-12);
  HLAD_ASSERT_NEAR(s.m.W_P1_max / s.m.W_A1_0, ratio_p, 1e-12);
  HLAD_ASSERT_NEAR(s.m.eta_1, hlad::params::kHlmA.eta_1, 0.0);  // Table IV stays
}

// The two-point model's order is a constraint of the fit: tau_F >= tau_N + 0.1 s. A start set that
// inverts it is penalised without a run (the penalty grows with the inversion), and the shipped
// sets are reported as they are.
static void test_the_far_point_must_lead_the_near_point(void**) {
  hlad::params::Model m = hlad::params::kHlmA;
  m.tau_N = 1.0;
  m.tau_F = 1.1;
  assert_true(calib::preview_order_holds(m));
  m.tau_F = 1.09;
  assert_false(calib::preview_order_holds(m));
  for (const auto* shipped : hlad::params::kModels) {
    std::printf("%s: tau_N %.3f s, tau_F %.3f s: preview order %s\n", shipped->name, shipped->tau_N,
                shipped->tau_F, calib::preview_order_holds(*shipped) ? "holds" : "broken");
  }
  calib::Options o;
  o.model = "HLM-B";
  o.max_evals = 0;
  o.progress = false;
  o.start = {{"tau_N", 1.4}, {"tau_F", 1.0}};
  const calib::Result r = calib::calibrate(o);
  assert_string_equal(r.error.c_str(), "");
  assert_true(r.error_before.cells.empty());  // not run
  HLAD_ASSERT_NEAR(r.error_before.objective, 20.0 + 0.5, 1e-9);
  o.start = {{"tau_N", 1.4}, {"tau_F", 1.3}};
  HLAD_ASSERT_NEAR(calib::calibrate(o).error_before.objective, 20.0 + 0.2, 1e-9);
}

static calib::Result short_fit() {
  calib::Options o;
  o.model = "HLM-B";
  o.seed = 7;
  o.max_evals = 4;
  o.jobs = 2;
  o.progress = false;
  return calib::calibrate(o);
}

static void test_calibration_is_deterministic_for_a_seed(void**) {
  const calib::Result a = short_fit();
  const calib::Result b = short_fit();
  assert_string_equal(a.error.c_str(), "");
  assert_int_equal(a.evals, 4);
  assert_int_equal(b.evals, 4);
  for (const auto& k : calib::knobs()) {
    const double va = calib::get_knob(a.after.m, k.name), vb = calib::get_knob(b.after.m, k.name);
    std::printf("  %-9s %.6g %.6g\n", k.name, va, vb);
    assert_true(va == vb);
    assert_true(va >= k.lo - 1e-12 && va <= k.hi + 1e-12);
  }
  assert_true(a.error_after.objective == b.error_after.objective);
  assert_true(a.error_before.objective == b.error_before.objective);
  assert_true(a.error_after.objective <= a.error_before.objective);
  std::printf("seed 7, 4 evaluations: J %.4f -> %.4f (twice)\n", a.error_before.objective,
              a.error_after.objective);
}

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A copy of the shipped parameter file to write into.
std::string copy_of_shipped(const std::string& name) {
  mkdir(HLAD_TEST_TMP, 0755);
  const std::string path = std::string(HLAD_TEST_TMP) + "/" + name;
  std::ofstream(path, std::ios::binary) << slurp(HLAD_PARAMS_FILE);
  return path;
}

}  // namespace

static void test_write_changes_only_the_fitted_entries_and_the_note(void**) {
  std::string err;
  hlad::paramfile::File orig;
  assert_true(hlad::paramfile::load(HLAD_PARAMS_FILE, &orig, &err));
  const std::string path = copy_of_shipped("hlad.params");
  calib::Result r;
  assert_true(calib::shipped_model("HLM-B", &r.before));
  r.after = r.before;
  calib::set_knob(&r.after.m, "tau_d", 0.25);
  calib::set_knob(&r.after.m, "g_3", 0.3);  // W_A3_0 and its box, W_P3, W_Ath bounds
  calib::Options o;
  o.model = "HLM-B";
  o.seed = 42;
  o.max_evals = 20;
  assert_true(calib::write_fitted(path, r, o, "2026-01-01", &err));
  hlad::paramfile::File now;
  assert_true(hlad::paramfile::load(path, &now, &err));
  assert_int_equal(now.lines.size(), orig.lines.size());
  int entries = 0, notes = 0;
  for (size_t i = 0; i < now.lines.size(); ++i) {
    if (now.lines[i] == orig.lines[i]) continue;
    const std::string& l = now.lines[i];
    if (l.size() > 12 && l.compare(l.size() - 12, 12, "| calibrated") == 0) ++entries;
    if (l.find("--model HLM-B --seed 42 --max-evals 20 --write  (on 2026-01-01)") != std::string::npos)
      ++notes;
  }
  std::printf("write: %d entries and %d note line changed\n", entries, notes);
  assert_int_equal(entries, 1 + 1 + 4 + 1);  // tau_d, W_A3_0, W_A3/W_P3 min max, W_Ath_max (min is 0)
  assert_int_equal(notes, 1);
  HLAD_ASSERT_NEAR(now.value("HLM-B", "tau_d").value(), 0.25, 0.0);
  HLAD_ASSERT_NEAR(now.value("HLM-B", "W_A3_0").value() * hlad::params::kHlmB.eta_3, 0.3, 1e-12);
  HLAD_ASSERT_NEAR(now.value("HLM-A", "tau_d").value(), hlad::params::kHlmA.tau_d, 0.0);
}

// The writer writes the shipped format: fitting every calibrated entry of both models to the
// shipped values with the shipped command (as each section's note records it) gives the shipped
// file byte for byte.
static void test_writing_the_shipped_values_gives_the_shipped_file(void**) {
  std::string err;
  hlad::paramfile::File shipped;
  assert_true(hlad::paramfile::load(HLAD_PARAMS_FILE, &shipped, &err));
  const std::string path = copy_of_shipped("hlad.params.same");
  int written = 0;
  for (const auto* sec : shipped.models()) {
    calib::Result r;
    assert_true(calib::shipped_model(sec->name, &r.after));
    r.before = r.after;
    for (const auto& e : sec->entries) {
      if (e.source != calib::kCalibratedSource) continue;
      calib::set_knob(&r.before.m, e.name, e.value + 1.0);  // every calibrated entry "moves"
      ++written;
    }
    // The shipped command and date, read back from the section's calibration note.
    calib::Options o;
    o.model = sec->name;
    const std::string text = slurp(HLAD_PARAMS_FILE);
    const std::string head = "#   hlad-sim calibrate --model " + o.model + " ";
    const size_t at = text.find(head);
    assert_true(at != std::string::npos);
    std::istringstream note(text.substr(at + head.size(), text.find('\n', at) - at - head.size()));
    std::string word, date;
    while (note >> word) {
      if (word == "--seed") note >> o.seed;
      if (word == "--max-evals") note >> o.max_evals;
      if (word == "--bobyqa") o.bobyqa = true;
      if (word == "--set" || word == "--partner-set") {  // NAME=VALUE: the start (of the pair's other set)
        std::string kv;
        note >> kv;
        const size_t eq = kv.find('=');
        assert_true(eq != std::string::npos);
        (word == "--set" ? o.start : o.partner_start)
            .emplace_back(kv.substr(0, eq), std::stod(kv.substr(eq + 1)));
      }
      if (word == "--no-properties") o.properties = false;
      if (word == "--only") {
        std::string list;
        note >> list;
        for (size_t a = 0, b; a <= list.size(); a = b + 1) {
          b = std::min(list.find(',', a), list.size());
          o.only.push_back(list.substr(a, b - a));
        }
      }
      if (word == "(on") {
        note >> date;
        date = date.substr(0, date.find(')'));
      }
    }
    assert_false(date.empty());
    assert_true(calib::write_fitted(path, r, o, date, &err));
  }
  std::printf("%d calibrated entries written back\n", written);
  assert_int_equal(written, 26 + 28);  // HLM-B 26, HLM-A 28 (its lane path's lead and feedforward)
  if (slurp(path) != slurp(HLAD_PARAMS_FILE)) {
    print_error("%s differs from %s: the writer's format is not the shipped file's\n", path.c_str(),
                HLAD_PARAMS_FILE);
    fail();
  }
  // No value changed: nothing is written.
  calib::Result same;
  assert_true(calib::shipped_model("HLM-A", &same.before));
  same.after = same.before;
  calib::Options o;
  o.seed = 99;
  assert_true(calib::write_fitted(path, same, o, "2030-01-01", &err));
  assert_true(slurp(path) == slurp(HLAD_PARAMS_FILE));
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_table_v_is_the_papers),
      cmocka_unit_test(test_shipped_sets_meet_spec4_anchors_and_a_short_field_does_not),
      cmocka_unit_test(test_gain_knob_moves_the_weight_and_its_box_together),
      cmocka_unit_test(test_the_far_point_must_lead_the_near_point),
      cmocka_unit_test(test_calibration_is_deterministic_for_a_seed),
      cmocka_unit_test(test_write_changes_only_the_fitted_entries_and_the_note),
      cmocka_unit_test(test_writing_the_shipped_values_gives_the_shipped_file),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
