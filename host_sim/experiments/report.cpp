// The human-likeness report and the results document (host_sim/experiments/report.hpp).
#include "host_sim/experiments/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <dirent.h>

#include "hlad/params.hpp"
#include "host_sim/experiments/calibrate.hpp"
#include "host_sim/experiments/plot.hpp"
#include "host_sim/loop/metrics.hpp"
#include "host_sim/loop/parse.hpp"
#include "host_sim/loop/run_files.hpp"
#include "host_sim/loop/scenario.hpp"
#include "tools/gen/params_file.hpp"

namespace hlad::sim::report {
namespace {

inline constexpr double kTargetMeanRel = 0.10;  // docs/model.md, "Calibration": mean relative error
inline constexpr double kTargetSy = 0.1;        // m, docs/model.md, "Calibration": SY error

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

bool num(const std::string& t, double* v) {
  return parse_double(t, v);
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
std::string opt2(const std::optional<double>& v) {
  return v ? fmt("%.2f", *v) : "--";
}
std::string paper2(double v) {
  return std::isnan(v) ? "--" : fmt("%.2f", v);
}
std::string pct(double v) {
  return std::isnan(v) ? "n/a" : fmt("%.1f %%", 100.0 * v);
}

const CsvRow* find(const std::vector<CsvRow>& rows, int comp, int c, const std::string& model) {
  for (const auto& r : rows) {
    if (r.set == "interaction" && r.competitor == comp && r.case_no == c && r.model == model) return &r;
  }
  return nullptr;
}

// The yielding flag of a run (metrics.json: "yielded": true|false).
std::optional<bool> yielded(const std::string& dir, const ScenarioId& id) {
  std::ifstream in(run_dir(dir, run_name(id)) + "/metrics.json");
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  const size_t p = s.find("\"yielded\":");
  if (p == std::string::npos) return std::nullopt;
  return s.find("true", p) == s.find_first_not_of(" ", p + 10);
}

// TS of two runs' host trajectories (Eq. 40-41: eps 0.5 m, 10 Hz); NaN if unreadable.
double ts_of(const std::string& dir, const ScenarioId& a, const ScenarioId& b) {
  std::vector<Point> pts[2];
  const ScenarioId ids[2] = {a, b};
  for (int i = 0; i < 2; ++i) {
    Table t;
    if (!read_csv(run_dir(dir, run_name(ids[i])) + "/trajectory.csv", &t).empty()) return NAN;
    const auto* tt = t.col("t");
    const auto* x = t.col("host_x");
    const auto* y = t.col("host_y");
    if (!tt || !x || !y) return NAN;
    pts[i] = resample(*tt, *x, *y, kLcssRateHz);
  }
  return trajectory_similarity(pts[0], pts[1], kLcssEps);
}

double rel(const std::optional<double>& sim, double paper, bool* counted) {
  *counted = false;
  if (std::isnan(paper)) return NAN;  // the paper's "--": not comparable
  *counted = true;
  if (!sim) return 1.0;  // the paper has a value, the run none: 100 %
  return std::fabs(*sim - paper) / std::fabs(paper);
}

struct Mean {
  double sum = 0;
  int n = 0;
  void add(double v, bool counted) {
    if (counted) {
      sum += v;
      ++n;
    }
  }
  double get() const { return n ? sum / n : NAN; }
};

std::vector<std::string> pngs(const std::string& dir) {
  std::vector<std::string> out;
  DIR* d = opendir((dir + "/plots").c_str());
  if (!d) return out;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n.size() > 4 && n.compare(n.size() - 4, 4, ".png") == 0) out.push_back(n);
  }
  closedir(d);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::string read_metrics_csv(const std::string& path, std::vector<CsvRow>* out) {
  std::ifstream in(path);
  if (!in) return path + ": cannot open";
  std::string line;
  int n = 0;
  if (!std::getline(in, line)) return path + ":1: empty file";
  ++n;
  if (split(line, ',') != split(kMetricsCsvHeader, ',')) return path + ":1: unexpected header";
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    const auto f = split(line, ',');
    if (f.size() != 11) return path + ":" + std::to_string(n) + ": expected 11 fields";
    CsvRow r;
    r.set = f[0];
    r.model = f[2];
    double v = 0;
    if (!num(f[1], &v)) return path + ":" + std::to_string(n) + ": bad case";
    r.case_no = static_cast<int>(v);
    r.competitor = num(f[3], &v) ? static_cast<int>(v) : 0;
    if (num(f[4], &v)) r.ttl_s = v;
    if (num(f[5], &v)) r.lct_s = v;
    if (num(f[6], &v)) r.sy_m = v;
    if (!num(f[7], &r.vx_max_mps) || !num(f[8], &r.vx_avg_mps) || !num(f[9], &r.kappa_avg) ||
        !num(f[10], &r.min_gap_m)) {
      return path + ":" + std::to_string(n) + ": bad number";
    }
    out->push_back(r);
  }
  return "";
}

namespace {

struct Finding {
  std::string text, seen;
  bool pass;
};

// What every section reads: the runs' directory and its metrics.csv rows.
struct Runs {
  const std::string& dir;
  const std::vector<CsvRow>& rows;
};

constexpr const char* kModels[2] = {"HLM-A", "HLM-B"};

std::string check_rows(const Runs& runs) {
  for (const char* m : kModels) {
    for (int comp = 1; comp <= 3; ++comp) {
      for (int c = 1; c <= 3; ++c) {
        if (find(runs.rows, comp, c, m) == nullptr) {
          return runs.dir + "/metrics.csv: no interaction row for " + std::string(m) + " case " +
                 std::to_string(c) + " competitor " + std::to_string(comp);
        }
      }
    }
  }
  return "";
}

// The cost form every figure was computed with.
std::string cost_form() {
  bool comfort = false;
  for (const auto* m : params::kModels) comfort = comfort || m->k_c != 0.0;
  if (!comfort) return "**the paper's cost** (Eq. 26-36, k_c = 0 for both models: no comfort term)";
  std::ostringstream cost;
  cost << "**with the comfort term** k_c*a_x^2 (docs/model.md, \"Cost\"): k_c = ";
  for (size_t i = 0; i < params::kModelCount; ++i) {
    cost << (i ? ", " : "") << paramfile::format_value(params::kModels[i]->k_c) << " ("
         << params::kModels[i]->name << ")";
  }
  cost << " s^4/m^2";
  return cost.str();
}

// The four means against the paper's HLM and HD columns, the SY error and the yielding pattern.
ModelSummary summarise(const Runs& runs, const char* model) {
  ModelSummary s;
  s.model = model;
  const std::string hd = calib::human_of(model);
  Mean m_hlm[4], m_hd[4];
  for (int comp = 1; comp <= 3; ++comp) {
    for (int c = 1; c <= 3; ++c) {
      const CsvRow* r = find(runs.rows, comp, c, model);
      const calib::PaperCell* cols[2] = {calib::paper_cell(comp, c, model), calib::paper_cell(comp, c, hd)};
      Mean* means[2] = {m_hlm, m_hd};
      for (int k = 0; k < 2; ++k) {
        bool counted = false;
        double e = rel(r->ttl_s, cols[k]->ttl_s, &counted);
        means[k][0].add(e, counted);
        e = rel(r->lct_s, cols[k]->lct_s, &counted);
        means[k][1].add(e, counted);
        e = rel(r->vx_avg_mps, cols[k]->vx_avg_mps, &counted);
        means[k][2].add(e, counted);
        e = rel(r->kappa_avg, cols[k]->kappa_avg, &counted);
        means[k][3].add(e, counted);
      }
      const calib::PaperCell* p = cols[0];
      if (r->sy_m && !std::isnan(p->sy_m))
        s.max_sy_abs = std::max(s.max_sy_abs, std::fabs(*r->sy_m - p->sy_m));
      if (!std::isnan(p->sy_m) && !r->sy_m) s.max_sy_abs = std::max(s.max_sy_abs, 99.0);
      const std::optional<bool> y = yielded(runs.dir, {ScenarioSet::kInteraction, c, comp, model});
      ++s.yield_cells;
      if (y && *y == calib::paper_yields(model, comp, c)) ++s.yield_ok;
    }
  }
  s.mean_ttl = m_hlm[0].get();
  s.mean_lct = m_hlm[1].get();
  s.mean_vx_avg = m_hlm[2].get();
  s.mean_kappa = m_hlm[3].get();
  s.mean_ttl_hd = m_hd[0].get();
  s.mean_lct_hd = m_hd[1].get();
  s.mean_vx_avg_hd = m_hd[2].get();
  s.mean_kappa_hd = m_hd[3].get();
  s.target_met = s.mean_ttl <= kTargetMeanRel && s.mean_lct <= kTargetMeanRel &&
                 s.mean_vx_avg <= kTargetMeanRel && s.mean_kappa <= kTargetMeanRel &&
                 s.max_sy_abs <= kTargetSy && s.yield_ok == s.yield_cells;
  return s;
}

std::string summary_table(const std::vector<ModelSummary>& models, const std::string& cost) {
  std::ostringstream sum;
  sum << "Mean relative error of the simulated interaction set against the paper's Table V (9 cells per "
         "model: 3 cases x 3 competitors; a cell where the paper has a value and the run none counts "
         "100 %, the paper's \"--\" cells are left out). Targets (docs/model.md, \"Calibration\"): each mean "
         "<= 10 % against the HLM column, SY within 0.1 m, the yielding pattern as in the paper.\n\n";
  sum << "| model | vs | TTL | LCT | v_x avg | kappa avg | max abs SY error | yielding as the paper | "
         "targets |\n";
  sum << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : models) {
    sum << "| " << s.model << " | " << s.model << " (paper) | " << pct(s.mean_ttl) << " | " << pct(s.mean_lct)
        << " | " << pct(s.mean_vx_avg) << " | " << pct(s.mean_kappa) << " | "
        << (s.max_sy_abs >= 99.0 ? std::string("no SY") : fmt("%.3f m", s.max_sy_abs)) << " | " << s.yield_ok
        << "/" << s.yield_cells << " | " << (s.target_met ? "PASS" : "FAIL") << " |\n";
    sum << "| " << s.model << " | " << calib::human_of(s.model) << " (paper) | " << pct(s.mean_ttl_hd)
        << " | " << pct(s.mean_lct_hd) << " | " << pct(s.mean_vx_avg_hd) << " | " << pct(s.mean_kappa_hd)
        << " | | | |\n";
  }
  sum << "\nCost form: " << cost << ".\n";
  return sum.str();
}

// Case 3: whom the model yields to; cases 1 and 2: it changes lanes ahead of every competitor.
void yielding_findings(const Runs& runs, const char* model, std::vector<Finding>* fs) {
  for (int comp = 1; comp <= 3; ++comp) {
    const bool want = calib::paper_yields(model, comp, 3);
    const std::optional<bool> y = yielded(runs.dir, {ScenarioSet::kInteraction, 3, comp, model});
    const CsvRow* r = find(runs.rows, comp, 3, model);
    fs->push_back({std::string(model) + (want ? " yields to" : " does not yield to") + " Competitor-" +
                       std::to_string(comp) + " in case 3",
                   (y ? (*y ? "yielded" : "changed ahead") : std::string("no metrics.json")) + ", TTL " +
                       opt2(r->ttl_s) + " s",
                   y && *y == want});
  }
  int yields_12 = 0;
  for (int comp = 1; comp <= 3; ++comp) {
    for (int c = 1; c <= 2; ++c) {
      const std::optional<bool> y = yielded(runs.dir, {ScenarioSet::kInteraction, c, comp, model});
      if (!y || *y) ++yields_12;
    }
  }
  fs->push_back({std::string(model) + " changes lanes ahead of every competitor in cases 1 and 2",
                 std::to_string(yields_12) + " of 6 yielded", yields_12 == 0});
}

Finding no_collision(const Runs& runs) {
  int coll = 0;
  double worst = 1e9;
  for (const auto& r : runs.rows) {
    if (r.min_gap_m <= 0.0) ++coll;
    worst = std::min(worst, r.min_gap_m);
  }
  return {"no collision in any run (both sets, both models)",
          std::to_string(coll) + " collisions, smallest gap " + fmt("%.2f m", worst), coll == 0};
}

// HLM-B is the more aggressive driver (Sec. V, Fig. 18): a higher kappa avg than HLM-A where HLM-A
// yields.
Finding more_aggressive(const Runs& runs) {
  bool ok = true;
  std::string seen;
  for (int comp = 1; comp <= 2; ++comp) {
    const CsvRow* a = find(runs.rows, comp, 3, "HLM-A");
    const CsvRow* b = find(runs.rows, comp, 3, "HLM-B");
    ok = ok && b->kappa_avg > a->kappa_avg;
    seen += (comp > 1 ? "; " : "") + std::string("C") + std::to_string(comp) + ": " +
            fmt("%.2f", b->kappa_avg) + " vs " + fmt("%.2f", a->kappa_avg);
  }
  return {"HLM-B is more aggressive than HLM-A (kappa avg) in case 3 against Competitors 1 and 2", seen, ok};
}

// The constant-speed set (Sec. V on Table III, qualitative only; its figures are withheld): HLM-B
// changes lanes earlier than HLM-A in every case.
Finding earlier_in_constant_speed(const Runs& runs) {
  int earlier = 0, n = 0;
  for (int c = 1; c <= 9; ++c) {
    const CsvRow *a = nullptr, *b = nullptr;
    for (const auto& r : runs.rows) {
      if (r.set != "constant-speed" || r.case_no != c) continue;
      if (r.model == "HLM-A") a = &r;
      if (r.model == "HLM-B") b = &r;
    }
    if (!a || !b) continue;
    ++n;
    if (a->ttl_s && b->ttl_s && *b->ttl_s < *a->ttl_s) ++earlier;
  }
  return {"constant-speed set: HLM-B reaches the lane line earlier (smaller TTL) than HLM-A",
          std::to_string(earlier) + " of " + std::to_string(n) + " cases", n > 0 && earlier == n};
}

// The paper's qualitative findings (Sec. V), one by one.
std::vector<Finding> findings(const Runs& runs) {
  std::vector<Finding> fs;
  for (const char* model : kModels) yielding_findings(runs, model, &fs);
  fs.push_back(no_collision(runs));
  fs.push_back(more_aggressive(runs));
  fs.push_back(earlier_in_constant_speed(runs));
  return fs;
}

// The parameter file and the entries the calibration fitted.
std::string parameter_section(const std::string& params_path, const std::string& cost) {
  std::ostringstream md;
  md << "Parameter sets: `firmware/params/hlad.params` (the one source of truth; the build folds it "
        "into the firmware). Cost form of every figure below: "
     << cost << ".\n\n";
  paramfile::File pf;
  std::string perr;
  if (!paramfile::load(params_path, &pf, &perr)) {
    md << "(The parameter file could not be read: " << perr << ".)\n\n";
    return md.str();
  }
  md << "Entries of the parameter file fitted by `hlad-sim calibrate` (the calibration note of their [model] "
        "section gives the command and the date):\n\n";
  bool any = false;
  for (const auto* sec : pf.models()) {
    for (const auto& e : sec->entries) {
      if (e.source.rfind(calib::kCalibratedSource, 0) != 0) continue;
      md << "- [model " << sec->name << "] `" << e.name << " = " << e.value_text << "` (" << e.unit << "; "
         << e.source << ")\n";
      any = true;
    }
  }
  if (!any) md << "- none (no entry carries the source \"" << calib::kCalibratedSource << "\")\n";
  md << "\n";
  return md.str();
}

std::string cell_table(const Runs& runs, const char* model) {
  std::ostringstream md;
  const std::string hd = calib::human_of(model);
  md << "## Table V, cell by cell: " << model << "\n\n";
  md << "Each cell: the paper's " << hd << " / the paper's " << model << " / simulated " << model
     << " (relative error of the simulation against the paper's " << model << ").\n\n";
  md << "| competitor | metric | Case 1 | Case 2 | Case 3 |\n|---|---|---|---|---|\n";
  const char* const names[6] = {"TTL / s",         "LCT / s",         "SY / m",
                                "v_x max / (m/s)", "v_x avg / (m/s)", "kappa avg"};
  for (int comp = 1; comp <= 3; ++comp) {
    for (int mi = 0; mi < 6; ++mi) {
      md << "| " << (mi == 0 ? "Competitor-" + std::to_string(comp) : std::string()) << " | " << names[mi];
      for (int c = 1; c <= 3; ++c) {
        const CsvRow* r = find(runs.rows, comp, c, model);
        const calib::PaperCell* p = calib::paper_cell(comp, c, model);
        const calib::PaperCell* h = calib::paper_cell(comp, c, hd);
        std::optional<double> sim;
        double pv = 0, hv = 0;
        switch (mi) {
          case 0:
            sim = r->ttl_s;
            pv = p->ttl_s;
            hv = h->ttl_s;
            break;
          case 1:
            sim = r->lct_s;
            pv = p->lct_s;
            hv = h->lct_s;
            break;
          case 2:
            sim = r->sy_m;
            pv = p->sy_m;
            hv = h->sy_m;
            break;
          case 3:
            sim = r->vx_max_mps;
            pv = p->vx_max_mps;
            hv = h->vx_max_mps;
            break;
          case 4:
            sim = r->vx_avg_mps;
            pv = p->vx_avg_mps;
            hv = h->vx_avg_mps;
            break;
          default:
            sim = r->kappa_avg;
            pv = p->kappa_avg;
            hv = h->kappa_avg;
            break;
        }
        bool k = false;
        const double e = rel(sim, pv, &k);
        const std::string es =
            mi == 2 ? ((sim && !std::isnan(pv)) ? fmt("%+.2f m", *sim - pv) : "n/a") : (k ? pct(e) : "n/a");
        md << " | " << paper2(hv) << " / " << paper2(pv) << " / **" << opt2(sim) << "** (" << es << ")";
      }
      md << " |\n";
    }
  }
  md << "\n";
  return md.str();
}

std::string ts_section(const Runs& runs) {
  std::ostringstream md;
  md << "## Trajectory similarity between the models\n\n";
  md << "TS (Eq. 40-41; LCSS on (X, Y) at 10 Hz, eps 0.5 m) of each simulated HLM-A lane change "
        "against HLM-B's in the same case and against the same competitor. The paper's Table VI "
        "gives TS of HLM against HD (0.68-1.00); the human trajectories are not published, so this "
        "shows how far apart the two models drive.\n\n";
  md << "| competitor | Case 1 | Case 2 | Case 3 |\n|---|---|---|---|\n";
  double ts_sum = 0;
  int ts_n = 0;
  for (int comp = 1; comp <= 3; ++comp) {
    md << "| Competitor-" << comp;
    for (int c = 1; c <= 3; ++c) {
      const double ts = ts_of(runs.dir, {ScenarioSet::kInteraction, c, comp, "HLM-A"},
                              {ScenarioSet::kInteraction, c, comp, "HLM-B"});
      md << " | " << (std::isnan(ts) ? std::string("n/a") : fmt("%.2f", ts));
      if (!std::isnan(ts)) {
        ts_sum += ts;
        ++ts_n;
      }
    }
    md << " |\n";
  }
  md << "\nMean TS(HLM-A, HLM-B): " << (ts_n ? fmt("%.2f", ts_sum / ts_n) : std::string("n/a")) << ".\n\n";
  return md.str();
}

std::string findings_table(const std::vector<Finding>& fs) {
  std::ostringstream md;
  md << "## The paper's qualitative findings, one by one\n\n| # | finding | simulated | result "
        "|\n|---|---|---|---|\n";
  for (size_t i = 0; i < fs.size(); ++i) {
    md << "| " << i + 1 << " | " << fs[i].text << " | " << fs[i].seen << " | "
       << (fs[i].pass ? "PASS" : "FAIL") << " |\n";
  }
  return md.str();
}

// Where the targets fall short, and why (what the runs show).
std::string shortfalls(const std::vector<ModelSummary>& models) {
  std::ostringstream md;
  md << "\n## Where the targets fall short\n\n";
  bool short_any = false;
  for (const auto& s : models) {
    const std::pair<const char*, double> means[4] = {
        {"TTL", s.mean_ttl}, {"LCT", s.mean_lct}, {"v_x avg", s.mean_vx_avg}, {"kappa avg", s.mean_kappa}};
    for (const auto& t : means) {
      if (!(t.second <= kTargetMeanRel)) {
        md << "- " << s.model << ": mean " << t.first << " error " << pct(t.second) << " > 10 %.\n";
        short_any = true;
      }
    }
    if (!(s.max_sy_abs <= kTargetSy)) {
      md << "- " << s.model << ": SY off by more than 0.1 m in at least one cell.\n";
      short_any = true;
    }
    if (s.yield_ok != s.yield_cells) {
      md << "- " << s.model << ": the yielding pattern differs from the paper's in "
         << s.yield_cells - s.yield_ok << " of " << s.yield_cells << " cells.\n";
      short_any = true;
    }
  }
  if (!short_any) md << "None: every target is met.\n";
  md << "\nWhy the targets pull against each other: the paper's cost picks the lane change at once in "
        "every case (docs/model.md, \"Cost\"; the runs decide at t = 0.09 s). With the paper's jump of the "
        "near point the preview law steers hardest at once and crosses the line early (TTL 1.9-2.1 s against "
        "the paper's 3-4.3 s); hlad moves the near point along a minimum-jerk path instead (lc_path_time, "
        "fitted per model; docs/model.md, \"Lane-change path\"), which gives the paper's S-shaped TTL/LCT "
        "pairs. But a slower start keeps the host in its lane while it closes on the slow V3: with the 1.8 m "
        "car width the paper's figures (the line crossed at 3.2-4.2 s at nearly full speed) mean passing V3 "
        "about 0.2 m apart, which the decision's overlap margins (0.3 m sideways, 2 m along) do not allow, "
        "so the host brakes. TTL is bought with v_x avg, and kappa avg follows the speed. The kappa filter "
        "(tau_kappa, per model, fitted) moves kappa avg by about a point. docs/model.md, \"Calibration\", "
        "has the measurements.\n";
  return md.str();
}

std::string figures(const std::string& dir) {
  std::ostringstream md;
  md << "\n## Figures\n\n";
  const auto figs = pngs(dir);
  if (figs.empty()) md << "(no figures in " << dir << "/plots: run `hlad-sim plot --out " << dir << "`)\n";
  for (const auto& f : figs) md << "### " << f << "\n\n![" << f << "](plots/" << f << ")\n\n";
  return md.str();
}

std::string cell(const std::optional<double>& v) {
  return v ? fmt("%.2f", *v) : "--";
}

// Every run of both sets, as metrics.csv has it, with the yielding flag of its metrics.json.
std::string runs_table(const Runs& runs) {
  std::ostringstream md;
  md << "## The 36 runs\n\n";
  md << "Both sets for both models (docs/model.md, \"Scenarios\"; metrics as in \"Metrics\"); \"--\" where "
        "the host never crossed the lane line.\n\n";
  md << "| set | case | competitor | model | TTL / s | LCT / s | SY / m | v_x max / (m/s) | v_x avg / (m/s) "
        "| "
        "kappa avg | min gap / m | yielded |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs.rows) {
    ScenarioSet set = ScenarioSet::kConstantSpeed;
    const bool known_set = parse_set(r.set, &set);
    const std::optional<bool> y =
        known_set ? yielded(runs.dir, {set, r.case_no, r.competitor, r.model}) : std::nullopt;
    md << "| " << r.set << " | " << r.case_no << " | "
       << (r.competitor > 0 ? std::to_string(r.competitor) : "") << " | " << r.model << " | " << cell(r.ttl_s)
       << " | " << cell(r.lct_s) << " | " << cell(r.sy_m) << " | " << fmt("%.2f", r.vx_max_mps) << " | "
       << fmt("%.2f", r.vx_avg_mps) << " | " << fmt("%.2f", r.kappa_avg) << " | " << fmt("%.2f", r.min_gap_m)
       << " | " << (y ? (*y ? "yes" : "no") : "n/a") << " |\n";
  }
  md << "\n";
  return md.str();
}

}  // namespace

