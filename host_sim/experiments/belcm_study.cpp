// The BELCM study (docs/belcm.md): runs, metrics, the CSV, the Markdown and the gnuplot pages.
#include "host_sim/experiments/belcm_study.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <thread>

#include "firmware/steering/lane_path.hpp"
#include "firmware/steering/steering.hpp"
#include "host_sim/loop/run_files.hpp"

namespace hlad::sim {
namespace {

constexpr double kDt = params::kControl.cycle_time;
constexpr int kPlantSteps = 10;  // 1 ms plant steps per 10 ms control step
constexpr double kSpeeds[] = {12.0, 16.67, 25.0};
constexpr double kKeepTime = 120.0;   // s of lane keeping
constexpr double kRmsFrom = 10.0;     // s: the keep run's RMS leaves out the first reaction
constexpr double kChangeAt = 60.0;    // s: the left lane change (after 60 s under the disturbance)
constexpr double kBackAt = 80.0;      // s: back to the right lane
constexpr double kChangeEnd = 100.0;  // s
constexpr double kSteadyWindow = 10.0;
constexpr double kSettleBand = 0.1;  // m
constexpr double kRight = params::kRoad.right_lane_centre;
constexpr double kLeft = params::kRoad.left_lane_centre;

params::Steering rule_of(Variant v) {
  params::Steering s = params::kSteering;
  if (v == Variant::kTableIV) s.learn_design = 0.0;
  if (v == Variant::kNoGate) s.learn_hold = 0.0;
  if (v == Variant::kNoTrim) s.learn_trim_max = 2.0;  // the format's limit: no trim limit in practice
  return s;
}

steering::Params controller_params(const params::Model& m, Variant v) {
  const steering::Params p = steering::make_params(m, rule_of(v));
  return v == Variant::kFrozen ? steering::frozen(p) : p;
}

const char* manoeuvre_tag(Manoeuvre m) {
  return m == Manoeuvre::kKeep ? "keep" : "change";
}

// Each variant's tag (in file names and the CSV) and its name (in the tables), in enum order.
struct VariantLabel {
  Variant variant;
  const char* tag;
  const char* name;
};
constexpr VariantLabel kVariantLabels[] = {
    {Variant::kFrozen, "off", "off"},
    {Variant::kLearning, "on", "on"},
    {Variant::kTableIV, "tableiv", "Table IV"},
    {Variant::kNoGate, "nogate", "on, no gate"},
    {Variant::kNoTrim, "notrim", "on, no trim limit"},
};

const VariantLabel& label_of(Variant v) {
  for (const VariantLabel& l : kVariantLabels) {
    if (l.variant == v) return l;
  }
  return kVariantLabels[0];  // unreachable: every enumerator has a row
}

const char* variant_tag(Variant v) {
  return label_of(v).tag;
}

// The ablation runs: the gate and the trim removed one at a time, at 16.67 m/s.
constexpr double kAblationSpeed = 16.67;
bool in_ablation(const StudyDisturbance& d) {
  const std::string t = d.tag;
  return t == "nominal" || t == "offset_left" || t == "wind_left";
}

std::string trace_name(const std::string& model, double v, const char* dist, Manoeuvre man, Variant var) {
  char b[160];
  std::snprintf(b, sizeof b, "%s_%05.2f_%s_%s_%s.csv", model.c_str(), v, dist, manoeuvre_tag(man),
                variant_tag(var));
  return b;
}

// The lane the car should be in at t (the goal the lane path moves Y_N towards).
double lane_goal(Manoeuvre man, double t) {
  return man == Manoeuvre::kChange && t >= kChangeAt && t < kBackAt ? kLeft : kRight;
}

// The time after which |x(t)| stays <= band to `end` (from `from`), or -1 when it is still outside
// at the end; xs sampled every kDt from t0.
double settled_after(const std::vector<double>& xs, double t0, double from, double end, double band) {
  double last_out = -1.0;
  bool any = false;
  for (size_t k = 0; k < xs.size(); ++k) {
    const double t = t0 + static_cast<double>(k) * kDt;
    if (t < from || t >= end) continue;
    any = true;
    if (std::fabs(xs[k]) > band) last_out = t;
  }
  if (!any) return -1.0;
  if (last_out < 0.0) return 0.0;
  return last_out + kDt >= end - 0.5 * kDt ? -1.0 : last_out + kDt - from;
}

struct Job {
  const params::Model* model;
  double speed;
  const StudyDisturbance* dist;
  Manoeuvre man;
  Variant var;
};

StudyRow run_one(const Job& j, std::string* trace) {
  const params::Model& m = *j.model;
  const steering::Params p = controller_params(m, j.var);
  steering::LateralController c(p);
  steering::LanePath near;
  near.configure(steering::make_lane_path_params(m));
  Vehicle car;
  car.state = VehicleState{j.speed, 0.0, 0.0, kRight};
  car.disturbance = j.dist->plant;
  const bool keep = j.man == Manoeuvre::kKeep;
  const double end = keep ? kKeepTime : kChangeEnd;
  const int n = static_cast<int>(std::lround(end / kDt));
  StudyRow r;
  r.model = m.name;
  r.disturbance = j.dist->name;
  r.speed = j.speed;
  r.manoeuvre = j.man;
  r.variant = j.var;
  std::vector<double> err(static_cast<size_t>(n));
  double sum2 = 0.0, steady = 0.0, invisible = 0.0;
  int n2 = 0, ns = 0, projected = 0, trimmed = 0;
  const double steady_from = keep ? kKeepTime - kSteadyWindow : kChangeAt - kSteadyWindow;
  const double steady_to = keep ? kKeepTime : kChangeAt;
  std::ostringstream tr;
  tr << "t,y,e,delta_f,xi1,xi2,xi3,trim\n";
  for (int k = 0; k < n; ++k) {
    const double t = k * kDt;
    const double goal = lane_goal(j.man, t);
    const Meters y_n = near.step(Meters::from_double(goal));
    const steering::Outputs o =
        c.step(steering::Inputs{Meters::from_double(car.state.y), Radians::from_double(car.state.yaw),
                                MetersPerSecond::from_double(car.state.vx), y_n});
    const double e = car.state.y - goal;
    err[static_cast<size_t>(k)] = e;
    if (keep && t >= kRmsFrom) {
      sum2 += e * e;
      ++n2;
    }
    if (!keep && t >= kBackAt - 5.0 && t < kBackAt) {
      r.steady_target += e / 500.0;  // 5 s of 10 ms steps
    }
    if (t >= steady_from && t < steady_to) {
      steady += e;
      invisible += -m.tau_N * car.state.vx * car.state.yaw;  // Eq. 13: Y_N - Y - e_N
      ++ns;
    }
    if (keep) r.peak = std::max(r.peak, std::fabs(e));
    if (!keep && t >= kChangeAt) {
      r.overshoot = std::max(r.overshoot, goal > kRight ? car.state.y - kLeft : kRight - car.state.y);
    }
    projected += o.projected ? 1 : 0;
    trimmed += std::abs(static_cast<int64_t>(o.trim.raw())) >= (p.trim_max >> 24) - 1 ? 1 : 0;  // Q24
    double xi[3];
    for (int i = 0; i < 3; ++i) {
      xi[i] = static_cast<double>(c.weights().g_A[i] - c.weights().g_P[i]) / static_cast<double>(p.g_A0[i]);
    }
    if (k % 10 == 0) {
      char b[200];
      std::snprintf(b, sizeof b, "%.2f,%.5f,%.5f,%.6f,%.4f,%.4f,%.4f,%.6f\n", t, car.state.y, e,
                    o.delta_f.to_double(), xi[0], xi[1], xi[2], o.trim.to_double());
      tr << b;
    }
    for (int s = 0; s < kPlantSteps; ++s) {
      car.step_with_actuators(
          (o.delta_f + near.feedforward(MetersPerSecond::from_double(car.state.vx))).to_double(), 0.0,
          kPlant.dt);  // the lane path's feedforward as the ECU adds it
      if (keep || t >= kChangeAt) r.a_lat = std::max(r.a_lat, std::fabs(car.state.vx * car.yaw_rate()));
    }
  }
  r.rms = n2 > 0 ? std::sqrt(sum2 / n2) : 0.0;
  r.steady = ns > 0 ? steady / ns : 0.0;
  r.invisible = ns > 0 ? invisible / ns : 0.0;
  for (int i = 0; i < 3; ++i) {
    r.xi_end[i] =
        static_cast<double>(c.weights().g_A[i] - c.weights().g_P[i]) / static_cast<double>(p.g_A0[i]);
  }
  r.projected = static_cast<double>(projected) / n;
  r.trim_limited = static_cast<double>(trimmed) / n;
  std::vector<double> dev(err.size());
  for (size_t k = 0; k < err.size(); ++k) dev[k] = err[k] - r.steady;
  if (keep) {
    // Settled once within a tenth of the steady error (and 1 cm) of it for good.
    r.settle = settled_after(dev, 0.0, 0.0, kKeepTime, 0.1 * std::fabs(r.steady) + 0.01);
  } else {
    const double s1 = settled_after(dev, 0.0, kChangeAt, kBackAt, kSettleBand);
    const double s2 = settled_after(dev, 0.0, kBackAt, kChangeEnd, kSettleBand);
    r.settle = (s1 < 0.0 || s2 < 0.0) ? -1.0 : std::max(s1, s2);
  }
  *trace = tr.str();
  return r;
}

PlantDisturbance compliant() {
  PlantDisturbance d;
  d.compliant_tyres = true;
  return d;
}

std::string num(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The frozen / learning / Table IV rows of one model x speed x disturbance x manoeuvre.
struct Triple {
  const StudyRow* off = nullptr;
  const StudyRow* on = nullptr;
  const StudyRow* t4 = nullptr;
  const StudyRow* no_gate = nullptr;
  const StudyRow* no_trim = nullptr;
};
Triple find(const std::vector<StudyRow>& rows, const std::string& model, double v, const std::string& dist,
            Manoeuvre man) {
  Triple t;
  for (const StudyRow& r : rows) {
    if (r.model != model || r.speed != v || r.disturbance != dist || r.manoeuvre != man) continue;
    const StudyRow** slot[] = {&t.off, &t.on, &t.t4, &t.no_gate, &t.no_trim};
    *slot[static_cast<int>(r.variant)] = &r;
  }
  return t;
}

std::string settle_text(double s) {
  return s < 0.0 ? "not" : num("%.1f", s);
}

}  // namespace

std::vector<StudyDisturbance> study_disturbances() {
  std::vector<StudyDisturbance> d;
  const PlantDisturbance base = compliant();
  d.push_back({"nominal", "none", base, false});
  PlantDisturbance x = base;
  x.side_force = 500.0;
  x.side_force_arm = 0.3;
  d.push_back({"wind_left", "crosswind +500 N (to the left)", x, true});
  x.side_force = -500.0;
  d.push_back({"wind_right", "crosswind -500 N (to the right)", x, true});
  x = base;
  x.bank = 0.03;
  d.push_back({"bank_right", "bank 3 % (falls to the right)", x, true});
  x.bank = -0.03;
  d.push_back({"bank_left", "bank -3 % (falls to the left)", x, true});
  x = base;
  x.steer_offset = 0.0035;
  d.push_back({"offset_left", "steering offset +0.2 deg", x, true});
  x.steer_offset = -0.0035;
  d.push_back({"offset_right", "steering offset -0.2 deg", x, true});
  x = base;
  x.steer_scale = 1.2;
  d.push_back({"ratio_up", "steering ratio error +20 %", x, false});
  x.steer_scale = 0.8;
  d.push_back({"ratio_down", "steering ratio error -20 %", x, false});
  x = base;
  x.mass = 2000.0;
  d.push_back({"heavy", "heavier car (2000 kg)", x, false});
  return d;
}

const char* variant_name(Variant v) {
  return label_of(v).name;
}

std::vector<StudyRow> run_belcm_study(const BelcmStudyOptions& o) {
  static const std::vector<StudyDisturbance> dists = study_disturbances();
  std::vector<Job> jobs;
  for (const params::Model* m : params::kModels) {
    for (double v : kSpeeds) {
      for (const StudyDisturbance& d : dists) {
        for (Manoeuvre man : {Manoeuvre::kKeep, Manoeuvre::kChange}) {
          for (Variant var : {Variant::kFrozen, Variant::kLearning, Variant::kTableIV}) {
            jobs.push_back({m, v, &d, man, var});
          }
          if (v == kAblationSpeed && in_ablation(d)) {
            for (Variant var : {Variant::kNoGate, Variant::kNoTrim}) jobs.push_back({m, v, &d, man, var});
          }
        }
      }
    }
  }
  std::vector<StudyRow> rows(jobs.size());
  std::vector<std::string> traces(jobs.size());
  std::atomic<size_t> next{0};
  const auto work = [&]() {
    for (size_t i = next++; i < jobs.size(); i = next++) rows[i] = run_one(jobs[i], &traces[i]);
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, o.threads); ++t) pool.emplace_back(work);
  for (auto& th : pool) th.join();
  if (!o.out.empty() && make_dirs(o.out + "/traces")) {
    for (size_t i = 0; i < jobs.size(); ++i) {
      write_text(
          o.out + "/traces/" +
              trace_name(jobs[i].model->name, jobs[i].speed, jobs[i].dist->tag, jobs[i].man, jobs[i].var),
          traces[i]);
    }
  }
  return rows;
}

std::string belcm_study_csv(const std::vector<StudyRow>& rows) {
  std::ostringstream s;
  s << "model,speed_mps,disturbance,manoeuvre,variant,rms_m,steady_m,steady_target_m,invisible_m,peak_m,"
       "settle_s,overshoot_m,a_lat_mps2,xi1_ratio,xi2_ratio,xi3_ratio,projected_share,trim_limited_share\n";
  for (const StudyRow& r : rows) {
    char b[512];
    std::snprintf(b, sizeof b,
                  "%s,%.2f,%s,%s,%s,%.5f,%.5f,%.5f,%.5f,%.5f,%.2f,%.4f,%.3f,%.4f,%.4f,%.4f,%.4f,%.4f\n",
                  r.model.c_str(), r.speed, r.disturbance.c_str(), manoeuvre_tag(r.manoeuvre),
                  variant_tag(r.variant), r.rms, r.steady, r.steady_target, r.invisible, r.peak, r.settle,
                  r.overshoot, r.a_lat, r.xi_end[0], r.xi_end[1], r.xi_end[2], r.projected, r.trim_limited);
    s << b;
  }
  return s.str();
}

namespace {

// Why the gate and the trim limit: the shipped rule beside the same rule without one of them.
std::string ablation_markdown(const std::vector<StudyRow>& rows) {
  std::ostringstream md;
  md << "## Why the gate and the trim limit\n\n"
     << "The shipped rule (*on*) beside the same rule learning also while Y_N moves (*no gate*, learn_hold = "
        "0) "
        "and without the trim limit (*no trim*), "
     << num("%.2f", kAblationSpeed)
     << " m/s. keep: steady m, xi_1 at the end; change: overshoot m and peak a_lat m/s^2 of the lane "
        "changes, "
        "xi_1 at the end. Each cell: off / on / no gate / no trim.\n\n"
     << "| model | disturbance | keep steady | keep xi_1 | change overshoot | change a_lat | change xi_1 |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const params::Model* m : params::kModels) {
    for (const StudyDisturbance& d : study_disturbances()) {
      if (!in_ablation(d)) continue;
      const Triple k = find(rows, m->name, kAblationSpeed, d.name, Manoeuvre::kKeep);
      const Triple c = find(rows, m->name, kAblationSpeed, d.name, Manoeuvre::kChange);
      const Triple* both[] = {&k, &c};
      bool complete = true;
      for (const Triple* t : both) {
        complete = complete && t->off != nullptr && t->on != nullptr && t->no_gate != nullptr &&
                   t->no_trim != nullptr;
      }
      if (!complete) continue;
      const auto four = [](const Triple& t, double (*f)(const StudyRow&), const char* fmt) {
        return num(fmt, f(*t.off)) + " / " + num(fmt, f(*t.on)) + " / " + num(fmt, f(*t.no_gate)) + " / " +
               num(fmt, f(*t.no_trim));
      };
      const auto steady = [](const StudyRow& r) { return r.steady; };
      const auto xi1 = [](const StudyRow& r) { return r.xi_end[0]; };
      const auto over = [](const StudyRow& r) { return r.overshoot; };
      const auto alat = [](const StudyRow& r) { return r.a_lat; };
      md << "| " << m->name << " | " << d.name << " | " << four(k, steady, "%+.3f") << " | "
         << four(k, xi1, "%.2f") << " | " << four(c, over, "%.3f") << " | " << four(c, alat, "%.2f") << " | "
         << four(c, xi1, "%.2f") << " |\n";
    }
  }
  md << "\n";
  return md.str();
}

}  // namespace

