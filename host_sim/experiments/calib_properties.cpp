// The properties a calibrated pair of sets must keep (docs/calibration.md, "What the tests require
// of a calibrated set"): measured on run-time sets, held to the tests' bounds less a margin.
#include "host_sim/experiments/calib_properties.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "firmware/steering/lane_path.hpp"
#include "firmware/steering/steering.hpp"
#include "firmware/vehicle/vehicle_model.hpp"
#include "host_sim/experiments/calibrate.hpp"
#include "host_sim/experiments/tables.hpp"
#include "host_sim/loop/ecu_link_embedded.hpp"
#include "host_sim/loop/simulation.hpp"
#include "host_sim/loop/world.hpp"
#include "host_sim/sumo/road.hpp"
#include "tests/reference/belcm_reference.hpp"

namespace hlad::sim::calib {

namespace {

constexpr double kDt = params::kControl.cycle_time;
constexpr double kW48 = 281474976710656.0;  // 2^48

double w48(int64_t v) {
  return static_cast<double>(v) / kW48;
}

constexpr params::Steering table_iv_rule() {
  params::Steering s = params::kSteering;
  s.learn_design = 0.0;
  return s;
}
constexpr params::Steering kTableIV = table_iv_rule();
const params::Steering& rule_of(int r) {
  return r == 0 ? params::kSteering : kTableIV;
}

// Host at y0, the lane centre switched to y1 after 2 s, 15 s after it; Y_N along `path`.
LaneChangeFigures lane_change(const steering::Params& p, double v, double y0, double y1,
                              steering::LanePathParams path) {
  steering::LateralController c(p);
  steering::LanePath near;
  near.configure(path);
  const vehicle::Model car;
  vehicle::State s{MetersPerSecond::from_double(v), Radians::zero(), Meters::zero(), Meters::from_double(y0)};
  const Period dt = Period::from_double(kDt);
  LaneChangeFigures r;
  const double sign = y1 > y0 ? 1.0 : -1.0;
  double entered = -1.0;
  for (int k = 0; k < 1700; ++k) {
    const double t = k * kDt;
    const bool after = t >= 2.0;
    const steering::Inputs in{s.y, s.yaw, s.v_x, near.step(Meters::from_double(after ? y1 : y0))};
    const steering::Outputs o = c.step(in);
    const vehicle::Control u{MetersPerSecond2::zero(), o.delta_f + near.feedforward(s.v_x)};  // as the ECU
    const double y = s.y.to_double();
    if (after) {
      r.a_lat = std::fmax(r.a_lat, std::fabs(s.v_x.to_double() * car.yaw_rate(s, u).to_double()));
      if (r.ttl < 0.0 && sign * (y - 0.5 * (y0 + y1)) >= 0.0) r.ttl = t - 2.0;
      r.overshoot = std::fmax(r.overshoot, sign * (y - y1));
      const bool in_band = std::fabs(y - y1) <= 0.1;
      if (in_band && entered < 0.0) entered = t - 2.0;
      if (!in_band) entered = -1.0;
    }
    s = car.step(s, u, dt);
  }
  r.settle = entered;
  return r;
}

// Every channel of `mask` at its largest reachable xi, the others at their smallest; W_Ath at its
// upper (bit 3) or lower bound (the envelope the learner may reach).
void start_at_corner(steering::Params* p, int mask) {
  for (int i = 0; i < steering::kChannels; ++i) {
    const bool hi = (mask & (1 << i)) != 0;
    p->g_A0[i] = hi ? p->g_A_max[i] : p->g_A_min[i];
    const int64_t lo_p = std::max(p->g_A0[i] - p->xi_max[i], p->g_P_min[i]);
    const int64_t hi_p = std::min(p->g_A0[i] - p->xi_min[i], p->g_P_max[i]);
    p->g_P0[i] = hi ? lo_p : hi_p;
  }
  p->w_th0 = (mask & 8) != 0 ? p->w_th_max : p->w_th_min;
}

// Deterministic noise for the recorded sequences (xorshift, Box-Muller).
struct Noise {
  uint64_t s = 0x9E3779B97F4A7C15ULL;
  double uniform() {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return static_cast<double>(s >> 11) / 9007199254740992.0;
  }
  double gauss() {
    const double u1 = uniform() + 1e-12;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * uniform());
  }
};

struct Recorded {
  double y, yaw, v, y_target;
};
constexpr int kRecordSteps = 3000;

steering::Inputs to_inputs(const Recorded& s) {
  return steering::Inputs{Meters::from_double(s.y), Radians::from_double(s.yaw),
                          MetersPerSecond::from_double(s.v), Meters::from_double(s.y_target)};
}

// The double plant under the double controller through a left and a right lane change with
// measurement noise; `offset` misaligns the plant's steering. Then the fixed step and the double
// step on the same quantised inputs: the worst differences into f (rule r).
void fixed_against_double(const params::Model& m, int r, double v0, double offset, ModelFigures* f) {
  static Recorded seq[kRecordSteps];
  {
    reference::BelcmReference ctl(reference::belcm_ref_params(m, rule_of(r)));
    reference::KinematicPlantRef plant;
    plant.v = v0;
    plant.y = -3.0;
    plant.steer_offset = offset;
    Noise n;
    for (int k = 0; k < kRecordSteps; ++k) {
      const double t = k * kDt;
      const double target = (t >= 2.0 && t < 16.0) ? 1.0 : -3.0;
      seq[k] = Recorded{plant.y + 0.02 * n.gauss(), plant.yaw + 0.002 * n.gauss(), plant.v + 0.05 * n.gauss(),
                        target};
      plant.step(ctl.step(seq[k].y, seq[k].yaw, seq[k].v, seq[k].y_target).delta_f, kDt);
    }
  }
  steering::LateralController c(steering::make_params(m, rule_of(r)));
  reference::BelcmReference ref(reference::belcm_ref_params(m, rule_of(r)));
  const steering::Params& p = c.params();
  for (int k = 0; k < kRecordSteps; ++k) {
    const steering::Inputs q = to_inputs(seq[k]);
    const steering::Outputs o = c.step(q);
    const reference::BelcmRefOutputs e =
        ref.step(q.y.to_double(), q.yaw.to_double(), q.v_x.to_double(), q.y_target.to_double());
    f->fx_star[r] = std::fmax(f->fx_star[r], std::fabs(o.delta_f_star.to_double() - e.delta_f_star));
    f->fx_out[r] = std::fmax(f->fx_out[r], std::fabs(o.delta_f.to_double() - e.delta_f));
    f->fx_es[r] = std::fmax(f->fx_es[r], std::fabs(o.es.to_double() - e.es));
    f->fx_dth[r] = std::fmax(f->fx_dth[r], std::fabs(o.dtheta_f.to_double() - e.dtheta_f));
    for (int i = 0; i < 3; ++i) {
      const double d = std::fabs(w48(c.weights().g_A[i] - c.weights().g_P[i]) -
                                 ref.params().eta(i) * (ref.W_A()(i) - ref.W_P()(i)));
      // Table IV's rule: 1e-11 / 1e-10 / 2e-5; the shipped rule: 1e-6 of the box plus half an LSB.
      const double tableiv_bound[3] = {1e-11, 1e-10, 2e-5};
      // A collapsed box (the shipped rule's frozen far point) holds the gain rounded once: within
      // half an LSB by construction, no margin to keep.
      if (r == 0 && p.xi_max[i] == p.xi_min[i]) continue;
      const double bound =
          r == 1 ? tableiv_bound[i]
                 : 1e-6 * w48(p.xi_max[i] - p.xi_min[i]) + std::ldexp(1.0, -(steering::kW48Frac + 1));
      f->fx_xi_share[r] = std::fmax(f->fx_xi_share[r], d / bound);
    }
    if (r == 1) f->fx_w_th = std::fmax(f->fx_w_th, std::fabs(w48(c.weights().w_th) - ref.W_Ath()));
  }
}

// Lane keeping with a steering offset: the mean of Y - Y_N over the last 10 s of 120 s, whether a
// bound acted.
struct Keep {
  double steady = 0.0;
  int projected = 0;
};
Keep keep_lane(const steering::Params& p, double v, double offset) {
  steering::LateralController c(p);
  const vehicle::Model car;
  vehicle::State s{MetersPerSecond::from_double(v), Radians::zero(), Meters::zero(),
                   Meters::from_double(-3.0)};
  const Period dt = Period::from_double(kDt);
  const Radians off = Radians::from_double(offset);
  const int n = static_cast<int>(120.0 / kDt);
  Keep r;
  for (int k = 0; k < n; ++k) {
    const steering::Outputs o = c.step(steering::Inputs{s.y, s.yaw, s.v_x, Meters::from_double(-3.0)});
    r.projected += o.projected ? 1 : 0;
    if (k >= n - 1000) r.steady += (s.y.to_double() + 3.0) / 1000.0;
    s = car.step(s, vehicle::Control{MetersPerSecond2::zero(), o.delta_f + off}, dt);
  }
  return r;
}

void measure_steering(const params::Model& m, ModelFigures* f) {
  const steering::Params p = steering::make_params(m, params::kSteering);
  const steering::LanePathParams path = steering::make_lane_path_params(m);
  const double speeds[3] = {12.0, 14.0, 16.0};
  for (int i = 0; i < 3; ++i) {
    f->lane_change[i][0] = lane_change(p, speeds[i], -3.0, 1.0, path);
    f->lane_change[i][1] = lane_change(p, speeds[i], 1.0, -3.0, path);
  }
  f->a_lat_30 =
      std::fmax(lane_change(p, 30.0, -3.0, 1.0, path).a_lat, lane_change(p, 30.0, 1.0, -3.0, path).a_lat);
  const steering::LanePathParams jump{0U, Meters::from_int(4)};
  for (int r = 0; r < 2; ++r) {
    for (int mask = 0; mask < 16; ++mask) {
      steering::Params q = steering::frozen(steering::make_params(m, rule_of(r)));
      start_at_corner(&q, mask);
      if (!steering::params_in_range(q)) {
        f->corner_settled[r] = false;
        continue;
      }
      for (double v : {12.0, 16.0}) {
        for (int dir = 0; dir < 2; ++dir) {
          const LaneChangeFigures x =
              dir == 0 ? lane_change(q, v, -3.0, 1.0, jump) : lane_change(q, v, 1.0, -3.0, jump);
          f->corner_overshoot[r] = std::fmax(f->corner_overshoot[r], x.overshoot);
          f->corner_a_lat[r] = std::fmax(f->corner_a_lat[r], x.a_lat);
          if (x.settle <= 0.0) f->corner_settled[r] = false;
        }
      }
    }
    for (double v0 : {12.0, 16.0}) {
      for (double offset : {0.0, 0.0035}) {
        if (r == 1 && offset != 0.0) continue;
        fixed_against_double(m, r, v0, offset, f);
      }
    }
  }
  for (double v : {12.0, 16.0}) {
    for (double offset : {0.0035, -0.0035}) {
      const Keep on = keep_lane(p, v, offset), off = keep_lane(steering::frozen(p), v, offset);
      const double ratio = off.steady != 0.0 ? on.steady / off.steady : 1.0;
      f->offset_ratio = std::fmax(f->offset_ratio, std::fabs(ratio));
      if (ratio <= 0.0 || on.projected != 0 || std::fabs(off.steady) <= 0.05) f->offset_clean = false;
    }
  }
}

double peak_a_lat(const RunResult& r) {
  double a = 0.0;
  for (const Sample& x : r.samples) a = std::max(a, std::fabs(x.host.vx * x.host_yaw_rate));
  return a;
}

// The curve scene's figures as its test takes them: lane keeping in lane 0 from 3 s after the
// arc's start until the change starts.
constexpr double kCurveEntryTransientS = 3.0;
void curve_figures(const RunResult& r, int c, ModelFigures* f) {
  double t_arc = -1.0;
  bool changed = false;
  for (size_t i = 0; i < r.samples.size(); ++i) {
    const Sample& x = r.samples[i];
    f->curve_a_lat[c] = std::max(f->curve_a_lat[c], std::fabs(x.host.vx * x.host_yaw_rate));
    if (t_arc < 0.0 && x.host.x >= kCurveArcStart) t_arc = x.t;
    changed = changed || x.host_decision != 0;
    if (changed || r.lane[i].lane != 0) continue;
    if (t_arc >= 0.0 && x.t >= t_arc + kCurveEntryTransientS) {
      f->curve_keep[c] = std::max(f->curve_keep[c], std::fabs(r.lane[i].offset));
    }
  }
  f->curve_end[c] = r.lane.back().lane == 1 ? std::fabs(r.lane.back().offset) : 99.0;
  f->curve_min_gap = std::min(f->curve_min_gap, r.metrics.min_gap_m);
}

// No other road user: the host alone on the road, from `start`.
class EmptyWorld final : public World {
 public:
  explicit EmptyWorld(const VehicleState& start) : start_(start) {}
  VehicleState host_start() const override { return start_; }
  void advance(double, double, const HostPose&) override {}
  const std::vector<WorldObject>& objects() const override { return none_; }
  bool take_over(uint8_t, const DriverCommand&) override { return false; }

