// Calibration against the paper's Table V (docs/model.md, "Calibration"): run-time parameter sets,
// the error, NLopt.
#include "host_sim/experiments/calibrate.hpp"

#include "host_sim/loop/ecu_link_embedded.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <random>

#include <nlopt.h>

#include "firmware/decision/decision.hpp"
#include "hal/loopback/loopback.hpp"
#include "tools/gen/params_file.hpp"

namespace hlad::sim::calib {

const PaperCell* paper_cell(int competitor, int case_no, const std::string& driver) {
  for (const auto& c : kTableV) {
    if (c.competitor == competitor && c.case_no == case_no && driver == c.driver) return &c;
  }
  return nullptr;
}

std::string human_of(const std::string& model) {
  return model.size() > 4 && model.compare(0, 4, "HLM-") == 0 ? "HD-" + model.substr(4) : model;
}

bool paper_yields(const std::string& model, int competitor, int case_no) {
  return model == "HLM-A" && case_no == 3 && (competitor == 1 || competitor == 2);
}

bool shipped_model(const std::string& model, ModelSet* out) {
  for (const auto* m : params::kModels) {
    if (model == m->name) {
      out->name = model;
      out->m = *m;
      return true;
    }
  }
  return false;
}

std::string config_of(const ModelSet& s, ecu::Config* out) {
  switch (ecu::check_config(s.m)) {
    case ecu::ConfigCheck::kOk:
      break;
    case ecu::ConfigCheck::kDecision:
      return "APF/cost parameters out of the decision's supported range";
    case ecu::ConfigCheck::kSteering:
      return "the steering refuses the parameter set (preview/lag times, gain box)";
    case ecu::ConfigCheck::kAggressiveness:
      return "tau_kappa must be positive";
    case ecu::ConfigCheck::kLanePath:
      return "lc_path_time must be >= 0, lc_path_lead in [0, 3] s, lc_feedforward in [0, 4]";
  }
  *out = ecu::make_config(s.m);
  out->model_name = s.m.name;
  return "";
}

std::unique_ptr<EcuLink> make_config_link(const ecu::Config& c) {
  return std::make_unique<EmbeddedLink>(c);
}

std::vector<CaseResult> run_interaction_set(const ModelSet& s, int jobs) {
  std::vector<ScenarioId> ids;
  for (int comp = 1; comp <= 3; ++comp) {
    for (int c = 1; c <= 3; ++c) ids.push_back({ScenarioSet::kInteraction, c, comp, s.name});
  }
  ecu::Config cfg{};
  const std::string why = config_of(s, &cfg);
  if (!why.empty()) {
    std::vector<CaseResult> out(ids.size());
    for (size_t i = 0; i < ids.size(); ++i) {
      out[i].id = ids[i];
      out[i].error = why;
    }
    return out;
  }
  return run_cases(
      ids, jobs, [&cfg]() { return make_config_link(cfg); }, "", false);
}

int anchor_violations(const ecu::Config& c) {
  const decision::Params& p = c.decision;
  const double len = params::kVehicle.length;
  auto car = [](double x, double y, double v, double k) {
    decision::VehicleObs o{};
    o.valid = true;
    o.x = Meters::from_double(x);
    o.y = Meters::from_double(y);
    o.v_x = MetersPerSecond::from_double(v);
    o.yaw = Radians::zero();
    o.kappa = Q16::from_double(k);
    o.length = Meters::from_double(params::kVehicle.length);
    o.width = Meters::from_double(params::kVehicle.width);
    o.track_id = 1;
    return o;
  };
  // Host in the right lane's centre at 12 m/s, the neighbour in the left lane's centre (docs/model.md,
  // "Scenarios").
  const double yh = params::kRoad.right_lane_centre, yn = params::kRoad.left_lane_centre;
  auto fires = [&](double dx, double k) {
    return decision::apf_risk(p, car(0.0, yh, 12.0, 0.5), car(dx, yn, 12.0, k)) > p.apf_y_sf;
  };
  int bad = 0;
  // The decision's own design anchors in case 3's geometry (10 m behind, equal speed; the
  // parameter file's APF comments, tests/decision): HLM-A fires for an assertive neighbour
  // (kappa 0.6 and up) and not for kappa 0.4, HLM-B not up to kappa 0.7.
  const std::string model = c.model_name ? c.model_name : "";
  if (model == "HLM-A") {
    if (!fires(-10.0, 0.6)) ++bad;
    if (!fires(-10.0, 0.8)) ++bad;
    if (fires(-10.0, 0.4)) ++bad;
    const bool closing =
        decision::apf_risk(p, car(0.0, yh, 12.0, 0.5), car(-10.0, yn, 14.0, 0.4)) > p.apf_y_sf;
    if (!closing) ++bad;  // 2 m/s closing at 10 m: fires for kappa 0.4 (Eq. 24)
  } else if (model == "HLM-B") {
    if (fires(-10.0, 0.7)) ++bad;
  }
  for (int ki = 0; ki <= 10; ++ki) {
    const double k = 0.1 * ki;
    if (fires(-20.0, k)) ++bad;  // 20 m behind: never
    if (!fires(0.0, k)) ++bad;   // directly alongside: always
    if (ki < 2) continue;
    for (int j = -3; j <= 3; ++j) {  // within one car length, kappa 0.2..1
      if (!fires(len * j / 3.0, k)) ++bad;
    }
  }
  return bad;
}

// ---- error against Table V ----
namespace {

double rel(double sim, double paper) {
  return std::fabs(sim - paper) / std::fabs(paper);
}

// Weights of the objective: the model's HLM column is the target; the HD column pulls with a
// quarter weight (the paper's claim is HLM ~ HD); SY counts beyond a 0.05 m dead band per 0.1 m
// (the target is "within 0.1 m"); a collision or a yielding pattern unlike the paper's costs as
// much as a 100 % error in two metrics.
constexpr double kWeightHd = 0.25;
constexpr double kSyDeadBand = 0.05;
constexpr double kPenaltyCollision = 2.0;
constexpr double kPenaltyYield = 2.0;
constexpr double kPenaltyAnchor = 10.0;
constexpr double kTargetMean =
    0.10;  // docs/model.md, "Calibration": mean relative error per metric and model
constexpr double kWeightTarget = 3.0;

}  // namespace

namespace {

// A cell's errors against the paper's HLM column. TTL, LCT: a value where the paper has one (100 %
// if the sim has none); skipped where the paper writes "--" (the crossing itself is judged by the
// yielding pattern).
CellError cell_error(const Metrics& m, const PaperCell& p) {
  CellError e;
  auto opt_err = [&](const std::optional<double>& sim, double paper, double* out) {
    if (std::isnan(paper)) {
      *out = NAN;
      return;
    }
    if (!sim) {
      e.crossed_mismatch = true;
      *out = 1.0;
      return;
    }
    *out = rel(*sim, paper);
  };
  opt_err(m.ttl_s, p.ttl_s, &e.ttl);
  opt_err(m.lct_s, p.lct_s, &e.lct);
  e.vx_avg = rel(m.vx_avg_mps, p.vx_avg_mps);
  e.kappa = rel(m.kappa_avg, p.kappa_avg);
  e.sy_abs = (m.sy_m && !std::isnan(p.sy_m)) ? std::fabs(*m.sy_m - p.sy_m) : NAN;
  e.collision = m.min_gap_m <= 0.0;
  return e;
}

// The HD column's terms, at a quarter weight.
void add_hd_terms(const Metrics& m, const PaperCell& h, double* obj) {
  if (m.ttl_s && !std::isnan(h.ttl_s)) *obj += kWeightHd * rel(*m.ttl_s, h.ttl_s);
  if (m.lct_s && !std::isnan(h.lct_s)) *obj += kWeightHd * rel(*m.lct_s, h.lct_s);
  *obj += kWeightHd * (rel(m.vx_avg_mps, h.vx_avg_mps) + rel(m.kappa_avg, h.kappa_avg));
}

}  // namespace

ErrorSummary table_v_error(const std::string& model, const std::vector<CaseResult>& runs) {
  ErrorSummary s;
  const std::string hd = human_of(model);
  double sum[4] = {0, 0, 0, 0};
  int n[4] = {0, 0, 0, 0};
  double obj = 0.0;
  int cells = 0;
  for (const auto& r : runs) {
    if (r.id.set != ScenarioSet::kInteraction || r.id.model != model) continue;
    const PaperCell* p = paper_cell(r.id.competitor, r.id.case_no, model);
    const PaperCell* h = paper_cell(r.id.competitor, r.id.case_no, hd);
    if (!p) continue;
    ++cells;
    if (!r.error.empty()) {
      CellError failed;
      failed.competitor = r.id.competitor;
      failed.case_no = r.id.case_no;
      s.cells.push_back(failed);
      obj += 10.0;
      continue;
    }
    const Metrics& m = r.metrics;
    CellError e = cell_error(m, *p);
    e.competitor = r.id.competitor;
    e.case_no = r.id.case_no;
    const double es[4] = {e.ttl, e.lct, e.vx_avg, e.kappa};
    for (int i = 0; i < 4; ++i) {
      if (!std::isnan(es[i])) {
        sum[i] += es[i];
        ++n[i];
        obj += es[i];
      }
    }
    if (!std::isnan(e.sy_abs)) {
      s.max_sy_abs = std::max(s.max_sy_abs, e.sy_abs);
      obj += std::max(0.0, e.sy_abs - kSyDeadBand) / 0.1;
    }
    if (h) add_hd_terms(m, *h, &obj);
    if (e.collision) {
      ++s.collisions;
      obj += kPenaltyCollision;
    }
    if (m.yielded != paper_yields(model, r.id.competitor, r.id.case_no)) {
      ++s.yield_mismatches;
      obj += kPenaltyYield;
    }
    s.cells.push_back(e);
  }
  s.mean_ttl = n[0] ? sum[0] / n[0] : NAN;
  s.mean_lct = n[1] ? sum[1] / n[1] : NAN;
  s.mean_vx_avg = n[2] ? sum[2] / n[2] : NAN;
  s.mean_kappa = n[3] ? sum[3] / n[3] : NAN;
  s.objective = cells ? obj / cells : 1e9;
  // The targets are per metric (each mean <= 10 %, docs/model.md, "Calibration"): a mean beyond
  // the target costs extra, so the fit spreads the error instead of buying a small sum with one
  // metric far off.
  for (double mean : {s.mean_ttl, s.mean_lct, s.mean_vx_avg, s.mean_kappa}) {
    if (!std::isnan(mean)) s.objective += kWeightTarget * std::max(0.0, mean - kTargetMean);
  }
  return s;
}

// ---- knobs ----
namespace {

struct Field {
  const char* name;
  double params::Model::*member;
};
#define HLAD_FIELD(f) \
  { #f, &params::Model::f }
const Field kFields[] = {
    HLAD_FIELD(tau_N),        HLAD_FIELD(tau_F),          HLAD_FIELD(tau_d),        HLAD_FIELD(vartheta),
    HLAD_FIELD(k_c),          HLAD_FIELD(apf_b_x),        HLAD_FIELD(apf_b_y),      HLAD_FIELD(apf_y_sf),
    HLAD_FIELD(apf_lambda0),  HLAD_FIELD(eta_1),          HLAD_FIELD(eta_2),        HLAD_FIELD(eta_3),
    HLAD_FIELD(W_A1_0),       HLAD_FIELD(W_A2_0),         HLAD_FIELD(W_A3_0),       HLAD_FIELD(W_Ath_0),
    HLAD_FIELD(W_A1_min),     HLAD_FIELD(W_A1_max),       HLAD_FIELD(W_A2_min),     HLAD_FIELD(W_A2_max),
    HLAD_FIELD(W_A3_min),     HLAD_FIELD(W_A3_max),       HLAD_FIELD(W_Ath_min),    HLAD_FIELD(W_Ath_max),
    HLAD_FIELD(W_P1_min),     HLAD_FIELD(W_P1_max),       HLAD_FIELD(W_P2_min),     HLAD_FIELD(W_P2_max),
    HLAD_FIELD(W_P3_min),     HLAD_FIELD(W_P3_max),       HLAD_FIELD(lc_path_time), HLAD_FIELD(tau_kappa),
    HLAD_FIELD(lc_path_lead), HLAD_FIELD(lc_feedforward),
};
#undef HLAD_FIELD

double* field(params::Model* m, const std::string& name) {
  for (const auto& f : kFields) {
    if (name == f.name) return &(m->*f.member);
  }
  return nullptr;
}

// The initial amygdala gains g_i = eta_i * W_Ai_0 (rad/m, rad/rad, s) are the knobs: Table IV's
// eta stay as the paper gives them, the weights follow (W = g / eta), and the weight bounds keep
// their ratios to W_Ai_0 (the +-5 % / +-15 % boxes of docs/model.md, "Steering: two-point preview and BELCM";
// W_Ath and W_P3 with W_A3_0).
const char* const kGainKnobs[] = {"g_1", "g_2", "g_3"};

}  // namespace

// Documented bounds of the fitted parameters (docs/model.md, "Calibration").
const std::vector<Knob>& knobs() {
  static const std::vector<Knob> k = {
      {"tau_N", 0.6, 2.0, false, "s; the paper's 0.6 s up to a 2 s near point (1.2 s measured stable)"},
      {"tau_F", 0.6, 3.0, false, "s; far point 0.6-3 s ahead (Salvucci & Gray: 1-3 s)"},
      {"tau_d", 0.1, 0.4, false, "s; neuromuscular lag, 0.1-0.4 s in driver-model literature"},
      {"g_1", 0.002, 0.008, true, "rad/m; eta_1*W_A1_0, 0.5x-2x the stable 0.004"},
      {"g_2", 0.1, 0.4, true, "rad/rad; eta_2*W_A2_0, 0.5x-2x the stable 0.2"},
      {"g_3", 0.1, 0.6, true, "s; eta_3*W_A3_0, 0.5x-2x the 0.2-0.3 s far-point damping"},
      {"vartheta", 0.02, 0.5, true,
       "-; normalisation of Gamma_e (model.md \"Cost\"), 0.2x-5x the 0.1 default"},
      {"k_c", 0.0, 4.0, false,
       "s^4/m^2; comfort weight (model.md \"Cost\"), 0 (paper) .. 4 (1 m/s^2 costs as 2 m/s below v_max at "
       "k_e 8)"},
      {"apf_b_x", 0.4, 1.5, false,
       "-; sigma_x = b_x e^kappa L; the trigger's anchors are checked per candidate"},
      {"apf_b_y", 2.0, 8.0, false,
       "-; sigma_y = b_y W of the order of the lane width (model.md \"Collision risk and trigger\")"},
      {"apf_y_sf", 0.3, 3.0, true, "-; Y_sf of Eq. 25 (lambda0 stays: only lambda0/Y_sf matters)"},
      {"lc_path_time", 0.0, 8.0, false,
       "s; near point's minimum-jerk path per lane width, 0 (the paper's step) .. 8 s"},
      {"tau_kappa", 0.05, 2.0, true, "s; the kappa filter (0.5 s to start from), 0.05 s (5 cycles) .. 2 s"},
      {"lc_path_lead", 0.0, 2.0, false,
       "s; how far ahead on the lane path the near point sees it, 0 .. 2 s (the near point's tau_N)"},
      {"lc_feedforward", 0.0, 1.5, false,
       "-; the lane path's steering feedforward L y''/v^2, 0 (the preview law alone) .. 1.5"},
  };
  return k;
}

double get_knob(const params::Model& m, const std::string& name) {
  if (name == "g_1") return m.eta_1 * m.W_A1_0;
  if (name == "g_2") return m.eta_2 * m.W_A2_0;
  if (name == "g_3") return m.eta_3 * m.W_A3_0;
  params::Model c = m;
  const double* f = field(&c, name);
  return f ? *f : NAN;
}

void set_knob(params::Model* m, const std::string& name, double v) {
  for (int i = 0; i < 3; ++i) {
    if (name != kGainKnobs[i]) continue;
    const std::string n = std::to_string(i + 1);
    const double eta = *field(m, "eta_" + n);
    double* w0 = field(m, "W_A" + n + "_0");
    const double old = *w0;
    const double w_new = v / eta;
    const double scale = old != 0.0 ? w_new / old : 1.0;
    *w0 = w_new;
    for (const char* b : {"_min", "_max"}) {
      *field(m, "W_A" + n + b) *= scale;
      *field(m, "W_P" + n + b) *= scale;
      if (i == 2) *field(m, std::string("W_Ath") + b) *= scale;
    }
    return;
  }
  double* f = field(m, name);
  if (f) *f = v;
}

// ---- the optimiser ----
namespace {

constexpr int kMaxProbes = 60;  // seeded probes around the start before the local search

double to_value(const Knob& k, double u) {
  u = std::clamp(u, 0.0, 1.0);
  if (k.log_scale && k.lo > 0.0) return std::exp(std::log(k.lo) + u * (std::log(k.hi) - std::log(k.lo)));
  return k.lo + u * (k.hi - k.lo);
}
double to_unit(const Knob& k, double v) {
  v = std::clamp(v, k.lo, k.hi);
  if (k.log_scale && k.lo > 0.0) return (std::log(v) - std::log(k.lo)) / (std::log(k.hi) - std::log(k.lo));
  return (v - k.lo) / (k.hi - k.lo);
}

struct Context {
  std::vector<Knob> active;  // the knobs being fitted
  const Options* opt;
  ModelSet base;
  const ModelFigures* partner = nullptr;
  int evals = 0;
  double best = 1e300;
  ErrorSummary best_summary;
  std::vector<double> best_u;
  std::chrono::steady_clock::time_point t0;
};

// 4 significant digits: what is evaluated is exactly what the file gets (short, readable values).
double round_sig(double v) {
  if (v == 0.0 || !std::isfinite(v)) return v;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return std::strtod(buf, nullptr);
}

ModelSet apply(const ModelSet& base, const double* u, const std::vector<Knob>& ks) {
  ModelSet s = base;
  for (size_t i = 0; i < ks.size(); ++i) {
    double v = round_sig(to_value(ks[i], u[i]));
    // The decision's knobs are Q16 in the firmware: a multiple of 2^-12 is exact there, so the
    // fixed-point game and its double reference (tests/reference) see the same number.
    const std::string n = ks[i].name;
    if (n == "vartheta" || n == "k_c" || n.rfind("apf_", 0) == 0) v = std::round(v * 4096.0) / 4096.0;
    set_knob(&s.m, ks[i].name, v);
  }
  for (const auto& f : kFields) {  // the weights and boxes the gains moved
    if (std::string(f.name).rfind("W_", 0) == 0 && s.m.*(f.member) != base.m.*(f.member)) {
      s.m.*(f.member) = round_sig(s.m.*(f.member));
    }
  }
  return s;
}

// partner: the other model's figures (nullptr: Table V alone).
ErrorSummary evaluate(const ModelSet& s, int jobs, const ModelFigures* partner) {
  ecu::Config cfg{};
  if (!config_of(s, &cfg).empty()) {
    ErrorSummary e;
    e.objective = kPenaltyAnchor * 2;
    return e;
  }
  if (!preview_order_holds(s.m)) {
    // No runs: a far point nearer than the near point inverts the two-point model; the penalty
    // grows with the inversion so that the search is led back into the feasible set.
    ErrorSummary e;
    e.objective = kPenaltyAnchor * 2 + (s.m.tau_N + kFarPointLead - s.m.tau_F);
    return e;
  }
  const int bad = anchor_violations(cfg);
  if (bad > 0) {
    ErrorSummary e;
    e.objective = kPenaltyAnchor + bad;  // no runs: the candidate breaks the trigger's anchors
    return e;
  }
  ErrorSummary e = table_v_error(s.name, run_interaction_set(s, jobs));
  if (partner != nullptr) {
    // What the tests check of the pair, with margins: a violation costs as a yielding mismatch
    // in a quarter of a cell and more with its depth (calib_properties.cpp).
    const ModelFigures mine = measure_model(s.m, true, jobs);
    e.properties = s.name == "HLM-B" ? check_pair(*partner, mine) : check_pair(mine, *partner);
    e.objective += e.properties.penalty;
  }
  return e;
}

double objective(unsigned n, const double* u, double* grad, void* data) {
  (void)grad;  // derivative-free
  auto* c = static_cast<Context*>(data);
  const ModelSet s = apply(c->base, u, c->active);
  const ErrorSummary e = evaluate(s, c->opt->jobs, c->partner);
  ++c->evals;
  if (e.objective < c->best) {
    c->best = e.objective;
    c->best_summary = e;
    c->best_u.assign(u, u + n);
  }
  if (c->opt->progress) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - c->t0).count();
    const ErrorSummary& b = c->best_summary;
    std::fprintf(stderr,
                 "calibrate %s: eval %d/%d  J %.4f  best %.4f (TTL %.1f%% LCT %.1f%% vx %.1f%% kappa "
                 "%.1f%% yield-mismatch %d, properties beyond the fit's bound %d, the test's %d)  %.0f s\n",
                 c->opt->model.c_str(), c->evals, c->opt->max_evals, e.objective, c->best, 100 * b.mean_ttl,
                 100 * b.mean_lct, 100 * b.mean_vx_avg, 100 * b.mean_kappa, b.yield_mismatches,
                 b.properties.fit_violations, b.properties.test_violations, t);
  }
  return e.objective;
}

}  // namespace

