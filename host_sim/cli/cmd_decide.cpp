// hlad-sim decide: one lane-change game of the firmware (fixed point, run to completion) for a
// hand-given situation; prints exactly one line
//   hv_alpha=<-1|0|1> hv_ax=<m/s^2> nv_ax=<m/s^2> solution=<nash|security|none> hv_cost=<..> nv_cost=<..>
// Omitted vehicles are absent (no NV: nv_ax=0 nv_cost=0). The host's lane is the one its Y lies in;
// the game considers the lane change that stays on the road (left first), as the Decider does.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "firmware/decision/decision.hpp"
#include "host_sim/cli/args.hpp"

namespace hlad::sim {
namespace {

namespace dec = hlad::decision;

dec::GameSolver g_solver;  // large: static storage, as in the firmware

void usage(FILE* out) {
  std::fprintf(out,
               "usage: hlad-sim decide --model HLM-A|HLM-B --host X,Y,V [--leader X,Y,V]\n"
               "                       [--neighbour X,Y,V] [--kappa-host K] [--kappa-neighbour K]\n"
               "  X, Y in m (ground frame, Y left), V in m/s (0..40); K in [0, 1] (default 0.5).\n"
               "  Runs the firmware's fixed-point game once and prints one line.\n");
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
                         0};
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

// The command line: the model, the vehicles given, the kappas.
struct DecideArgs {
  const char* model = nullptr;
  double host[3] = {}, leader[3] = {}, nv[3] = {};
  bool has_host = false, has_leader = false, has_nv = false;
  double k_host = 0.5, k_nv = 0.5;
};

// One flag and its value; 0 when taken, else the exit status (the message printed).
int take_flag(int argc, char** argv, int* i, DecideArgs* d) {
  const char* a = argv[*i];
  const bool known = std::strcmp(a, "--model") == 0 || std::strcmp(a, "--host") == 0 ||
                     std::strcmp(a, "--leader") == 0 || std::strcmp(a, "--neighbour") == 0 ||
                     std::strcmp(a, "--kappa-host") == 0 || std::strcmp(a, "--kappa-neighbour") == 0;
  if (!known) {
    cli::usage_error("decide", std::string("unknown argument '") + a + "'");
    usage(stderr);
    return cli::kUsage;
  }
  if (*i + 1 >= argc) return cli::usage_error("decide", std::string(a) + " needs a value");
  const char* v = argv[++*i];
  if (std::strcmp(a, "--model") == 0) {
    d->model = v;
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

// The game's situation; the vehicles' roles come from the firmware's own scene interpretation
// (interpret_scene), as in the ECU cycle: a target-lane vehicle entirely ahead is the target-lane
// leader, not the NV. False when the host is not on the road.
bool situation_of(const DecideArgs& d, const dec::Params& p, dec::Situation* s) {
  *s = dec::Situation{};
  s->host = obs(d.host, d.k_host);
  const int lane = dec::lane_of(p, s->host.y);
  if (lane < 0) return false;
  dec::VehicleObs objects[dec::kMaxObjects] = {};
  if (d.has_leader) objects[0] = obs(d.leader, 0.5);
  if (d.has_nv) objects[1] = obs(d.nv, d.k_nv);
  const vehicle::State ego{s->host.v_x, s->host.yaw, s->host.x, s->host.y};
  const dec::Scene scene = dec::interpret_scene(p, ego, lane, objects);
  s->y_lane = dec::lane_centre(p, lane);
  s->alpha_side = lane + 1 < p.lanes.count ? int8_t{-1} : (lane > 0 ? int8_t{1} : int8_t{0});
  const dec::SideScene& side = s->alpha_side < 0 ? scene.left : scene.right;
  const auto pick = [&](int index) { return index >= 0 ? objects[index] : dec::VehicleObs{}; };
  s->leader = pick(scene.leader_index);
  s->neighbour = s->alpha_side != 0 ? pick(side.nv_index) : dec::VehicleObs{};
  s->nv_leader = s->alpha_side != 0 ? pick(side.nv_leader_index) : dec::VehicleObs{};
  s->alpha_fixed = false;
  s->fixed_alpha = 0;
  return true;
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
  if (d.model == nullptr) return cli::usage_error("decide", "--model is required (HLM-A or HLM-B)");
  const params::Model* m = nullptr;
  for (const auto* c : params::kModels) {
    if (std::strcmp(c->name, d.model) == 0) m = c;
  }
  if (m == nullptr) return bad("--model", d.model, "HLM-A or HLM-B");
  if (!d.has_host) return cli::usage_error("decide", "--host X,Y,V is required");
  // The firmware's parameters are folded at compile time; pick the matching set.
  static constexpr dec::Params kA = dec::make_params(params::kHlmA);
  static constexpr dec::Params kB = dec::make_params(params::kHlmB);
  const dec::Params& p = (m == &params::kHlmA) ? kA : kB;
  dec::Situation s;
  if (!situation_of(d, p, &s)) {
    char msg[80];
    std::snprintf(msg, sizeof msg, "the host's Y %.2f is not on the road", d.host[1]);
    return cli::usage_error("decide", msg);
  }
  g_solver.configure(p);
  const dec::GameResult& r = g_solver.solve(s);
  std::printf("hv_alpha=%d hv_ax=%.1f nv_ax=%.1f solution=%s hv_cost=%.3f nv_cost=%.3f\n", r.alpha,
              r.hv_ax.to_double(), r.nv_ax.to_double(), kind_name(r.kind), r.hv_cost.to_double(),
              r.nv_cost.to_double());
  return 0;
}

}  // namespace hlad::sim
