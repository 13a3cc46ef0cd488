// hlad-sim decide: the firmware's lane-change decision (fixed point, one solve run to completion).
//
// One situation given by hand; prints exactly one line
//   hv_alpha=<-1|0|1> hv_ax=<m/s^2> nv_ax=<m/s^2> solution=<nash|security|none> hv_cost=<..>
//   nv_cost=<..> reason=<0|1> room=<0|1>
// Omitted vehicles are absent (no NV: nv_ax=0 nv_cost=0). The host's lane is the one its Y lies in;
// the game considers the lane change that stays on the road (left first), as the Decider does.
//
// --sweep: the decision map (host_sim/experiments/decision_map.hpp): the standard maps of the
// docs for both models (or --model), or one map of two swept variables over a base scene given by
// flags; CSV and gnuplot heat maps in --out DIR.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "firmware/decision/decision.hpp"
#include "host_sim/cli/args.hpp"
#include "host_sim/experiments/decision_map.hpp"

namespace hlad::sim {
namespace {

namespace dec = hlad::decision;

dec::GameSolver g_solver;  // large: static storage, as in the firmware

void usage(FILE* out) {
  std::fprintf(out,
               "usage: hlad-sim decide --model HLM-A|HLM-B --host X,Y,V [--leader X,Y,V]\n"
               "                       [--neighbour X,Y,V] [--kappa-host K] [--kappa-neighbour K]\n"
               "  X, Y in m (ground frame, Y left), V in m/s (0..40); K in [0, 1] (default 0.5).\n"
               "  Runs the firmware's fixed-point game once and prints one line.\n"
               "\n"
               "       hlad-sim decide --sweep [VAR=LO:HI:STEP,VAR=LO:HI:STEP] --out DIR [--model M]\n"
               "                       [--host-speed V] [--leader-gap G] [--leader-speed V] [--nv-gap G]\n"
               "                       [--nv-dv DV] [--kappa-host K] [--kappa-neighbour K]\n"
               "                       [--no-leader] [--no-neighbour] [--no-png]\n"
               "  The decision map: host in the right lane at X = 0, leader ahead in its lane, NV behind\n"
               "  in the left lane; gaps are bumper gaps in m, DV = v_NV - v_host. Without VAR=...: the\n"
               "  maps of the docs (docs/model.md, \"Decision rules\"), both models unless --model.\n"
               "  VAR: leader-gap leader-speed nv-gap nv-dv nv-kappa host-speed (first: x axis).\n"
               "  Writes DIR/decision_<model>_<map>.csv/.png and DIR/decision_map.csv.\n");
}

// "X,Y,V" -> three numbers.
bool parse_xyv(const char* s, double v[3]) {
  char buf[128];
  if (s == nullptr || std::strlen(s) >= sizeof buf) return false;
  std::strcpy(buf, s);
  int n = 0;
  char* start = buf;
  for (char* p = buf;; ++p) {
    if (*p == ',' || *p == '\0') {
      const bool last = *p == '\0';
      *p = '\0';
      if (n >= 3 || !cli::parse_double(start, &v[n])) return false;
      ++n;
      start = p + 1;
      if (last) break;
    }
  }
  return n == 3;
}

int bad(const char* flag, const char* value, const char* what) {
  std::fprintf(stderr, "hlad-sim decide: bad value for %s: '%s' (%s)\n", flag, value ? value : "", what);
  return 2;
}

dec::VehicleObs obs(const double v[3], double kappa) {
  return dec::VehicleObs{true,
                         Meters::from_double(v[0]),
                         Meters::from_double(v[1]),
                         MetersPerSecond::from_double(v[2]),
                         Radians::zero(),
                         Q16::from_double(kappa),
                         Meters::from_double(params::kVehicle.length),
                         Meters::from_double(params::kVehicle.width),
                         0,
                         MetersPerSecond::zero()};
}

const char* kind_name(dec::SolutionKind k) {
  switch (k) {
    case dec::SolutionKind::kNash:
      return "nash";
    case dec::SolutionKind::kSecurity:
      return "security";
    default:
      return "none";
  }
}

// The command line: the model, the vehicles given, the kappas; the sweep's flags.
struct DecideArgs {
  const char* model = nullptr;
  double host[3] = {}, leader[3] = {}, nv[3] = {};
  bool has_host = false, has_leader = false, has_nv = false;
  double k_host = 0.5, k_nv = 0.5;
  bool sweep = false, png = true;
  std::string sweep_axes, out;
  MapScene scene;
};

bool is_flag(const char* a, const char* const* names) {
  for (const char* const* n = names; *n != nullptr; ++n) {
    if (std::strcmp(a, *n) == 0) return true;
  }
  return false;
}

// A map flag with a number: the base scene of --sweep.
int take_scene_number(const char* a, const char* v, DecideArgs* d) {
  struct Field {
    const char* flag;
    double* dst;
    double lo, hi;
  };
  MapScene& s = d->scene;
  const Field fields[] = {{"--host-speed", &s.host_speed, 0.0, 40.0},
                          {"--leader-gap", &s.leader_gap, -4.5, 500.0},
                          {"--leader-speed", &s.leader_speed, 0.0, 40.0},
                          {"--nv-gap", &s.nv_gap, -4.5, 500.0},
                          {"--nv-dv", &s.nv_dv, -40.0, 40.0}};
  for (const Field& f : fields) {
    if (std::strcmp(a, f.flag) != 0) continue;
    double x = 0;
    if (!cli::parse_double(v, &x) || x < f.lo || x > f.hi) {
      char what[64];
      std::snprintf(what, sizeof what, "a number in [%g, %g]", f.lo, f.hi);
      return bad(a, v, what);
    }
    *f.dst = x;
    return 0;
  }
  return -1;
}

// One flag and its value; 0 when taken, else the exit status (the message printed).
int take_flag(int argc, char** argv, int* i, DecideArgs* d) {
  static const char* const kSwitches[] = {"--no-leader", "--no-neighbour", "--no-png", nullptr};
  static const char* const kValued[] = {
      "--model",           "--host",  "--leader",     "--neighbour",  "--kappa-host",
      "--kappa-neighbour", "--out",   "--host-speed", "--leader-gap", "--leader-speed",
      "--nv-gap",          "--nv-dv", nullptr};
  const char* a = argv[*i];
  if (std::strcmp(a, "--sweep") == 0) {
    d->sweep = true;
    if (*i + 1 < argc && argv[*i + 1][0] != '-') d->sweep_axes = argv[++*i];
    return 0;
  }
  if (is_flag(a, kSwitches)) {
    if (std::strcmp(a, "--no-leader") == 0) d->scene.leader = false;
    if (std::strcmp(a, "--no-neighbour") == 0) d->scene.nv = false;
    if (std::strcmp(a, "--no-png") == 0) d->png = false;
    return 0;
  }
  if (!is_flag(a, kValued)) {
    cli::usage_error("decide", std::string("unknown argument '") + a + "'");
    usage(stderr);
    return cli::kUsage;
  }
  if (*i + 1 >= argc) return cli::usage_error("decide", std::string(a) + " needs a value");
  const char* v = argv[++*i];
  const int scene_rc = take_scene_number(a, v, d);
  if (scene_rc >= 0) return scene_rc;
  if (std::strcmp(a, "--model") == 0) {
    d->model = v;
  } else if (std::strcmp(a, "--out") == 0) {
    d->out = v;
  } else if (std::strcmp(a, "--kappa-host") == 0 || std::strcmp(a, "--kappa-neighbour") == 0) {
    double k = 0;
    if (!cli::parse_double(v, &k) || k < 0.0 || k > 1.0) return bad(a, v, "a number in [0, 1]");
    (std::strcmp(a, "--kappa-host") == 0 ? d->k_host : d->k_nv) = k;
  } else {
    double* dst =
        std::strcmp(a, "--host") == 0 ? d->host : (std::strcmp(a, "--leader") == 0 ? d->leader : d->nv);
    if (!parse_xyv(v, dst)) return bad(a, v, "X,Y,V: three numbers separated by commas");
    if (dst[2] < 0.0 || dst[2] > params::kVehicle.v_phys_max) return bad(a, v, "V in [0, 40] m/s");
    if (std::fabs(dst[0]) > 30000.0 || std::fabs(dst[1]) > 1000.0) return bad(a, v, "X, Y out of range");
    (dst == d->host ? d->has_host : (dst == d->leader ? d->has_leader : d->has_nv)) = true;
  }
  return 0;
}

// "VAR=LO:HI:STEP" -> an axis.
bool parse_axis(const std::string& text, MapAxis* out) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || !parse_map_var(text.substr(0, eq), &out->var)) return false;
  const std::string rest = text.substr(eq + 1);
  const size_t c1 = rest.find(':');
  const size_t c2 = c1 == std::string::npos ? c1 : rest.find(':', c1 + 1);
  if (c2 == std::string::npos) return false;
  return cli::parse_double(rest.substr(0, c1), &out->lo) &&
         cli::parse_double(rest.substr(c1 + 1, c2 - c1 - 1), &out->hi) &&
         cli::parse_double(rest.substr(c2 + 1), &out->step) && out->step > 0.0 && out->hi >= out->lo &&
         out->count() <= 2000;
}