bool preview_order_holds(const params::Model& m) {
  return m.tau_F >= m.tau_N + kFarPointLead - 1e-9;
}

namespace {

// The start set (the file's, with o.start applied) and the knobs to fit; "" or what is wrong.
std::string prepare(const Options& o, ModelSet* start, std::vector<Knob>* ks) {
  const std::string why = start_set(o.model, o.start, start);
  if (!why.empty()) return why;
  for (const auto& name : o.only) {
    bool known = false;
    for (const auto& k : knobs()) known = known || name == k.name;
    if (!known) return "--only " + name + ": no such knob";
  }
  for (const auto& k : knobs()) {
    if (o.only.empty() || std::find(o.only.begin(), o.only.end(), k.name) != o.only.end()) ks->push_back(k);
  }
  return "";
}

// The file's values first (evaluated exactly: the fit never ends worse than the file), then seeded
// probes around them (each knob moved by N(0, 0.1) of its range), a fifth of the budget at most:
// the objective jumps where a decision flips, and a local method started on the wrong side of a
// flip stays there. The seed fixes the probes and NLopt's own random numbers.
void probe(const Options& o, std::vector<double>* u, Context* c) {
  const unsigned n = static_cast<unsigned>(u->size());
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> jitter(0.0, 0.1);
  const int total = std::max(0, o.max_evals);
  if (total > 0) objective(n, u->data(), nullptr, c);
  const int probes = std::min(kMaxProbes, total / 5);
  for (int k = 0; k < probes; ++k) {
    std::vector<double> p(n);
    for (unsigned i = 0; i < n; ++i) p[i] = std::clamp((*u)[i] + jitter(rng), 0.0, 1.0);
    objective(n, p.data(), nullptr, c);
  }
  if (!c->best_u.empty()) *u = c->best_u;
}

// Nelder-Mead (or BOBYQA) restarted from the best point with a shrinking simplex (a collapsed
// simplex is the method's usual failure in 11 dimensions): the budget is split over the rounds.
nlopt_result local_search(const Options& o, std::vector<double>* u, Context* c) {
  constexpr int kRestarts = 3;
  const double kStep[kRestarts] = {0.15, 0.08, 0.04};
  const unsigned n = static_cast<unsigned>(u->size());
  std::vector<double> lo(n, 0.0), hi(n, 1.0), step(n, 0.15);
  const int total = std::max(0, o.max_evals);
  nlopt_result res = NLOPT_SUCCESS;
  const int rounds_start = c->evals;
  for (int round = 0; round < kRestarts && c->evals < total && o.max_evals > 0; ++round) {
    const int left = total - c->evals;
    const int share = (total - rounds_start) / kRestarts;
    const int budget = round + 1 == kRestarts ? left : std::max(1, std::min(left, share));
    if (round > 0 && !c->best_u.empty()) *u = c->best_u;
    std::fill(step.begin(), step.end(), kStep[round]);
    nlopt_opt opt = nlopt_create(o.bobyqa ? NLOPT_LN_BOBYQA : NLOPT_LN_NELDERMEAD, n);
    nlopt_set_lower_bounds(opt, lo.data());
    nlopt_set_upper_bounds(opt, hi.data());
    nlopt_set_initial_step(opt, step.data());
    nlopt_set_min_objective(opt, objective, c);
    nlopt_set_maxeval(opt, budget);
    nlopt_set_xtol_abs1(opt, 1e-4);
    double fmin = 0.0;
    res = nlopt_optimize(opt, u->data(), &fmin);
    nlopt_destroy(opt);
  }
  return res;
}

std::string status_text(nlopt_result res) {
  switch (res) {
    case NLOPT_MAXEVAL_REACHED:
      return "evaluation budget reached";
    case NLOPT_XTOL_REACHED:
      return "converged (x tolerance)";
    case NLOPT_FTOL_REACHED:
      return "converged (f tolerance)";
    case NLOPT_SUCCESS:
      return "success";
    default:
      return "nlopt status " + std::to_string(static_cast<int>(res));
  }
}

}  // namespace

