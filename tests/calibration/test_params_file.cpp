// The parameter file (tools/gen/params_file): references keep one value in one place, the writer
// keeps the layout, and the shipped file has no parameter twice.
#include <string>

#include <sys/stat.h>

#include "hlad/params.hpp"
#include "tests/cmocka_cxx.hpp"
#include "tools/gen/params_file.hpp"

namespace pf = hlad::paramfile;

namespace {

const char* const kText =
    "# header\n"
    "[limits]\n"
    "delta_max = 0.5   # rad | \"Output limits\"\n"
    "[steering]\n"
    "delta_f_max = limits.delta_max  # rad | = [limits] delta_max\n"
    "gain = 2.0        # - | choice\n";

}  // namespace

static void test_reference_takes_the_value_of_the_earlier_entry(void**) {
  pf::File f;
  std::string err;
  assert_true(pf::parse("t.params", kText, &f, &err));
  assert_true(f.value("steering", "delta_f_max").value() == 0.5);
  assert_string_equal(f.section("steering")->entries[0].ref.c_str(), "limits.delta_max");
}

static void test_setting_a_reference_is_refused_and_names_the_target(void**) {
  pf::File f;
  std::string err;
  assert_true(pf::parse("t.params", kText, &f, &err));
  assert_false(pf::set_value(&f, "steering", "delta_f_max", 0.4, "x", &err));
  std::printf("set on a reference: %s\n", err.c_str());
  assert_true(err.find("limits.delta_max") != std::string::npos);
}

static void test_bad_references_are_errors_with_the_line(void**) {
  const char* cases[] = {
      "[a]\nx = b.y  # - | s\n",                                    // unknown section
      "[a]\nx = 1  # - | s\n[b]\ny = a.z  # - | s\n",               // unknown name
      "[b]\ny = a.x  # - | s\n[a]\nx = 1  # - | s\n",               // defined later
      "[a]\nx = 1  # m | s\n[b]\ny = a.x  # s | s\n",               // other unit
      "[a]\nx = 1  # - | s\ny = a.x  # - | s\nz = a.y  # - | s\n",  // chain
      "[a]\nx = 1  # - | s\n[model M]\ny = a  # - | s\n",           // not section.name
  };
  for (const char* t : cases) {
    pf::File f;
    std::string err;
    assert_false(pf::parse("bad.params", t, &f, &err));
    std::printf("  %s\n", err.c_str());
    assert_true(err.rfind("bad.params:", 0) == 0);
  }
}

static void test_set_value_keeps_the_layout_and_reads_back(void**) {
  mkdir(HLAD_TEST_TMP, 0755);
  const std::string path = std::string(HLAD_TEST_TMP) + "/layout.params";
  pf::File f;
  std::string err;
  assert_true(pf::parse(path, kText, &f, &err));
  assert_true(pf::set_value(&f, "steering", "gain", 2.345, "calibrated: test", &err));
  assert_true(pf::save(f, &err));
  pf::File g;
  assert_true(pf::load(path, &g, &err));
  assert_true(g.value("steering", "gain").value() == 2.345);
  assert_int_equal(g.lines.size(), f.lines.size());
  for (size_t i = 0; i + 1 < g.lines.size(); ++i) assert_string_equal(g.lines[i].c_str(), f.lines[i].c_str());
  assert_string_equal(g.lines[0].c_str(), "# header");
  assert_string_equal(g.lines[4].c_str(), "delta_f_max = limits.delta_max  # rad | = [limits] delta_max");
  assert_string_equal(g.section("steering")->entries[1].source.c_str(), "calibrated: test");
}

// No parameter lives twice. The steering's output limits are the supervisor's bounds.
static void test_shipped_file_keeps_the_steering_limits_in_one_place(void**) {
  pf::File f;
  std::string err;
  assert_true(pf::load(HLAD_PARAMS_FILE, &f, &err));
  const pf::Section* s = f.section("steering");
  assert_non_null(s);
  int refs = 0;
  for (const auto& e : s->entries) {
    if (e.name == "delta_f_max") assert_string_equal(e.ref.c_str(), "supervisor.delta_max");
    if (e.name == "delta_f_rate_max") assert_string_equal(e.ref.c_str(), "supervisor.delta_rate_max");
    refs += e.ref.empty() ? 0 : 1;
  }
  assert_int_equal(refs, 2);
  assert_true(hlad::params::kSteering.delta_f_max == hlad::params::kSupervisor.delta_max);
  assert_true(hlad::params::kSteering.delta_f_rate_max == hlad::params::kSupervisor.delta_rate_max);
  // The cost's choices fitted per model live in the model sections only.
  assert_false(f.value("decision", "vartheta").has_value());
  assert_false(f.value("decision", "k_c").has_value());
  for (const auto* m : f.models()) {
    assert_true(f.value(m->name, "vartheta").has_value());
    assert_true(f.value(m->name, "k_c").has_value());
  }
  std::printf("steering limits: delta_f_max = %s, delta_f_rate_max = %s\n", s->entries[0].ref.c_str(),
              s->entries[1].ref.c_str());
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_reference_takes_the_value_of_the_earlier_entry),
      cmocka_unit_test(test_setting_a_reference_is_refused_and_names_the_target),
      cmocka_unit_test(test_bad_references_are_errors_with_the_line),
      cmocka_unit_test(test_set_value_keeps_the_layout_and_reads_back),
      cmocka_unit_test(test_shipped_file_keeps_the_steering_limits_in_one_place),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