int run_sweep(const DecideArgs& d, const params::Model* model) {
  if (d.out.empty()) return cli::usage_error("decide", "--sweep needs --out DIR");
  std::vector<MapSpec> specs;
  if (d.sweep_axes.empty()) {
    specs = standard_maps();
  } else {
    const size_t comma = d.sweep_axes.find(',');
    MapSpec spec{"sweep", "", d.scene, {}, {}};
    spec.base.nv_kappa = d.k_nv;
    spec.base.host_kappa = d.k_host;
    if (comma == std::string::npos || !parse_axis(d.sweep_axes.substr(0, comma), &spec.x) ||
        !parse_axis(d.sweep_axes.substr(comma + 1), &spec.y) || spec.x.var == spec.y.var) {
      return bad("--sweep", d.sweep_axes.c_str(),
                 "VAR=LO:HI:STEP,VAR=LO:HI:STEP with two different variables, at most 2000 steps each");
    }
    spec.name = std::string(map_var_name(spec.x.var)) + "_" + map_var_name(spec.y.var);
    spec.title = spec.name;
    specs.push_back(spec);
  }
  std::vector<const params::Model*> models;
  for (const auto* m : params::kModels) {
    if (model == nullptr || m == model) models.push_back(m);
  }
  std::string err;
  const long cells = write_decision_maps(specs, models, d.out, d.png, &err);
  if (cells < 0) {
    std::fprintf(stderr, "hlad-sim decide: %s\n", err.c_str());
    return 1;
  }
  std::printf("decision map: %ld scenes (%zu maps x %zu models) in %s\n", cells, specs.size(), models.size(),
              d.out.c_str());
  return 0;
}

}  // namespace