std::string belcm_study_markdown(const std::vector<StudyRow>& rows) {
  const std::vector<StudyDisturbance> dists = study_disturbances();
  const params::Steering& st = params::kSteering;
  std::ostringstream md;
  md << "# What the BELCM learns: the study\n\n"
     << "Generated by `hlad-sim belcm-study --out DIR` (DIR/belcm.md; `make belcm-study` copies it here and "
        "`test_belcm_study` checks that it matches the shipped parameters). The rule, its derivation and "
        "the causes behind these figures: [model.md, \"Steering: two-point preview and "
        "BELCM\"](model.md#steering-two-point-preview-and-belcm).\n\n"
     << "## How it is run\n\n"
     << "- The firmware's lateral controller (fixed point) and lane path, every 10 ms, in closed loop with "
        "the simulator's host plant (RK4 at 1 ms, its steering actuator) with compliant tyres "
        "(`host_sim/loop/plant.hpp`: 1500 kg, 80 kN/rad per axle, the quasi-static linear single-track "
        "model, 1.5 deg/g understeer). Ideal sensors.\n"
     << "- **The speed is held** (a_x = 0, the plant has no drag) and the ECU cycle is not used: its "
        "16.67 m/s limit would keep the car below 25 m/s. 12, 16.67 and 25 m/s.\n"
     << "- **Variants.** *off*: the shipped parameters with every learning rate at zero (the weights stay "
        "at their initial values: the fixed-gain two-point preview law); *on*: the shipped rule (`[steering] "
        "learn_design = 1`: the learned part sees the near point along the direction of travel, the yaw plus "
        "the crab estimated from dY/dt); *Table IV*: Table IV's eta, varpi and alpha as written, with the "
        "W_* box of "
        "the parameter file (`learn_design = 0`).\n"
     << "- **Manoeuvres.** *keep*: " << kKeepTime
     << " s in the right lane (Y = -3 m), the disturbance acting from t = 0. *change*: the same for "
     << kChangeAt << " s, a lane change to the left lane at " << kChangeAt
     << " s (Y_N along the model's path), "
     << "back at " << kBackAt << " s, end at " << kChangeEnd << " s.\n"
     << "- **Disturbances** (the plant's, the controller is unchanged): a crosswind side force of 500 N with "
        "its centre of pressure 0.3 m ahead of the CG, a road bank of 3 % (gravity's 441 N), a steering "
        "offset of 0.2 deg at the road wheels (3 deg at the hand wheel), the road-wheel angle 20 % above or "
        "below the command (steering-ratio error), a car of 2000 kg; each side where it has one.\n\n"
     << "## Metrics\n\n"
     << "- *steady*: mean of Y - Y_lane over the last " << kSteadyWindow
     << " s of keep (change: the 10 s before the lane change); *invisible*: the part of it the near point "
        "cannot see, -tau_N v_x phi (Eq. 13: a car that crabs under a side force points its near point "
        "at the lane centre while it runs beside it); *ratio*: steady on / steady off.\n"
     << "- *RMS*: of Y - Y_lane after the first " << kRmsFrom
     << " s (keep). *steady in the left lane*: mean Y - Y_lane over the 5 s before the return (change). "
        "*peak*: largest |Y - Y_lane| (keep). *settling*: keep: until within a tenth of the steady error (+1 "
        "cm) for good; change: the "
        "slower lane change, until within 0.1 m of the steady offset it had before (\"not\": not by the next "
        "event).\n"
     << "- *overshoot*: beyond the target lane centre (the larger of the two lane changes); *a_lat*: the "
        "largest |v_x r| (change: from the first lane change on).\n"
     << "- *xi_i*: the law's gain at the end over its initial value; *bound*: the share of steps in which a "
        "bound (box or projection) changed a weight; *trim*: the share of steps with the learned part of "
        "delta_f* at +-learn_trim_max ("
     << st.learn_trim_max << " rad).\n\n";

  // The goal: steady error under the biased disturbances, on vs off.
  md << "## The goal: steady lateral error under crosswind, bank and offset\n\n"
     << "Goal: *on* at most half of *off* (ratio <= 0.50). Keep manoeuvre, metres.\n\n"
     << "| model | speed m/s | disturbance | steady off | steady on | ratio | invisible (off) | best a gain "
        "can "
        "do | steady Table IV | goal |\n|---|---|---|---|---|---|---|---|---|---|\n";
  int goal_cases = 0, goal_met = 0;
  for (const params::Model* m : params::kModels) {
    for (double v : kSpeeds) {
      for (const StudyDisturbance& d : dists) {
        if (!d.biased) continue;
        const Triple t = find(rows, m->name, v, d.name, Manoeuvre::kKeep);
        if (t.off == nullptr || t.on == nullptr || t.t4 == nullptr) continue;
        const double ratio = t.on->steady / t.off->steady;
        const double best = t.off->invisible / t.off->steady;  // infinite near-point gain
        const bool met = ratio <= 0.5 && ratio >= 0.0;
        ++goal_cases;
        goal_met += met ? 1 : 0;
        md << "| " << m->name << " | " << num("%.2f", v) << " | " << d.name << " | "
           << num("%+.3f", t.off->steady) << " | " << num("%+.3f", t.on->steady) << " | "
           << num("%.2f", ratio) << " | " << num("%+.3f", t.off->invisible) << " | " << num("%.2f", best)
           << " | " << num("%+.3f", t.t4->steady) << " | " << (met ? "met" : "**not met**") << " |\n";
      }
    }
  }
  md << "\nGoal met in " << goal_met << " of " << goal_cases << " cases"
     << ". *best a gain can do*: invisible / steady off, the ratio an infinitely stiff near-point law of "
        "the yaw-based stimuli e_N, theta_N, dtheta_F would reach (e_N -> 0 at best, and the invisible "
        "part stays); the shipped rule's learned part sees e_N and theta_N along the direction of travel, "
        "where the crab is visible, so it is not bound by that column.\n\n";

  // Stability and lane changes.
  double worst_proj = 0.0, worst_trim = 0.0, worst_over_new = 0.0;
  for (const StudyRow& r : rows) {
    if (r.variant != Variant::kLearning) continue;
    worst_proj = std::max(worst_proj, r.projected);
    worst_trim = std::max(worst_trim, r.trim_limited);
  }
  md << "## Lane changes after 60 s under the disturbance\n\n"
     << "Change manoeuvre. overshoot m / peak a_lat m/s^2 / settling s, off -> on (Table IV).\n\n"
     << "| model | speed m/s | disturbance | overshoot | a_lat | settling | steady in the left lane |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const params::Model* m : params::kModels) {
    for (double v : kSpeeds) {
      for (const StudyDisturbance& d : dists) {
        const Triple t = find(rows, m->name, v, d.name, Manoeuvre::kChange);
        if (t.off == nullptr || t.on == nullptr || t.t4 == nullptr) continue;
        if (t.on->overshoot > 0.3 && t.on->overshoot > t.off->overshoot) {
          worst_over_new = std::max(worst_over_new, t.on->overshoot);
        }
        md << "| " << m->name << " | " << num("%.2f", v) << " | " << d.name << " | "
           << num("%.3f", t.off->overshoot) << " -> " << num("%.3f", t.on->overshoot) << " ("
           << num("%.3f", t.t4->overshoot) << ") | " << num("%.2f", t.off->a_lat) << " -> "
           << num("%.2f", t.on->a_lat) << " (" << num("%.2f", t.t4->a_lat) << ") | "
           << settle_text(t.off->settle) << " -> " << settle_text(t.on->settle) << " ("
           << settle_text(t.t4->settle) << ") | " << num("%+.3f", t.off->steady_target) << " -> "
           << num("%+.3f", t.on->steady_target) << " (" << num("%+.3f", t.t4->steady_target) << ") |\n";
      }
    }
  }
  md << "\nNew overshoot beyond 0.3 m with learning on: "
     << (worst_over_new > 0.0 ? num("%.3f m (worst)", worst_over_new) : std::string("none")) << ".\n\n";

  md << "## Lane keeping, every disturbance\n\n"
     << "Keep manoeuvre. steady m / RMS m / peak m / settling s, off -> on (Table IV).\n\n"
     << "| model | speed m/s | disturbance | steady | RMS | peak | settling "
        "|\n|---|---|---|---|---|---|---|\n";
  for (const params::Model* m : params::kModels) {
    for (double v : kSpeeds) {
      for (const StudyDisturbance& d : dists) {
        const Triple t = find(rows, m->name, v, d.name, Manoeuvre::kKeep);
        if (t.off == nullptr || t.on == nullptr || t.t4 == nullptr) continue;
        md << "| " << m->name << " | " << num("%.2f", v) << " | " << d.name << " | "
           << num("%+.3f", t.off->steady) << " -> " << num("%+.3f", t.on->steady) << " ("
           << num("%+.3f", t.t4->steady) << ") | " << num("%.3f", t.off->rms) << " -> "
           << num("%.3f", t.on->rms) << " (" << num("%.3f", t.t4->rms) << ") | " << num("%.3f", t.off->peak)
           << " -> " << num("%.3f", t.on->peak) << " (" << num("%.3f", t.t4->peak) << ") | "
           << settle_text(t.off->settle) << " -> " << settle_text(t.on->settle) << " ("
           << settle_text(t.t4->settle) << ") |\n";
      }
    }
  }

  md << "\n## The weights\n\n"
     << "xi_1, xi_2, xi_3 at the end over their initial values; bound and trim shares (of all steps). Keep "
        "manoeuvre; on | Table IV.\n\n"
     << "| model | speed m/s | disturbance | xi on | bound on | trim on | xi Table IV | bound Table IV |\n"
        "|---|---|---|---|---|---|---|---|\n";
  double worst_proj_t4 = 0.0;
  for (const params::Model* m : params::kModels) {
    for (double v : kSpeeds) {
      for (const StudyDisturbance& d : dists) {
        const Triple t = find(rows, m->name, v, d.name, Manoeuvre::kKeep);
        if (t.on == nullptr || t.t4 == nullptr) continue;
        worst_proj_t4 = std::max(worst_proj_t4, t.t4->projected);
        md << "| " << m->name << " | " << num("%.2f", v) << " | " << d.name << " | "
           << num("%.2f", t.on->xi_end[0]) << " " << num("%.2f", t.on->xi_end[1]) << " "
           << num("%.2f", t.on->xi_end[2]) << " | " << num("%.1f %%", 100.0 * t.on->projected) << " | "
           << num("%.1f %%", 100.0 * t.on->trim_limited) << " | " << num("%.3f", t.t4->xi_end[0]) << " "
           << num("%.3f", t.t4->xi_end[1]) << " " << num("%.3f", t.t4->xi_end[2]) << " | "
           << num("%.1f %%", 100.0 * t.t4->projected) << " |\n";
      }
    }
  }
  md << "\nWith learning on, a bound changed a weight in at most " << num("%.2f %%", 100.0 * worst_proj)
     << " of the steps of any run, and the trim sat at its limit in at most "
     << num("%.2f %%", 100.0 * worst_trim) << "; Table IV's rule had a bound acting in up to "
     << num("%.1f %%", 100.0 * worst_proj_t4) << " of the steps of a keep run.\n\n"
     << ablation_markdown(rows)
     << "## Figures\n\n`DIR/plots/` (gnuplot): per model and manoeuvre, Y - Y_lane and the law's gains over "
        "time for every disturbance and speed, off beside on and Table IV. `DIR/traces/` holds every run at "
        "10 Hz.\n";
  return md.str();
}

