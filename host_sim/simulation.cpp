// The closed loop: plant + sensors + actuator E2E <-> CAN <-> ECU, per 10 ms cycle.
#include "host_sim/simulation.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "host_sim/drive.hpp"
#include "host_sim/faults.hpp"
#include "host_sim/vehicle_bus.hpp"

namespace hlad::sim {

RunResult run_scenario(const RunOptions& opt, EcuLink& link) {
  RunResult r;
  std::string err = validate(opt.id);
  if (!err.empty()) {
    r.error = err;
    return r;
  }
  if (!link.start(opt.id.model, &err)) {
    r.error = err;
    return r;
  }
  CanLog log;
  if (!opt.out_dir.empty() && opt.write_can_log) {
    if (!make_dirs(opt.out_dir) || !log.open(opt.out_dir + "/can.log", link.iface())) {
      r.error = opt.out_dir + "/can.log: cannot write (" + std::strerror(errno) + ")";
      link.stop();
      return r;
    }
  }

  const InitialConditions ic = initial_conditions(opt.id);
  Vehicle host, v2, v3;
  host.state = ic.host;
  v2.state = ic.v2;
  v3.state = ic.v3;
  const bool interaction = opt.id.set == ScenarioSet::kInteraction;
  Competitor competitor(competitor_params(interaction ? opt.id.competitor : 2));

  SensorPublisher sensors;
  ActuatorGateway actuators;
  const int cycles = static_cast<int>(std::lround(opt.duration_s * 1e6 / kCycleUs));
  const int substeps = static_cast<int>(std::lround(kCycleUs * 1e-6 / kPlant.dt));
  r.samples.reserve(static_cast<size_t>(cycles) + 1);
  std::vector<hal::CanFrame> tx, rx;
  int progress_pct = -1;

  for (int k = 0; k <= cycles; ++k) {
    const uint64_t now_us = static_cast<uint64_t>(k) * kCycleUs;
    if (k < cycles) {
      // 1. The vehicle's frames due in this cycle, then the lock-step SYNC.
      tx.clear();
      sensors.publish(static_cast<uint32_t>(k), WorldView{&host, &v2, &v3}, &tx);
      tx.push_back(SensorPublisher::sync_frame(static_cast<uint32_t>(k), 0));
      if (opt.faults != nullptr) opt.faults->to_ecu(static_cast<double>(now_us) * 1e-6, &tx);
      for (const auto& f : tx) {
        if (link.send(f)) ++r.facts.frames_sent;
        log.log(now_us, f);
      }
      // 2. One ECU cycle; its frames go through the actuator side's E2E check.
      rx.clear();
      if (!link.cycle(static_cast<uint32_t>(k), now_us, &rx)) ++r.facts.missed_cycles;
      if (opt.faults != nullptr) opt.faults->from_ecu(static_cast<double>(now_us) * 1e-6, &rx);
      for (const auto& f : rx) {
        ++r.facts.frames_received;
        log.log(now_us, f);
        actuators.on_frame(f, now_us);
      }
      actuators.supervise(now_us);
      if (opt.faults != nullptr) opt.faults->observe(static_cast<double>(now_us) * 1e-6, actuators);
    }
    // 3. The sample at t_k: plant state at t_k with the ECU's answer to it.
    const CommandState& c = actuators.commands();
    Sample s;
    s.t = static_cast<double>(now_us) * 1e-6;
    s.host = host.state;
    s.host_delta_f = host.steer.angle();
    s.host_ax_cmd = actuators.accel_target();
    s.host_kappa = c.kappa;
    s.kappa_valid = c.status_valid;
    s.host_mode = c.mode;
    s.host_decision = c.decision;
    s.v2 = v2.state;
    s.v3 = v3.state;
    s.host_ax = host.powertrain.accel();
    s.host_delta_cmd = actuators.steer_target();
    s.host_yaw_rate = host.yaw_rate();
    s.host_lc_state = c.lc_state;
    s.host_target_y = c.target_y;
    s.v2_ax = v2.ax_applied;
    s.v2_triggered = competitor.triggered() ? 1 : 0;
    r.facts.mode_max = std::max(r.facts.mode_max, c.mode);
    r.samples.push_back(s);
    if (k == cycles) break;
    DriverCommand drv;
    if (opt.driver != nullptr) {
      drv = opt.driver->command(s);
      if (drv.stop) break;
    }
    const bool human_host = opt.driver != nullptr && opt.driven == 1;
    const bool human_v2 = opt.driver != nullptr && opt.driven == 2;

    // 4. The plant over the next 10 ms at 1 ms: host actuators + body, the competitor's IDM.
    for (int i = 0; i < substeps; ++i) {
      const double t = s.t + i * kPlant.dt;
      double a2 = 0.0;
      if (interaction && !human_v2) {
        competitor.set_time(t);
        a2 = competitor.update(host.state, host.lateral_speed(), host.geom.length, v2.state,
                               v2.geom.length);
      }
      if (human_host) host.step_with_actuators(drv.delta_cmd, drv.ax_cmd, kPlant.dt);
      else host.step_with_actuators(actuators.steer_target(), actuators.accel_target(), kPlant.dt);
      if (human_v2) v2.step_with_actuators(drv.delta_cmd, drv.ax_cmd, kPlant.dt);
      else v2.step_direct(a2, 0.0, kPlant.dt);
      v3.step_direct(0.0, 0.0, kPlant.dt);
    }
    if (opt.progress) {
      const int pct = (k * 100) / cycles;
      if (pct / 10 != progress_pct / 10) {
        std::fprintf(stderr, "\r%s: %3d%% (t = %5.2f s)", run_name(opt.id).c_str(), pct, s.t);
        progress_pct = pct;
      }
    }
  }
  if (opt.progress) std::fprintf(stderr, "\r%s: 100%%                \n", run_name(opt.id).c_str());
  link.stop();
  log.close();
  const E2ECounters& e = actuators.e2e();
  r.facts.e2e_checksum_errors = e.checksum_errors;
  r.facts.e2e_counter_errors = e.counter_errors;
  r.facts.command_timeouts = e.timeouts;
  r.facts.competitor_trigger_s = competitor.trigger_time();
  r.facts.transport = link.transport();
  r.metrics = compute_metrics(r.samples);
  return r;
}

bool write_run_files(const RunOptions& opt, const RunResult& r, std::string* err) {
  if (opt.out_dir.empty()) return true;
  if (!make_dirs(opt.out_dir)) {
    *err = opt.out_dir + ": cannot create (" + std::strerror(errno) + ")";
    return false;
  }
  const std::string traj = opt.out_dir + "/trajectory.csv";
  if (!write_trajectory_csv(traj, r.samples)) {
    *err = traj + ": cannot write (" + std::strerror(errno) + ")";
    return false;
  }
  const std::string mj = opt.out_dir + "/metrics.json";
  if (!write_text(mj, metrics_json(opt.id, r.metrics, r.facts))) {
    *err = mj + ": cannot write (" + std::strerror(errno) + ")";
    return false;
  }
  return true;
}

}  // namespace hlad::sim