int cmd_decide(int argc, char** argv) {
  DecideArgs d;
  for (int i = 1; i < argc; ++i) {
    if (cli::is_help(argv[i])) {
      usage(stdout);
      return 0;
    }
    const int rc = take_flag(argc, argv, &i, &d);
    if (rc != 0) return rc;
  }
  const params::Model* m = nullptr;
  if (d.model != nullptr) {
    for (const auto* c : params::kModels) {
      if (std::strcmp(c->name, d.model) == 0) m = c;
    }
    if (m == nullptr) return bad("--model", d.model, "HLM-A or HLM-B");
  }
  if (d.sweep) return run_sweep(d, m);
  if (d.model == nullptr) return cli::usage_error("decide", "--model is required (HLM-A or HLM-B)");
  if (!d.has_host) return cli::usage_error("decide", "--host X,Y,V is required");
  // The firmware's parameters are folded at compile time; pick the matching set.
  static constexpr dec::Params kA = dec::make_params(params::kHlmA);
  static constexpr dec::Params kB = dec::make_params(params::kHlmB);
  const dec::Params& p = (m == &params::kHlmA) ? kA : kB;
  dec::VehicleObs objects[dec::kMaxObjects] = {};
  if (d.has_leader) objects[0] = obs(d.leader, 0.5);
  if (d.has_nv) objects[1] = obs(d.nv, d.k_nv);
  dec::Situation s;
  if (!free_choice_situation(p, obs(d.host, d.k_host), objects, &s)) {
    char msg[80];
    std::snprintf(msg, sizeof msg, "the host's Y %.2f is not on the road", d.host[1]);
    return cli::usage_error("decide", msg);
  }
  g_solver.configure(p);
  const dec::GameResult& r = g_solver.solve(s);
  std::printf("hv_alpha=%d hv_ax=%.1f nv_ax=%.1f solution=%s hv_cost=%.3f nv_cost=%.3f reason=%d room=%d\n",
              r.alpha, r.hv_ax.to_double(), r.nv_ax.to_double(), kind_name(r.kind), r.hv_cost.to_double(),
              r.nv_cost.to_double(), r.reason ? 1 : 0, r.room ? 1 : 0);
  return 0;
}

}  // namespace hlad::sim
