// hlad-sim calibrate --model HLM-A|HLM-B [--write] [--seed N] [--max-evals N] [--bobyqa]
//   [--jobs N] [--params FILE] [--partner-set NAME=VALUE] [--no-properties]: fits the parameters the paper
//   does not give to its Table V (host_sim/calibrate.hpp), prints the fitted values and the error before and
//   after; --write puts them into the parameter file (then rebuild: the firmware's sets are folded from it).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>

#include "host_sim/cli/args.hpp"
#include "host_sim/experiments/calibrate.hpp"

namespace hlad::sim {

namespace {

void print_error(const char* label, const calib::ErrorSummary& e) {
  std::printf(
      "%-7s J %.4f | mean rel. error vs HLM column: TTL %.1f%%  LCT %.1f%%  vx avg %.2f%%  "
      "kappa avg %.1f%% | max |SY err| %.3f m | yield mismatches %d | collisions %d\n",
      label, e.objective, 100 * e.mean_ttl, 100 * e.mean_lct, 100 * e.mean_vx_avg, 100 * e.mean_kappa,
      e.max_sy_abs, e.yield_mismatches, e.collisions);
}

std::string utc_date() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%d", &tm);
  return b;
}

void usage() {
  std::printf(
      "usage: hlad-sim calibrate --model HLM-A|HLM-B [--write] [--seed N] [--max-evals N]\n"
      "                          [--bobyqa] [--jobs N] [--params FILE] [--set NAME=VALUE]... [--only K,...]\n"
      "                          [--partner-set NAME=VALUE]... [--no-properties]\n"
      "  fits tau_N, tau_F, tau_d, the initial BELCM gains, vartheta, k_c, the APF constants\n"
      "  (b_x, b_y, Y_sf; the trigger's anchors enforced per candidate), the near point's lane-change\n"
      "  path time lc_path_time and the kappa filter tau_kappa to the paper's Table V\n"
      "  (the model's HLM column, the HD column at a quarter weight; 9 runs per evaluation)\n"
      "  with NLopt (Nelder-Mead, or BOBYQA) inside documented bounds, from --seed (default 1).\n"
      "  --write: the fitted values go into FILE (default: the source tree's hlad.params).\n"
      "  --set NAME=VALUE: start from VALUE (a knob, e.g. k_c or g_1, or a [model] field);\n"
      "  --max-evals 0 only evaluates the start and prints its error cell by cell;\n"
      "  --only K1,K2,...: fit these knobs only (the others keep their start values).\n"
      "  The objective also holds the properties the tests check of the pair (the model and the\n"
      "  other one: HLM-B faster than HLM-A, overshoot, lateral acceleration, box corners, fixed\n"
      "  against double; 9 constant-speed runs and the highway scene more) to their bounds with a\n"
      "  margin; --partner-set NAME=VALUE changes the other model's set, --no-properties drops them.\n");
}

struct CalibrateArgs {
  calib::Options o;
  bool write = false;
  std::string path = calib::params_file_path();
};

// The flags that take a value; false with *err.
bool take_valued(const std::string& a, const std::string& v, CalibrateArgs* c, std::string* err) {
  calib::Options& o = c->o;
  if (a == "--model") {
    o.model = v;
  } else if (a == "--seed") {
    int s = 0;
    if (!cli::number_flag("--seed", v, 0, 1000000000, &s, err)) return false;
    o.seed = static_cast<uint32_t>(s);
  } else if (a == "--max-evals") {
    return cli::number_flag("--max-evals", v, 0, 1000000, &o.max_evals, err);
  } else if (a == "--jobs") {
    return cli::number_flag("--jobs", v, 1, 64, &o.jobs, err);
  } else if (a == "--params") {
    c->path = v;
  } else if (a == "--set" || a == "--partner-set") {
    const size_t eq = v.find('=');
    double x = 0.0;
    if (eq == std::string::npos || eq == 0 || !cli::parse_double(v.substr(eq + 1), &x)) {
      *err = a + " needs NAME=VALUE (got '" + v + "')";
      return false;
    }
    (a == "--set" ? o.start : o.partner_start).emplace_back(v.substr(0, eq), x);
  } else {  // --only K1,K2,...
    size_t b = 0;
    while (b <= v.size()) {
      const size_t e = std::min(v.find(',', b), v.size());
      if (e > b) o.only.push_back(v.substr(b, e - b));
      b = e + 1;
    }
  }
  return true;
}

bool take_flag(int argc, char** argv, int* i, CalibrateArgs* c, std::string* err) {
  const std::string a = argv[*i];
  if (a == "--write" || a == "--bobyqa" || a == "--quiet" || a == "--no-properties") {
    c->write = c->write || a == "--write";
    c->o.properties = c->o.properties && a != "--no-properties";
    c->o.bobyqa = c->o.bobyqa || a == "--bobyqa";
    c->o.progress = c->o.progress && a != "--quiet";
    return true;
  }
  static const char* const kValued[] = {"--model",  "--seed", "--max-evals", "--jobs",
                                        "--params", "--set",  "--only",      "--partner-set"};
  bool valued = false;
  for (const char* k : kValued) valued = valued || a == k;
  if (!valued) {
    *err = "unknown argument '" + a + "'";
    return false;
  }
  std::string v;
  return cli::take_value(argc, argv, i, &v, err) && take_valued(a, v, c, err);
}

void print_result(const calib::Options& o, const calib::Result& r) {
  std::printf("calibrate %s: %s (%s), seed %u, %d evaluations of 9 runs in %.1f s; %s\n", o.model.c_str(),
              o.bobyqa ? "BOBYQA" : "Nelder-Mead", r.nlopt_status.c_str(), o.seed, r.evals, r.wall_s,
              calib::kTableVCitation);
  std::printf("%-10s %12s %12s   %-s\n", "parameter", "before", "after", "bounds");
  for (const auto& k : calib::knobs()) {
    std::printf("%-10s %12.6g %12.6g   [%g, %g] %s\n", k.name, calib::get_knob(r.before.m, k.name),
                calib::get_knob(r.after.m, k.name), k.lo, k.hi, k.why);
  }  // The two-point model's order, a constraint of the fit (the file's set may break it).
  for (const auto* m : {&r.before.m, &r.after.m}) {
    std::printf("preview order %s: tau_F %.4g s %s tau_N %.4g s + %.1f s\n",
                m == &r.before.m ? "before" : "after", m->tau_F,
                calib::preview_order_holds(*m) ? ">=" : "BELOW (constraint broken)", m->tau_N,
                calib::kFarPointLead);
  }
}

// Evaluate only: the 9 cells, simulated against the paper's HLM column.
void print_cells(const calib::Options& o, const calib::Result& r) {
  std::printf(
      "comp case   TTL sim/paper    LCT sim/paper   vx avg sim/paper  kappa sim/paper  yielded  min gap\n");
  for (const auto& x : calib::run_interaction_set(r.before, o.jobs)) {
    const calib::PaperCell* p = calib::paper_cell(x.id.competitor, x.id.case_no, o.model);
    const Metrics& m = x.metrics;
    std::printf("%4d %4d  %5.2f / %5.2f  %5.2f / %5.2f  %6.2f / %6.2f  %5.2f / %5.2f  %-7s  %.2f\n",
                x.id.competitor, x.id.case_no, m.ttl_s.value_or(NAN), p->ttl_s, m.lct_s.value_or(NAN),
                p->lct_s, m.vx_avg_mps, p->vx_avg_mps, m.kappa_avg, p->kappa_avg, m.yielded ? "yes" : "no",
                m.min_gap_m);
  }
}

}  // namespace

