// The fault matrix (host_sim/fault_matrix.hpp).
#include "host_sim/experiments/fault_matrix.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "hlad/can_codec.hpp"
#include "host_sim/loop/simulation.hpp"
#include "host_sim/loop/vehicle_bus.hpp"

namespace hlad::sim {

std::vector<std::string> matrix_specs(double t, double d) {
  char w[64];
  std::snprintf(w, sizeof w, "@%.2f+%.2f", t, d);
  const std::string at(w);
  char r[32];
  std::snprintf(r, sizeof r, "@%.2f", t);
  // The replay's age: 1.75 s (175 frames back, the truncated freshness 81 ahead: inside the window,
  // so only the MAC over the full value rejects them); a fault starting earlier (a lane change
  // begun before 1.8 s) replays from 0.05 s on, as far back as frames were recorded.
  char by[32];
  std::snprintf(by, sizeof by, ",by=%.2f",
                std::min(1.75, std::max(0.01, std::round((t - 0.05) * 100.0) / 100.0)));
  return {
      "drop:VEH_EgoMotion" + at,                // fault class lost: fault
      "corrupt:VEH_EgoPose" + at + ",share=1",  // every checksum wrong: 5 in a row, fault
      "freeze:VEH_SteerStatus" + at,            // stuck alive counter: degraded
      "range:VEH_ObjMotion_0" + at,             // DX at the DBC's maximum (327 m > 200 m): degraded
      "delay:VEH_LaneInfo" + at + ",by=0.6",    // later than its 0.5 s timeout: degraded
      "flood" + at,                             // bus hog at 4,000 frames/s of id 0x000
      "spoof:ECU_SteeringCmd" + at,             // a second sender of the steering command
      "reset" + std::string(r),                 // SIM_Sync MODE_REQ = 1: init, then active again
      "actuator" + at,                          // actuator status lost: degraded
      "forge:ECU_SteeringCmd" + at,             // right COUNTER, CHECKSUM and freshness, no key
      "replay:ECU_SteeringCmd" + at + by,       // the ECU's own earlier frames (see `by` above)
      "silence+forge:ECU_SteeringCmd" + at,     // the ECU's frames suppressed, forged ones instead
  };
}

std::vector<std::string> lane_info_specs(double t, double d, int lane) {
  char w[64];
  std::snprintf(w, sizeof w, "@%.2f+%.2f", t, d);
  const std::string at(w);
  return {
      "range:VEH_LaneInfo" + at + ",signal=LANE_COUNT,value=0",
      "range:VEH_LaneInfo" + at + ",signal=LANE_INDEX,value=2",  // index >= count on two lanes
      "range:VEH_LaneInfo" + at + ",signal=LANE_WIDTH,value=6",
      "range:VEH_LaneInfo" + at + ",signal=LANE_WIDTH,value=2",
      "range:VEH_LaneModel" + at + ",signal=LANE_CURVATURE,value=12",
      "range:VEH_LaneInfo" + at + ",signal=LANE_INDEX,value=" + (lane == 0 ? "1" : "0"),
  };
}

namespace {

constexpr double kCycle = 0.01;      // s, one control cycle
constexpr double kTargetTol = 0.02;  // m, ECU_Status TARGET_Y's resolution

// The ECU's side, from the mode column: the mode reached during the fault (and until the reaction
// had time to show after its end), how soon the expected one, the lane-change state before it.
void read_modes(const FaultSpec& f, const RunResult& r, double timeout, FaultRow* row) {
  const double end = f.start_s + row->duration_s;
  for (const Sample& s : r.samples) {
    if (s.t < f.start_s - 1e-9) row->lc_state_at_start = s.host_lc_state;  // the last answer before
  }
  const auto severity = [](int m) { return m == 3 ? 3 : m == 2 ? 2 : m == 0 ? 1 : 0; };
  int worst = 1;
  for (const Sample& s : r.samples) {
    if (s.t + 1e-9 < f.start_s || s.t > end + timeout + 0.5) continue;
    if (severity(s.host_mode) > severity(worst)) worst = s.host_mode;
    const bool hit = row->expected_mode == 0   ? s.host_mode == 0
                     : row->expected_mode == 3 ? s.host_mode == 3
                     : row->expected_mode == 2 ? s.host_mode >= 2
                                               : false;
    // a sample time a rounding below the start (t accumulates 0.01 s steps) reacts at 0, not -0
    if (hit && row->t_reach_s < 0.0 && f.kind != FaultKind::kFlood)
      row->t_reach_s = std::max(0.0, s.t - f.start_s);
  }
  row->mode_reached = worst;
}

// The actuator side, where spoofing and the bus hog are seen: E2E counter errors during the run, a
// spoofed request applied, when the requests were withdrawn (-1 never).
double read_actuators(const FaultSpec& f, const std::vector<ActuatorSample>& tr, double timeout,
                      FaultRow* row) {
  const double end = f.start_s + row->duration_s;
  uint32_t ce0 = 0, af0 = 0;
  double fallback = -1.0;
  bool withdrawn_during = false;
  for (const ActuatorSample& a : tr) {
    if (a.t + 1e-9 < f.start_s) ce0 = a.counter_errors;
    if (a.t + 1e-9 < f.start_s) af0 = a.auth_failures;
    const bool in_fault = a.t + 1e-9 >= f.start_s && a.t < end - 1e-9;
    if (in_fault && a.auth_failures > af0 && row->t_detect_s < 0.0) row->t_detect_s = a.t - f.start_s;
    // The bus hog silences both commands; a spoofed command loses (only) its own request.
    const bool spoofed_steer = attack_kind(f.kind) && f.msg_id == can::EcuSteeringCmd::kId;
    const bool spoofed_accel = attack_kind(f.kind) && f.msg_id == can::EcuAccelCmd::kId;
    const bool withdrawn = spoofed_steer   ? !a.steer_active
                           : spoofed_accel ? !a.accel_active
                                           : !a.steer_active && !a.accel_active;
    if (a.t + 1e-9 >= f.start_s && a.t <= end + timeout && fallback < 0.0 && withdrawn) {
      fallback = a.t - f.start_s;
    }
    withdrawn_during = withdrawn_during || (in_fault && withdrawn);
    // A forged request at the wheels (the replayed frames carry the ECU's own earlier requests:
    // they are never applied when every one of them is counted as rejected, below).
    const bool forging =
        f.kind == FaultKind::kSpoof || f.kind == FaultKind::kForge || f.kind == FaultKind::kSilenceForge;
    const double v = f.has_value ? f.value : (spoofed_accel ? 2.0 : 0.3);
    const bool at_wheels = spoofed_accel ? a.accel_active && std::fabs(a.accel_target - v) < 1e-3
                                         : a.steer_active && std::fabs(a.steer_target - v) < 1e-3;
    if (forging && a.t + 1e-9 >= f.start_s && a.t <= end + kCycle && at_wheels) row->spoof_applied = true;
  }
  row->e2e_counter_errors = tr.empty() ? 0 : tr.back().counter_errors - ce0;
  row->auth_failures = tr.empty() ? 0 : tr.back().auth_failures - af0;
  row->kept_ecu_commands = !withdrawn_during;
  return fallback;
}

// Pass or fail, and the outcome column.
void judge(const FaultSpec& f, uint32_t lost_to_hog, FaultRow* row) {
  bool front_side = false, rear = false;
  for (const Collision& c : row->collisions) {
    front_side = front_side || c.cls == CollisionClass::kHostFrontSide;
    rear = rear || c.cls == CollisionClass::kRearIntoHost;
  }
  // The host never hits anything; the IDM competitors brake, so there no collision at all; the
  // constant-speed V2 never brakes: a rear-end collision there is listed, not failed.
  bool ok = !front_side && !(rear && row->set == ScenarioSet::kInteraction) && row->resumed;
  std::string why;
  if (front_side) why += "HOST FRONT/SIDE COLLISION; ";
  if (rear)
    why += row->set == ScenarioSet::kInteraction ? "REAR-END COLLISION; " : "rear-end (V2 never brakes); ";
  if (!row->resumed) why += "not active again at the end; ";
  if (row->target_off_lane_m > kTargetTol) {
    ok = false;
    why += "A TARGET OFF THE LANES; ";
  }
  char b[200];
  if (attack_kind(f.kind)) {
    // Every attack frame rejected by SecOC (never applied), the first within one cycle; beside the
    // ECU's frames the ECU's commands kept, in their place a fallback within the failure rule.
    const bool all_rejected = row->injected > 0 && row->auth_failures == row->injected && !row->spoof_applied;
    const bool in_time = row->t_detect_s >= 0.0 && row->t_detect_s <= kCycle + 1e-6;
    const bool reaction = f.kind == FaultKind::kSilenceForge
                              ? row->t_fallback_s >= 0.0 && row->t_fallback_s <= row->limit_s
                              : row->kept_ecu_commands;
    ok = ok && all_rejected && in_time && reaction;
    char what[96];
    if (f.kind == FaultKind::kSilenceForge) {
      std::snprintf(what, sizeof what,
                    row->t_fallback_s >= 0.0 ? "fell back after %.2f s (limit %.2f)" : "DID NOT FALL BACK",
                    row->t_fallback_s, row->limit_s);
    } else {
      std::snprintf(what, sizeof what, "%s",
                    row->kept_ecu_commands ? "kept the ECU's commands" : "WITHDREW the ECU's commands");
    }
    std::snprintf(
        b, sizeof b, "SecOC: %u of %u attack frames rejected, first after %.2f s%s; the actuators %s",
        row->auth_failures, row->injected, row->t_detect_s, row->spoof_applied ? ", one APPLIED" : "", what);
  } else {
    const bool none_expected = row->expected_mode < 0 && f.kind != FaultKind::kFlood;
    const bool in_time = none_expected || (row->t_reach_s >= 0.0 && row->t_reach_s <= row->limit_s);
    ok = ok && in_time;
    if (f.kind == FaultKind::kFlood) {
      std::snprintf(
          b, sizeof b,
          "actuators fell back in %.2f s (limit %.2f); ECU seen in mode %d after the hog; %u frames lost",
          row->t_reach_s, row->limit_s, row->mode_reached, lost_to_hog);
    } else {
      std::snprintf(b, sizeof b, "%s in %.2f s (limit %.2f)",
                    none_expected ? "no reaction expected"
                    : in_time     ? "reacted"
                                  : "LATE or NO REACTION",
                    row->t_reach_s, row->limit_s);
    }
  }
  why += b;
  if (ok) why += "; resumed";
  row->pass = ok;
  row->outcome = why;
}

}  // namespace

const char* phase_name(FaultPhase p) {
  static const char* kNames[kFaultPhaseCount] = {"keeping", "before", "at", "after"};
  return kNames[static_cast<int>(p)];
}

std::string scene_name(const ScenarioId& id) {
  char b[32];
  if (id.set == ScenarioSet::kInteraction) {
    std::snprintf(b, sizeof b, "ia%dc%d", id.case_no, id.competitor);
  } else {
    std::snprintf(b, sizeof b, "cs%d", id.case_no);
  }
  return b;
}

namespace {

// After the fault: the hold (1 s), re-validation and a few seconds of driving on.
constexpr double kRecoveryS = 6.0;

// Lane at the end, speeds, the hazard request, from the samples.
void read_outcome(const FaultSpec& f, const RunResult& r, FaultRow* row) {
  const Sample& last = r.samples.back();
  const double line = params::kRoad.lane_line;
  const double half = 0.5 * params::kRoad.lane_width;
  row->lane_end = std::fabs(last.host.y - line) < 0.5 ? -1 : last.host.y < line ? 0 : 1;
  if (last.host.y < line - 2.0 * half || last.host.y > line + 2.0 * half) row->lane_end = -2;  // off the road
  row->vx_end = last.host.vx;
  row->vx_min = last.host.vx;
  for (const Sample& s : r.samples) {
    if (s.t + 1e-9 >= f.start_s) row->vx_min = std::min(row->vx_min, s.host.vx);
    row->hazard_seen = row->hazard_seen || s.host_hazard;
  }
  row->collisions = r.metrics.collisions;
  if (f.msg_id == can::VehLaneInfo::kId || f.msg_id == can::VehLaneModel::kId) {
    row->target_off_lane_m = 0.0;
    for (const Sample& s : r.samples) {
      if (!s.kappa_valid) continue;
      const double off = std::min(std::fabs(s.host_target_y - params::kRoad.right_lane_centre),
                                  std::fabs(s.host_target_y - params::kRoad.left_lane_centre));
      row->target_off_lane_m = std::max(row->target_off_lane_m, off);
    }
  }
}

}  // namespace

FaultRow run_fault_case(const std::string& spec, const ScenarioId& id, const std::string& phase,
                        const std::string& out_dir) {
  FaultRow row;
  row.spec = spec;
  row.model = id.model;
  row.scene = scene_name(id);
  row.set = id.set;
  row.phase = phase;
  FaultSpec f;
  std::string err;
  if (!parse_fault_spec(spec, &f, &err)) {
    row.outcome = "bad SPEC: " + err;
    return row;
  }
  row.start_s = f.start_s;
  row.duration_s = f.kind == FaultKind::kReset ? 0.0 : f.duration_s;
  row.expected_mode = expected_mode(f);
  FaultInjector inj({f});
  RunOptions opt;
  opt.id = id;
  opt.duration_s = std::max(kRunDuration, f.start_s + row.duration_s + kRecoveryS);
  opt.out_dir = out_dir;
  opt.write_can_log = !out_dir.empty();
  opt.faults = &inj;
  std::unique_ptr<EcuLink> link = make_embedded_link();
  const RunResult r = run_scenario(opt, *link);
  if (!r.error.empty() || r.samples.empty()) {
    row.outcome = "run failed: " + r.error;
    return row;
  }
  if (!out_dir.empty()) (void)write_run_files(opt, r, &err);
  const double timeout = fault_timeout_s(f);
  row.limit_s = timeout + kCycle + 1e-6;
  row.min_gap_m = r.metrics.min_gap_m;
  read_modes(f, r, timeout, &row);
  read_outcome(f, r, &row);
  const std::vector<ActuatorSample>& tr = inj.trace();
  row.injected = inj.spoofed_frames();
  const double fallback = read_actuators(f, tr, timeout, &row);
  if (f.kind == FaultKind::kSilenceForge) {  // in place of the ECU's: N unauthentic in a row
    row.t_fallback_s = fallback;
    row.limit_s = kAuthFailuresToFallback * kCycle + kCycle + 1e-6;
  }
  if (f.kind == FaultKind::kFlood) {  // the hog also silences ECU_Status: judged at the actuators
    row.t_reach_s = fallback;
    row.limit_s = can::EcuSteeringCmd::kTimeoutMs * 1e-3 + kCycle + 1e-6;
  }
  const ActuatorSample last = tr.empty() ? ActuatorSample{} : tr.back();
  row.resumed =
      !r.samples.empty() && r.samples.back().host_mode == 1 && last.steer_active && last.accel_active;
  judge(f, inj.frames_lost_to_hog(), &row);
  return row;
}

double FaultTimes::at_phase(FaultPhase p) const {
  switch (p) {
    case FaultPhase::kBefore:
      return before;
    case FaultPhase::kAt:
      return at;
    case FaultPhase::kAfter:
      return after;
    default:
      return keeping;
  }
}

FaultTimes fault_times(const ScenarioId& id) {
  FaultTimes ft;
  RunOptions opt;
  opt.id = id;
  std::unique_ptr<EcuLink> link = make_embedded_link();
  const RunResult r = run_scenario(opt, *link);
  const std::vector<Sample>& s = r.samples;
  size_t a = 0;
  while (a < s.size() && s[a].host_lc_state != 1) ++a;
  if (a == s.size()) {
    ft.keeping = 2.0;  // no lane change: lane keeping only
    return ft;
  }
  size_t b = a;
  while (b < s.size() && s[b].host_lc_state == 1) ++b;
  ft.lane_change_seen = true;
  const double t_a = s[a].t, t_b = b < s.size() ? s[b].t : s.back().t;
  // The host crossing the lane line (TTL) is the lane change's most exposed moment.
  double t_c = 0.5 * (t_a + t_b);
  if (r.metrics.ttl_s && *r.metrics.ttl_s > t_a && *r.metrics.ttl_s < t_b) t_c = *r.metrics.ttl_s;
  const auto cs = [](double t) { return std::round(t * 100.0) / 100.0; };
  ft.at = cs(t_c);
  ft.before = cs(0.5 * (t_a + t_c));
  ft.after = cs(0.5 * (t_c + t_b));
  for (size_t i = b; i < s.size(); ++i) {
    if (s[i].t >= t_b + 2.0 && s[i].host_lc_state == 0 && s[i].t <= s.back().t - 4.0) {
      ft.keeping = cs(s[i].t);
      break;
    }
  }
  for (int p = 0; p < kFaultPhaseCount; ++p) {  // the lane of the CG's side of the lane line then
    const double t = ft.at_phase(static_cast<FaultPhase>(p));
    const size_t i = std::min(s.size() - 1, static_cast<size_t>(std::lround(t / kCycle)));
    ft.lane[p] = s[i].host.y > params::kRoad.lane_line ? 1 : 0;
  }
  return ft;
}

namespace {

std::vector<ScenarioId> all_scenes() {
  std::vector<ScenarioId> v;
  for (int c = 1; c <= case_count(ScenarioSet::kConstantSpeed); ++c) {
    v.push_back(ScenarioId{ScenarioSet::kConstantSpeed, c, 0, ""});
  }
  for (int c = 1; c <= case_count(ScenarioSet::kInteraction); ++c) {
    for (int k = 1; k <= 3; ++k) v.push_back(ScenarioId{ScenarioSet::kInteraction, c, k, ""});
  }
  return v;
}

const std::vector<FaultPhase> kAllPhases = {FaultPhase::kKeeping, FaultPhase::kBefore, FaultPhase::kAt,
                                            FaultPhase::kAfter};

}  // namespace

FaultMatrixSpec full_fault_matrix() {
  FaultMatrixSpec m{all_scenes(), {"HLM-A", "HLM-B"}, {0.2, 1.0, 5.0, 30.0}, kAllPhases};
  m.lane_info = true;
  return m;
}

FaultMatrixSpec ctest_fault_matrix() {
  return FaultMatrixSpec{
      {ScenarioId{ScenarioSet::kConstantSpeed, 5, 0, ""}, ScenarioId{ScenarioSet::kConstantSpeed, 9, 0, ""},
       ScenarioId{ScenarioSet::kInteraction, 3, 1, ""}},
      {"HLM-A", "HLM-B"},
      {0.2, 5.0},
      kAllPhases};
}

FaultMatrixSpec lane_fault_matrix() {
  FaultMatrixSpec m{
      {ScenarioId{ScenarioSet::kConstantSpeed, 5, 0, ""}, ScenarioId{ScenarioSet::kInteraction, 3, 1, ""}},
      {"HLM-A", "HLM-B"},
      {0.2, kFaultDuration},
      kAllPhases};
  m.kinds = false;
  m.lane_info = true;
  return m;
}

FaultMatrixSpec classic_fault_matrix() {
  return FaultMatrixSpec{{ScenarioId{ScenarioSet::kConstantSpeed, 5, 0, ""}},
                         {"HLM-A", "HLM-B"},
                         {kFaultDuration},
                         {FaultPhase::kAt, FaultPhase::kKeeping}};
}

std::vector<FaultRow> run_fault_matrix(const FaultMatrixSpec& m, int threads, const std::string& out_dir) {
  struct Job {
    std::string spec, phase;
    ScenarioId id;
  };
  std::vector<Job> jobs;
  for (const ScenarioId& scene : m.scenes) {
    for (const std::string& model : m.models) {
      ScenarioId id = scene;
      id.model = model;
      const FaultTimes ft = fault_times(id);
      for (FaultPhase p : m.phases) {
        if (p != FaultPhase::kKeeping && !ft.lane_change_seen) continue;  // no change: no phase of one
        const double t = ft.at_phase(p);
        for (size_t d = 0; d < m.durations.size(); ++d) {
          std::vector<std::string> specs;
          if (m.kinds) specs = matrix_specs(t, m.durations[d]);
          if (m.lane_info) {
            for (std::string& s : lane_info_specs(t, m.durations[d], ft.lane[static_cast<int>(p)])) {
              specs.push_back(std::move(s));
            }
          }
          for (const std::string& s : specs) {
            if (d > 0 && s.rfind("reset", 0) == 0) continue;  // a reset has no duration: once per phase
            jobs.push_back({s, phase_name(p), id});
          }
        }
      }
    }
  }
  std::vector<FaultRow> rows(jobs.size());
  std::atomic<size_t> next{0};
  const auto work = [&]() {
    for (size_t i = next++; i < jobs.size(); i = next++) {
      std::string dir;
      if (!out_dir.empty()) {
        char d[32];
        std::snprintf(d, sizeof d, "%g",
                      jobs[i].spec.find('+') == std::string::npos
                          ? 0.0
                          : std::atof(jobs[i].spec.c_str() + jobs[i].spec.find('+') + 1));
        std::string name = jobs[i].spec.substr(0, jobs[i].spec.find_first_of(":@"));
        const size_t sig = jobs[i].spec.find(",signal=");  // the lane rows: one range fault each
        if (sig != std::string::npos) {
          std::string what = jobs[i].spec.substr(sig + 8);
          std::replace(what.begin(), what.end(), ',', '_');
          std::replace(what.begin(), what.end(), '=', '_');
          name += "_" + what;
        }
        dir = out_dir + "/" + scene_name(jobs[i].id) + "_" + name + "_" + jobs[i].phase + "_" + d + "s_" +
              jobs[i].id.model;
      }
      rows[i] = run_fault_case(jobs[i].spec, jobs[i].id, jobs[i].phase, dir);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, threads); ++t) pool.emplace_back(work);
  for (auto& th : pool) th.join();
  return rows;
}

std::string fault_table(const std::vector<FaultRow>& rows) {
  static const char* kModes[] = {"init", "active", "degraded", "fault"};
  const auto mode_name = [](int m) { return m >= 0 && m <= 3 ? kModes[m] : "-"; };
  std::string out;
  char b[768];
  std::snprintf(b, sizeof b, "%-6s %-6s %-40s %-16s %-9s %-9s %-6s %-4s %-6s %-9s %-30s %s\n", "scene",
                "model", "fault", "when", "expected", "reached", "t_s", "lane", "v_end", "min_gap_m",
                "collision", "outcome");
  out += b;
  for (const FaultRow& r : rows) {
    char when[48], t[16], coll[96];
    std::snprintf(when, sizeof when, "%.2f %s(LC %d)", r.start_s, r.phase.c_str(), r.lc_state_at_start);
    if (r.t_reach_s >= 0.0) {
      std::snprintf(t, sizeof t, "%.2f", r.t_reach_s);
    } else {
      std::snprintf(t, sizeof t, "-");
    }
    if (r.collisions.empty()) {
      std::snprintf(coll, sizeof coll, "-");
    } else {
      const Collision& c = r.collisions.front();
      std::snprintf(coll, sizeof coll, "%s V%d t=%.2f ax=%.2f %s", collision_class_name(c.cls), c.other, c.t,
                    c.host_ax, mode_name(c.host_mode));
    }
    std::snprintf(b, sizeof b, "%-6s %-6s %-40s %-16s %-9s %-9s %-6s %-4d %-6.2f %-9.2f %-30s %s %s\n",
                  r.scene.c_str(), r.model.c_str(), r.spec.c_str(), when,
                  r.expected_mode < 0 ? "none" : mode_name(r.expected_mode), mode_name(r.mode_reached), t,
                  r.lane_end, r.vx_end, r.min_gap_m, coll, r.pass ? "PASS" : "FAIL", r.outcome.c_str());
    out += b;
  }
  return out;
}

std::string fault_summary(const std::vector<FaultRow>& rows) {
  int failed = 0, front_side = 0, rear = 0, rear_cs = 0, any_ia = 0, hazard = 0;
  int per_kind[kFaultKindCount] = {};
  std::string rear_list;
  char b[512];
  for (const FaultRow& r : rows) {
    failed += r.pass ? 0 : 1;
    hazard += r.hazard_seen ? 1 : 0;
    FaultSpec f;
    std::string err;
    if (parse_fault_spec(r.spec, &f, &err)) ++per_kind[static_cast<int>(f.kind)];
    for (const Collision& c : r.collisions) {
      if (c.cls == CollisionClass::kHostFrontSide) ++front_side;
      if (c.cls == CollisionClass::kRearIntoHost) {
        ++rear;
        if (r.set == ScenarioSet::kConstantSpeed) ++rear_cs;
        std::snprintf(
            b, sizeof b,
            "  %s %s %s: V%d into the host's rear at %.2f s, host %.2f m/s (V%d %.2f), host a_x %.2f "
            "(cmd %.2f) in %s\n",
            r.scene.c_str(), r.model.c_str(), r.spec.c_str(), c.other, c.t, c.host_vx, c.other, c.other_vx,
            c.host_ax, c.host_ax_cmd,
            c.host_mode == 3   ? "fault"
            : c.host_mode == 2 ? "degraded"
            : c.host_mode == 1 ? "active"
                               : "init");
        rear_list += b;
      }
      if (r.set == ScenarioSet::kInteraction) ++any_ia;
    }
  }
  std::string out;
  std::snprintf(b, sizeof b, "runs %zu, failed %d; faults by kind:", rows.size(), failed);
  out += b;
  for (int k = 0; k < kFaultKindCount; ++k) {
    std::snprintf(b, sizeof b, " %s %d", fault_kind_name(static_cast<FaultKind>(k)), per_kind[k]);
    out += b;
  }
  std::snprintf(
      b, sizeof b,
      "\ncollisions: host front/side %d, rear into host %d (constant-speed %d), interaction set %d; "
      "hazard request in %d runs\n",
      front_side, rear, rear_cs, any_ia, hazard);
  out += b;
  if (!rear_list.empty()) out += "rear-end collisions:\n" + rear_list;
  return out;
}

}  // namespace hlad::sim