std::string build(const std::string& dir, const std::string& params_path, Report* out) {
  std::vector<CsvRow> rows;
  std::string err = read_metrics_csv(dir + "/metrics.csv", &rows);
  if (!err.empty()) return err;
  const Runs runs{dir, rows};
  err = check_rows(runs);
  if (!err.empty()) return err;
  const std::string cost = cost_form();
  for (const char* model : kModels) out->models.push_back(summarise(runs, model));
  const std::vector<Finding> fs = findings(runs);
  for (const auto& f : fs) out->findings_passed += f.pass ? 1 : 0;
  out->findings_total = static_cast<int>(fs.size());
  std::ostringstream sum;
  sum << summary_table(out->models, cost)
      << "Qualitative findings of the paper (Sec. V): " << out->findings_passed << " of "
      << out->findings_total << " PASS.\n";
  out->summary = sum.str();
  // The comparison with the paper, shared by report.md and results.md.
  std::ostringstream body;
  body << parameter_section(params_path, cost) << "## Summary\n\n" << out->summary << "\n";
  for (const char* model : kModels) body << cell_table(runs, model);
  body << ts_section(runs) << findings_table(fs) << shortfalls(out->models);

  std::ostringstream md;
  md << "# hlad: human-likeness report\n\n";
  md << "Generated by `hlad-sim report` from `" << dir << "/metrics.csv` and the runs in `" << dir
     << "/runs/` (embedded default: the firmware ECU cycle on the in-process loopback bus, the scenarios of "
        "docs/model.md, \"Scenarios\", the metrics of \"Metrics\"). The paper's figures: "
     << calib::kTableVCitation << ".\n\n";
  md << body.str() << figures(dir);
  out->markdown = md.str();

  std::ostringstream res;
  res << "# hlad: results\n\n";
  res << "Generated by `hlad-sim report` from the 36 runs of `hlad-sim tables` with the shipped parameters: "
         "`make run` writes it to `build/results/results.md`, `make results` refreshes this file, and the "
         "ctest `test_report` fails when the two differ. The runs: the embedded default (the firmware ECU "
         "cycle on the in-process loopback bus). The paper's figures: "
      << calib::kTableVCitation << ". The figures of the runs: `make run`, `build/results/plots/`.\n\n";
  res << runs_table(runs) << body.str();
  out->results = res.str();
  return "";
}

}  // namespace hlad::sim::report