 private:
  VehicleState start_;
  std::vector<WorldObject> none_;
};

// The SUMO study's curved road (a left and a right arc, each between two clothoids) driven in its
// right lane at its limit without traffic, through the second curve's exit: the lane keeping as
// test_traffic_roads takes it (the ECU active, no lane change for 3 s, the entries counted).
constexpr double kRoadKeepSettleS = 3.0;
void road_figures(const ecu::Config& cfg, const std::string& model, ModelFigures* f) {
  const road::TrafficRoad* curve = road::find_road("curve");
  const RoadSpec spec = road::spec(*curve);
  EmptyWorld world(VehicleState{curve->speed_limit, 0.0, 0.0, road::lane_centre(0)});
  RunOptions opt;
  opt.id.set = ScenarioSet::kCurve;
  opt.id.case_no = 1;
  opt.id.model = model;
  opt.world = &world;
  opt.road = &spec;
  opt.duration_s = (100.0 + 4.0 * road::kCurveClothoid + 2.0 * road::kCurveArc + 200.0) / curve->speed_limit;
  EmbeddedLink link(cfg);
  const RunResult r = run_scenario(opt, link);
  if (!r.error.empty() || r.lane.size() != r.samples.size()) {
    f->ok = false;
    f->error = r.error.empty() ? "the curved road's run has no lane view" : r.error;
    return;
  }
  double since = 0.0;
  for (size_t i = 0; i < r.samples.size(); ++i) {
    const Sample& x = r.samples[i];
    if (x.host_mode != 1 || x.host_lc_state != 0) since = x.t;
    const double e = std::fabs(x.host.y - road::lane_centre(r.lane[i].lane));
    if (x.t - since >= kRoadKeepSettleS) f->road_keep = std::max(f->road_keep, e);
  }
}

void measure_runs(const params::Model& m, int jobs, ModelFigures* f) {
  ModelSet s;
  s.name = m.name;
  s.m = m;
  ecu::Config cfg{};
  const std::string why = config_of(s, &cfg);
  if (!why.empty()) {
    f->ok = false;
    f->error = why;
    return;
  }
  std::vector<ScenarioId> ids;
  for (int c = 1; c <= 9; ++c) ids.push_back({ScenarioSet::kConstantSpeed, c, 0, s.name});
  const std::vector<CaseResult> runs = run_cases(
      ids, jobs, [&cfg]() { return make_config_link(cfg); }, "", false);
  for (const CaseResult& r : runs) {
    const int i = r.id.case_no - 1;
    if (!r.error.empty() || i < 0 || i >= 9) {
      f->ok = false;
      f->error = r.error;
      return;
    }
    f->cs_ttl[i] = r.metrics.ttl_s;
    f->cs_lct[i] = r.metrics.lct_s;
    f->cs_vx[i] = r.metrics.vx_avg_mps;
    f->cs_min_gap = std::min(f->cs_min_gap, r.metrics.min_gap_m);
  }
  RunOptions opt;
  opt.id.set = ScenarioSet::kHighway;
  opt.id.case_no = 1;
  opt.id.model = s.name;
  opt.duration_s = run_duration(ScenarioSet::kHighway);
  ecu::Config hw = cfg;
  hw.decision.keep_right = true;  // as the scene drives it (make_scene_link)
  EmbeddedLink link(hw);
  const RunResult r = run_scenario(opt, link);
  if (!r.error.empty()) {
    f->ok = false;
    f->error = r.error;
    return;
  }
  f->highway_a_lat = peak_a_lat(r);
  f->highway_min_gap = r.metrics.min_gap_m;
  for (int c = 0; c < 2; ++c) {
    RunOptions co;
    co.id.set = ScenarioSet::kCurve;
    co.id.case_no = c + 1;
    co.id.model = s.name;
    co.duration_s = run_duration(ScenarioSet::kCurve);
    EmbeddedLink curve_link(cfg);
    const RunResult cr = run_scenario(co, curve_link);
    if (!cr.error.empty() || cr.lane.size() != cr.samples.size() || cr.lane.empty()) {
      f->ok = false;
      f->error = cr.error;
      return;
    }
    curve_figures(cr, c, f);
  }
  road_figures(cfg, s.name, f);
  if (!f->ok) return;
  f->runs = true;
}

// A property whose fit bound is the test's with `margin` (fit_bound: a tighter bound of the fit's
// own, which then also sets the scale).
void add(PairCheck* c, const std::string& name, double value, double test_bound, double margin, bool upper,
         std::optional<double> fit_bound = std::nullopt) {
  Property p;
  p.name = name;
  p.value = value;
  p.test_bound = test_bound;
  p.fit_bound = fit_bound ? *fit_bound : upper ? test_bound - margin : test_bound + margin;
  p.upper = upper;
  p.scale = margin > 0.0 ? margin : 1.0;
  c->items.push_back(p);
}

// An s value for "never" (a lane change that does not settle or cross): beyond every bound.
double or_never(double t) {
  return t > 0.0 ? t : 99.0;
}

}  // namespace

