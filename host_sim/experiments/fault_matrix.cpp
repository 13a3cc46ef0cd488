// The fault matrix (host_sim/fault_matrix.hpp).
#include "host_sim/experiments/fault_matrix.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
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
      // The ECU's own frames of 1.75 s before (175 frames: the next COUNTER, the truncated freshness
      // inside the window, so that only the MAC over the full value rejects them).
      "replay:ECU_SteeringCmd" + at + ",by=1.75",
      "silence+forge:ECU_SteeringCmd" + at,  // the ECU's frames suppressed, forged ones instead
  };
}

namespace {

constexpr double kCycle = 0.01;  // s, one control cycle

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
    if (hit && row->t_reach_s < 0.0 && f.kind != FaultKind::kFlood) row->t_reach_s = s.t - f.start_s;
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
  bool ok = row->min_gap_m > 0.0 && row->resumed;
  std::string why;
  if (row->min_gap_m <= 0.0) why += "COLLISION; ";
  if (!row->resumed) why += "not active again at the end; ";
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
    const bool in_time = row->t_reach_s >= 0.0 && row->t_reach_s <= row->limit_s;
    ok = ok && in_time;
    if (f.kind == FaultKind::kFlood) {
      std::snprintf(
          b, sizeof b,
          "actuators fell back in %.2f s (limit %.2f); ECU seen in mode %d after the hog; %u frames lost",
          row->t_reach_s, row->limit_s, row->mode_reached, lost_to_hog);
    } else {
      std::snprintf(b, sizeof b, "%s in %.2f s (limit %.2f)", in_time ? "reacted" : "LATE or NO REACTION",
                    row->t_reach_s, row->limit_s);
    }
  }
  why += b;
  if (ok) why += "; resumed";
  row->pass = ok;
  row->outcome = why;
}

}  // namespace

FaultRow run_fault_case(const std::string& spec, const std::string& model, const std::string& phase,
                        const std::string& out_dir, int case_no) {
  FaultRow row;
  row.spec = spec;
  row.model = model;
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
  opt.id.set = ScenarioSet::kConstantSpeed;
  opt.id.case_no = case_no;
  opt.id.model = model;
  opt.out_dir = out_dir;
  opt.write_can_log = !out_dir.empty();
  opt.faults = &inj;
  std::unique_ptr<EcuLink> link = make_embedded_link();
  const RunResult r = run_scenario(opt, *link);
  if (!r.error.empty()) {
    row.outcome = "run failed: " + r.error;
    return row;
  }
  if (!out_dir.empty()) (void)write_run_files(opt, r, &err);
  const double timeout = fault_timeout_s(f);
  row.limit_s = timeout + kCycle + 1e-6;
  row.min_gap_m = r.metrics.min_gap_m;
  read_modes(f, r, timeout, &row);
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

FaultTimes fault_times(const std::string& model) {
  FaultTimes ft;
  RunOptions opt;
  opt.id.set = ScenarioSet::kConstantSpeed;
  opt.id.case_no = 5;
  opt.id.model = model;
  std::unique_ptr<EcuLink> link = make_embedded_link();
  const RunResult r = run_scenario(opt, *link);
  const std::vector<Sample>& s = r.samples;
  size_t a = 0;
  while (a < s.size() && s[a].host_lc_state != 1) ++a;
  if (a == s.size()) return ft;  // no lane change: the defaults (the table shows LC_STATE)
  size_t b = a;
  while (b < s.size() && s[b].host_lc_state == 1) ++b;
  ft.lane_change_seen = true;
  const double t_a = s[a].t, t_b = b < s.size() ? s[b].t : s.back().t;
  // The host crossing the lane line (TTL) is the lane change's most exposed moment.
  double t_c = 0.5 * (t_a + t_b);
  if (r.metrics.ttl_s && *r.metrics.ttl_s > t_a && *r.metrics.ttl_s < t_b) t_c = *r.metrics.ttl_s;
  ft.changing = std::round(t_c * 100.0) / 100.0;
  for (size_t i = b; i < s.size(); ++i) {
    if (s[i].t >= t_b + 2.0 && s[i].host_lc_state == 0 && s[i].t <= s.back().t - 4.0) {
      ft.keeping = std::round(s[i].t * 100.0) / 100.0;
      break;
    }
  }
  return ft;
}

std::vector<FaultRow> run_fault_matrix(int threads, const std::string& out_dir) {
  struct Job {
    std::string spec, model, phase;
  };
  std::vector<Job> jobs;
  for (const char* model : {"HLM-A", "HLM-B"}) {
    const FaultTimes ft = fault_times(model);
    for (int p = 0; p < 2; ++p) {
      const double t = p == 0 ? ft.changing : ft.keeping;
      for (const std::string& s : matrix_specs(t, kFaultDuration)) {
        jobs.push_back({s, model, p == 0 ? "changing" : "keeping"});
      }
    }
  }
  std::vector<FaultRow> rows(jobs.size());
  std::atomic<size_t> next{0};
  const auto work = [&]() {
    for (size_t i = next++; i < jobs.size(); i = next++) {
      std::string dir;
      if (!out_dir.empty()) {
        std::string name = jobs[i].spec.substr(0, jobs[i].spec.find_first_of(":@"));
        dir = out_dir + "/" + name + "_" + jobs[i].phase + "_" + jobs[i].model;
      }
      rows[i] = run_fault_case(jobs[i].spec, jobs[i].model, jobs[i].phase, dir);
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
  char b[512];
  std::snprintf(b, sizeof b, "%-40s %-6s %-20s %-9s %-9s %-8s %-9s %s\n", "fault", "model", "when",
                "expected", "reached", "time_s", "min_gap_m", "outcome");
  out += b;
  for (const FaultRow& r : rows) {
    char when[48], t[16];
    std::snprintf(when, sizeof when, "%.2f %s(LC %d)", r.start_s, r.phase.c_str(), r.lc_state_at_start);
    if (r.t_reach_s >= 0.0) {
      std::snprintf(t, sizeof t, "%.2f", r.t_reach_s);
    } else {
      std::snprintf(t, sizeof t, "-");
    }
    std::snprintf(b, sizeof b, "%-40s %-6s %-20s %-9s %-9s %-8s %-9.2f %s %s\n", r.spec.c_str(),
                  r.model.c_str(), when, r.expected_mode < 0 ? "none" : mode_name(r.expected_mode),
                  mode_name(r.mode_reached), t, r.min_gap_m, r.pass ? "PASS" : "FAIL", r.outcome.c_str());
    out += b;
  }
  return out;
}

}  // namespace hlad::sim