int cmd_calibrate(int argc, char** argv) {
  CalibrateArgs c;
  std::string err;
  for (int i = 1; i < argc; ++i) {
    if (cli::is_help(argv[i])) {
      usage();
      return 0;
    }
    if (!take_flag(argc, argv, &i, &c, &err)) return cli::usage_error("calibrate", err);
  }
  calib::ModelSet probe;
  if (!calib::shipped_model(c.o.model, &probe)) {
    return cli::usage_error("calibrate", "--model " + c.o.model + ": no such parameter set (HLM-A, HLM-B)");
  }
  const calib::Result r = calib::calibrate(c.o);
  if (!r.error.empty()) {
    std::fprintf(stderr, "hlad-sim calibrate: %s\n", r.error.c_str());
    return 1;
  }
  print_result(c.o, r);
  if (c.o.max_evals == 0) print_cells(c.o, r);
  print_error("before", r.error_before);
  print_error("after", r.error_after);
  if (c.o.properties) {
    // Every property of the start, and of the result those beyond the fit's bound.
    std::printf("properties of the pair before (%s with the other model's set):\n%s", c.o.model.c_str(),
                calib::format_check(r.error_before.properties, c.o.max_evals > 0).c_str());
    std::printf("properties of the pair after:\n%s",
                calib::format_check(r.error_after.properties, false).c_str());
  }
  if (!c.write) return 0;
  if (!calib::write_fitted(c.path, r, c.o, utc_date(), &err)) {
    std::fprintf(stderr, "hlad-sim calibrate: %s\n", err.c_str());
    return 1;
  }
  std::printf("written to %s (rebuild to fold them into the firmware's parameter sets)\n", c.path.c_str());
  return 0;
}

}  // namespace hlad::sim