namespace {

bool file_exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

// One page: rows = disturbances, columns = speeds; `what` 0 the error, 1 the gains.
std::string plot_page(const std::string& dir, const std::string& png, const std::string& model, Manoeuvre man,
                      int what) {
  const std::vector<StudyDisturbance> dists = study_disturbances();
  std::ostringstream g;
  const int rows = static_cast<int>(dists.size()), cols = 3;
  g << "set terminal pngcairo size " << cols * 520 << "," << rows * 240 << " font ',8'\n";
  g << "set output '" << png << "'\nset datafile separator ','\nset grid\nset key top right font ',7'\n";
  g << "set multiplot layout " << rows << "," << cols << " title '" << model << ", " << manoeuvre_tag(man)
    << ": " << (what == 0 ? "Y - Y_lane (m)" : "xi_i / initial") << ", off beside on and Table IV'\n";
  for (const StudyDisturbance& d : dists) {
    for (double v : kSpeeds) {
      g << "set title '" << d.name << ", " << num("%.2f", v) << " m/s' font ',8'\nset xlabel 't / s'\n";
      const std::string off = dir + "/traces/" + trace_name(model, v, d.tag, man, Variant::kFrozen);
      const std::string on = dir + "/traces/" + trace_name(model, v, d.tag, man, Variant::kLearning);
      const std::string t4 = dir + "/traces/" + trace_name(model, v, d.tag, man, Variant::kTableIV);
      if (what == 0) {
        g << "set yrange [*:*]\nplot '" << off << "' skip 1 using 1:3 with lines lw 2 title 'off', '" << on
          << "' skip 1 using 1:3 with lines lw 2 title 'on', '" << t4
          << "' skip 1 using 1:3 with lines dt 2 title 'Table IV'\n";
      } else {
        g << "set yrange [0:*]\nplot '" << on << "' skip 1 using 1:5 with lines lw 2 title 'on xi_1', '" << on
          << "' skip 1 using 1:6 with lines lw 2 title 'on xi_2', '" << t4
          << "' skip 1 using 1:7 with lines dt 2 title 'Table IV xi_3', 1 with lines lc rgb 'gray50' title "
             "'off'\n";
      }
    }
  }
  g << "unset multiplot\n";
  return g.str();
}

}  // namespace

int write_belcm_plots(const std::string& dir, std::string* err) {
  const std::string out = dir + "/plots";
  if (!make_dirs(out)) {
    *err = out + ": cannot create";
    return -1;
  }
  int written = 0;
  for (const params::Model* m : params::kModels) {
    for (Manoeuvre man : {Manoeuvre::kKeep, Manoeuvre::kChange}) {
      for (int what = 0; what < 2; ++what) {
        const std::string name =
            std::string("belcm_") + m->name + "_" + manoeuvre_tag(man) + (what == 0 ? "_error" : "_weights");
        const std::string gp = out + "/" + name + ".gp", png = out + "/" + name + ".png";
        if (!write_text(gp, plot_page(dir, png, m->name, man, what))) {
          *err = gp + ": cannot write";
          return -1;
        }
        const std::string cmd = "gnuplot '" + gp + "' 2>'" + gp + ".log'";
        if (std::system(cmd.c_str()) != 0 || !file_exists(png)) {
          *err = gp + ": gnuplot failed (see " + gp + ".log)";
          return -1;
        }
        ++written;
      }
    }
  }
  return written;
}

}  // namespace hlad::sim