ModelFigures measure_model(const params::Model& m, bool runs, int jobs) {
  ModelFigures f;
  f.name = m.name;
  ModelSet s;
  s.name = m.name;
  s.m = m;
  ecu::Config cfg{};
  f.error = config_of(s, &cfg);
  if (!f.error.empty()) return f;
  f.ok = true;
  measure_steering(m, &f);
  if (runs) measure_runs(m, jobs, &f);
  return f;
}

// Margins: what separates the fit's bound from the test's (docs/calibration.md, "Objective").
PairCheck check_pair(const ModelFigures& a, const ModelFigures& b) {
  PairCheck c;
  if (!a.ok || !b.ok) {
    add(&c, "the set is accepted: " + (a.ok ? b.error : a.error), 1.0, 0.0, 0.0, true);
  } else {
    const char* speed[3] = {"12", "14", "16"};
    const char* dir[2] = {"left", "right"};
    for (const ModelFigures* f : {&a, &b}) {
      for (int i = 0; i < 3; ++i) {
        for (int d = 0; d < 2; ++d) {
          const LaneChangeFigures& x = f->lane_change[i][d];
          const std::string at = f->name + " lane change " + speed[i] + " m/s " + dir[d] + ": ";
          add(&c, at + "settling, s", or_never(x.settle), 12.0, 1.0, true);
          // The test allows 0.3 m; the fit keeps the slowest lane change inside the 0.1 m settling
          // band (past it the settling time jumps: the lane change rings).
          add(&c, at + "overshoot, m", x.overshoot, 0.3, i == 0 ? 0.015 : 0.1, true,
              i == 0 ? std::optional<double>(0.085) : std::nullopt);
          add(&c, at + "peak a_lat, m/s^2", x.a_lat, 3.0, 0.2, true);
          add(&c, at + "TTL-like, s", or_never(x.ttl) > 90.0 ? 0.0 : x.ttl, 1.5, 0.1, false);
        }
      }
      add(&c, f->name + " lane change 30 m/s: peak a_lat, m/s^2", f->a_lat_30, 3.0, 0.12, true);
      for (int r = 0; r < 2; ++r) {
        const std::string rule = r == 0 ? " (shipped rule)" : " (Table IV's rule)";
        add(&c, f->name + " box corners settle" + rule, f->corner_settled[r] ? 1.0 : 0.0, 1.0, 0.0, false);
        add(&c, f->name + " box corners overshoot, m" + rule, f->corner_overshoot[r], 0.3, 0.05, true);
        add(&c, f->name + " box corners peak a_lat, m/s^2" + rule, f->corner_a_lat[r], 3.0, 0.2, true);
        // Fixed against double: half the test's tolerance (the rounding moves between neighbours).
        add(&c, f->name + " fixed-double delta*, rad" + rule, f->fx_star[r], 2e-6, 1e-6, true);
        add(&c, f->name + " fixed-double delta_f, rad" + rule, f->fx_out[r], 1e-6, 0.5e-6, true);
        add(&c, f->name + " fixed-double ES" + rule, f->fx_es[r], 1e-3, 0.5e-3, true);
        add(&c, f->name + " fixed-double dtheta_F, rad/s" + rule, f->fx_dth[r], 5e-6, 2.5e-6, true);
        add(&c, f->name + " fixed-double xi / its tolerance" + rule, f->fx_xi_share[r], 1.0, 0.5, true);
      }
      add(&c, f->name + " fixed-double W_Ath (Table IV's rule)", f->fx_w_th, 1e-5, 0.5e-5, true);
      add(&c, f->name + " steering offset: learning / frozen steady error", f->offset_ratio, 0.5, 0.05, true);
      add(&c, f->name + " steering offset: same side, no bound acted", f->offset_clean ? 1.0 : 0.0, 1.0, 0.0,
          false);
    }
    // The paper's finding: HLM-B completes the lane change faster than HLM-A.
    for (int i = 0; i < 3; ++i) {
      for (int d = 0; d < 2; ++d) {
        const LaneChangeFigures &x = a.lane_change[i][d], &y = b.lane_change[i][d];
        const std::string at = std::string("lane change ") + speed[i] + " m/s " + dir[d] + ": HLM-A - HLM-B ";
        add(&c, at + "settling, s", or_never(x.settle) - or_never(y.settle), 0.0, 0.3, false);
        add(&c, at + "TTL-like, s", or_never(x.ttl) - or_never(y.ttl), 0.0, 0.05, false);
      }
    }
    if (a.runs && b.runs) {
      for (int i = 0; i < 9; ++i) {
        const std::string at = "constant-speed case " + std::to_string(i + 1) + ": HLM-A - HLM-B ";
        const double ta = a.cs_ttl[i] ? *a.cs_ttl[i] : 99.0, tb = b.cs_ttl[i] ? *b.cs_ttl[i] : 199.0;
        const double la = a.cs_lct[i] ? *a.cs_lct[i] : 99.0, lb = b.cs_lct[i] ? *b.cs_lct[i] : 199.0;
        add(&c, at + "TTL, s", ta - tb, 0.0, 0.1, false);
        add(&c, at + "LCT, s", la - lb, 0.0, 0.1, false);
        add(&c, at + "v_x avg, m/s", b.cs_vx[i] - a.cs_vx[i], 0.0, 0.02, false);
      }
      for (const ModelFigures* f : {&a, &b}) {
        add(&c, f->name + " constant-speed min gap, m", f->cs_min_gap, 0.0, 0.1, false);
        add(&c, f->name + " highway peak a_lat, m/s^2", f->highway_a_lat, params::kSupervisor.a_lat_max, 0.1,
            true);
        add(&c, f->name + " highway min gap, m", f->highway_min_gap, 0.0, 0.1, false);
        for (int k = 0; k < 2; ++k) {
          const std::string at = f->name + " curve at " + (k == 0 ? "16.67" : "25") + " m/s: ";
          add(&c, at + "lane keeping after the entry, m", f->curve_keep[k], 0.2, 0.03, true);
          add(&c, at + "end offset in the target lane, m", f->curve_end[k], 0.1, 0.03, true);
          // The curve's own 2.5 m/s^2 at 25 m/s leaves no margin: the supervisor's bound itself.
          add(&c, at + "peak a_lat, m/s^2", f->curve_a_lat[k], params::kSupervisor.a_lat_max, 0.0, true);
        }
        add(&c, f->name + " curve min gap, m", f->curve_min_gap, 0.0, 0.1, false);
        // The SUMO test's bound with the curve scene's margin (traffic moves the speed a little).
        add(&c, f->name + " curved road at 16.67 m/s: lane keeping, entries counted, m", f->road_keep, 0.2,
            0.03, true);
      }
    }
  }
  for (const Property& p : c.items) {
    if (!p.test_holds()) ++c.test_violations;
    if (p.fit_holds()) continue;
    ++c.fit_violations;
    // A violation costs half a cell's 100 % error plus its depth in margins (capped: a far
    // violation is not worth more than a collision).
    c.penalty += 0.5 + std::min(p.excess(), 4.0);
  }
  return c;
}

std::string format_check(const PairCheck& c, bool only_violations) {
  std::string out;
  char buf[320];
  for (const Property& p : c.items) {
    if (only_violations && p.fit_holds()) continue;
    std::snprintf(buf, sizeof buf, "  %-4s %-72s %11.4g %s %-9.4g (fit %.4g)\n",
                  p.test_holds() ? (p.fit_holds() ? "ok" : "edge") : "FAIL", p.name.c_str(), p.value,
                  p.upper ? "<=" : ">=", p.test_bound, p.fit_bound);
    out += buf;
  }
  std::snprintf(buf, sizeof buf,
                "  properties: %zu, beyond the fit's bound %d, beyond the test's %d, penalty %.3f\n",
                c.items.size(), c.fit_violations, c.test_violations, c.penalty);
  return out + buf;
}

}  // namespace hlad::sim::calib