std::string start_set(const std::string& model, const std::vector<std::pair<std::string, double>>& start,
                      ModelSet* out) {
  if (!shipped_model(model, out)) return "--model " + model + ": no such parameter set";
  const params::Model file = out->m;
  for (const auto& kv : start) {
    if (std::isnan(get_knob(out->m, kv.first))) return "--set " + kv.first + ": no such knob or parameter";
    set_knob(&out->m, kv.first, kv.second);
  }
  for (const auto& f : kFields) {  // the weights and boxes a --set gain moved, rounded as a fit's are
    if (std::string(f.name).rfind("W_", 0) == 0 && out->m.*(f.member) != file.*(f.member)) {
      out->m.*(f.member) = round_sig(out->m.*(f.member));
    }
  }
  return "";
}

std::string partner_of(const std::string& model) {
  return model == "HLM-A" ? "HLM-B" : "HLM-A";
}

Result calibrate(const Options& o) {
  Result r;
  std::vector<Knob> ks;
  r.error = prepare(o, &r.before, &ks);
  if (!r.error.empty()) return r;
  ModelFigures partner;
  if (o.properties) {
    ModelSet other;
    r.error = start_set(partner_of(o.model), o.partner_start, &other);
    if (!r.error.empty()) return r;
    partner = measure_model(other.m, true, o.jobs);
  }
  const ModelFigures* pp = o.properties ? &partner : nullptr;
  const auto t0 = std::chrono::steady_clock::now();
  r.error_before = evaluate(r.before, o.jobs, pp);
  std::vector<double> u(ks.size());
  for (size_t i = 0; i < ks.size(); ++i) u[i] = to_unit(ks[i], get_knob(r.before.m, ks[i].name));
  nlopt_srand(o.seed);
  Context c;
  c.active = ks;
  c.opt = &o;
  c.base = r.before;
  c.partner = pp;
  c.t0 = t0;
  probe(o, &u, &c);
  r.nlopt_status = status_text(local_search(o, &u, &c));
  r.evals = c.evals;
  // The best point seen (Nelder-Mead returns it too; keep ours in case of a failure status).
  if (!c.best_u.empty() && c.best <= r.error_before.objective) {
    r.after = apply(r.before, c.best_u.data(), c.active);
    r.error_after = c.best_summary;
  } else {
    r.after = r.before;
    r.error_after = r.error_before;
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string params_file_path() {
#ifdef HLAD_PARAMS_FILE
  return HLAD_PARAMS_FILE;
#else
  return "firmware/params/hlad.params";
#endif
}

std::vector<std::string> calibration_note(const Options& o, const std::string& date) {
  std::string command = "hlad-sim calibrate --model " + o.model + " --seed " + std::to_string(o.seed) +
                        " --max-evals " + std::to_string(o.max_evals);
  if (o.bobyqa) command += " --bobyqa";
  for (const auto& kv : o.start) command += " --set " + kv.first + "=" + paramfile::format_value(kv.second);
  for (const auto& kv : o.partner_start)
    command += " --partner-set " + kv.first + "=" + paramfile::format_value(kv.second);
  if (!o.properties) command += " --no-properties";
  for (size_t i = 0; i < o.only.size(); ++i) command += (i == 0 ? " --only " : ",") + o.only[i];
  return {
      "# Calibration: the entries with the source \"calibrated\" were fitted to the paper's Table V by",
      "#   " + command + " --write  (on " + date + ");",
      "#   objective, knobs and bounds: docs/model.md, \"Calibration\". W_A1_0..W_A3_0 follow the fitted",
      "#   initial gains eta_i * W_Ai_0 (Table IV's eta kept); the weight box W_*_min/max scales with them.",
  };
}

bool write_fitted(const std::string& path, const Result& r, const Options& o, const std::string& date,
                  std::string* err) {
  paramfile::File f;
  if (!paramfile::load(path, &f, err)) return false;
  bool changed = false;
  // Every field the knobs touch (the gains move W_A*_0 and the weight bounds), and every field a
  // --set start moved away from the file (so `--set ... --max-evals 0 --write` writes that start).
  for (const auto& fd : kFields) {
    const double after = r.after.m.*(fd.member);
    const std::optional<double> in_file = f.value(r.after.name, fd.name);
    if (r.before.m.*(fd.member) == after && in_file &&
        paramfile::format_value(*in_file) == paramfile::format_value(after))
      continue;
    if (!paramfile::set_value(&f, r.after.name, fd.name, after, kCalibratedSource, err)) return false;
    changed = true;
  }
  if (!changed) return true;
  return paramfile::set_note(&f, r.after.name, "Calibration:", calibration_note(o, date), err) &&
         paramfile::save(f, err);
}

}  // namespace hlad::sim::calib
