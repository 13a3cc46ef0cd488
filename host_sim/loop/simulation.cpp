// The closed loop: plant + sensors + actuator E2E <-> CAN <-> ECU, per 10 ms cycle.
#include "host_sim/loop/simulation.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <memory>

#include "firmware/secoc/test_key.hpp"
#include "host_sim/loop/faults.hpp"
#include "host_sim/loop/scripted_world.hpp"
#include "host_sim/loop/vehicle_bus.hpp"

namespace hlad::sim {
namespace {

double seconds(uint64_t us) {
  return static_cast<double>(us) * 1e-6;
}

// One run's parts and the phases of its 10 ms cycle.
class ClosedLoop {
 public:
  ClosedLoop(const RunOptions& opt, EcuLink& link, World& world, RunResult* r)
      : opt_(opt), link_(link), world_(world), r_(*r) {
    host_.state = world.host_start();
    sensors_.set_road(&road_);
    sensors_.provision(secoc::testing::kTestKey);  // the simulator's vehicle: the test key
    actuators_.provision(secoc::testing::kTestKey);
  }

  // The run's road; false (and why in err) when its spec is unsound.
  // The world's host start is in the road frame; the plant's state is in the ground frame.
  bool set_road(const RoadSpec& spec, std::string* err) {
    *err = road_.configure(spec);
    if (!err->empty()) return false;
    const VehicleState start = world_.host_start();
    double x = 0.0, y = 0.0, heading = 0.0, kappa = 0.0, dkappa = 0.0;
    road_.pose_at(start.x, &x, &y, &heading, &kappa, &dkappa);
    road_.to_ground(start.x, start.y, &x, &y);
    host_.state = VehicleState{start.vx, start.yaw + heading, x, y};
    return true;
  }
  // The host's lane now, in the road frame.
  LaneView lane_view() const { return road_.view(host_.state.x, host_.state.y, host_.state.yaw); }

  bool open_log(std::string* err) {
    if (opt_.out_dir.empty() || !opt_.write_can_log) return true;
    if (make_dirs(opt_.out_dir) && log_.open(opt_.out_dir + "/can.log", link_.iface())) return true;
    *err = opt_.out_dir + "/can.log: cannot write (" + std::strerror(errno) + ")";
    return false;
  }

  // The vehicle's frames due in cycle k and the lock-step SYNC to the ECU; one ECU cycle; its
  // frames through the actuator side's E2E check.
  void exchange(uint32_t k, uint64_t now_us) {
    tx_.clear();
    sensors_.set_available(actuators_.steer_following(), actuators_.accel_following());
    sensors_.publish(k, host_, world_.objects(), &tx_);
    tx_.push_back(SensorPublisher::sync_frame(k, 0));
    if (opt_.faults != nullptr) opt_.faults->to_ecu(seconds(now_us), &tx_);
    for (const auto& f : tx_) {
      if (link_.send(f)) ++r_.facts.frames_sent;
      log_.log(now_us, f);
    }
    rx_.clear();
    if (!link_.cycle(k, now_us, &rx_)) ++r_.facts.missed_cycles;
    if (opt_.faults != nullptr) opt_.faults->from_ecu(seconds(now_us), &rx_);
    for (const auto& f : rx_) {
      ++r_.facts.frames_received;
      log_.log(now_us, f);
      actuators_.on_frame(f, now_us);
    }
    actuators_.supervise(now_us);
    if (opt_.faults != nullptr) opt_.faults->observe(seconds(now_us), actuators_);
  }

  // The plant state at now_us with the ECU's answer to it (the v2/v3 columns: the world's first
  // two objects).
  Sample sample(uint64_t now_us) const {
    const CommandState& c = actuators_.commands();
    const std::vector<WorldObject>& objects = world_.objects();
    Sample s;
    s.t = seconds(now_us);
    s.host = road_.to_road(host_.state);
    s.host_delta_f = host_.steer.angle();
    s.host_ax_cmd = actuators_.accel_target();
    s.host_kappa = c.kappa;
    s.kappa_valid = c.status_valid;
    s.host_mode = c.mode;
    s.host_decision = c.decision;
    if (!objects.empty()) {
      s.v2 = objects[0].state;
      s.v2_ax = objects[0].ax;
      s.v2_triggered = objects[0].reacting ? 1 : 0;
    }
    if (objects.size() > 1) s.v3 = objects[1].state;
    s.host_ax = host_.powertrain.accel();
    s.host_delta_cmd = actuators_.steer_target();
    s.host_yaw_rate = host_.yaw_rate();  // the body's (ground frame)
    s.host_lc_state = c.lc_state;
    s.host_target_y = c.target_y;
    s.host_hazard = c.hazard;
    return s;
  }

  // The plant from t over the next 10 ms at 1 ms: the host's actuators and body (under the ECU's
  // commands, or a driver's), the world with the host's pose at the start of each step.
  void integrate(double t, const DriverCommand* host_cmd) {
    const int substeps = static_cast<int>(std::lround(kCycleUs * 1e-6 / kPlant.dt));
    for (int i = 0; i < substeps; ++i) {
      const HostPose pose = host_pose();
      if (host_cmd != nullptr) {
        host_.step_with_actuators(host_cmd->delta_cmd, host_cmd->ax_cmd, kPlant.dt);
      } else {
        host_.step_with_actuators(actuators_.steer_target(), actuators_.accel_target(), kPlant.dt);
      }
      world_.advance(t + i * kPlant.dt, kPlant.dt, pose);
    }
  }

  // The host in the road frame, as the world's objects are.
  HostPose host_pose() const {
    const VehicleState d =
        single_track_derivative(host_.state, 0.0, host_.delta_applied, host_.geom, host_.disturbance);
    double dd = 0.0, dyaw = 0.0;
    road_.road_rates(host_.state, d.x, d.y, d.yaw, &dd, &dyaw);
    return HostPose{road_.to_road(host_.state), dd, host_.geom.length};
  }
  // The host in the ground frame (the plant's own state).
  const VehicleState& host_ground() const { return host_.state; }

  void finish() {
    link_.stop();
    log_.close();
    const E2ECounters& e = actuators_.e2e();
    r_.facts.e2e_checksum_errors = e.checksum_errors;
    r_.facts.e2e_counter_errors = e.counter_errors;
    r_.facts.command_timeouts = e.timeouts;
    const std::vector<WorldObject>& objects = world_.objects();
    r_.facts.competitor_trigger_s = objects.empty() ? -1.0 : objects[0].reacting_since_s;
    r_.facts.transport = link_.transport();
    r_.metrics = compute_metrics(r_.samples);
  }

 private:
  const RunOptions& opt_;
  EcuLink& link_;
  World& world_;
  RunResult& r_;
  Vehicle host_;
  Road road_;
  SensorPublisher sensors_;
  ActuatorGateway actuators_;
  CanLog log_;
  std::vector<hal::CanFrame> tx_, rx_;
};

// A progress line on stderr every 10 %.
class Progress {
 public:
  Progress(bool on, std::string name) : on_(on), name_(std::move(name)) {}
  void at(int k, int cycles, double t) {
    const int pct = (k * 100) / cycles;
    if (!on_ || pct / 10 == last_ / 10) return;
    std::fprintf(stderr, "\r%s: %3d%% (t = %5.2f s)", name_.c_str(), pct, t);
    last_ = pct;
  }
  void done() const {
    if (on_) std::fprintf(stderr, "\r%s: 100%%                \n", name_.c_str());
  }

 private:
  bool on_;
  std::string name_;
  int last_ = -1;
};

}  // namespace

RunResult run_scenario(const RunOptions& opt, EcuLink& link) {
  RunResult r;
  std::string err = validate(opt.id);
  if (!err.empty()) {
    r.error = err;
    return r;
  }
  std::unique_ptr<ScriptedWorld> scripted;
  if (opt.world == nullptr) scripted = std::make_unique<ScriptedWorld>(opt.id);
  World& world = opt.world != nullptr ? *opt.world : *scripted;
  if (!link.start(opt.id.model, &err)) {
    r.error = err;
    return r;
  }
  ClosedLoop loop(opt, link, world, &r);
  if (!loop.set_road(opt.road != nullptr ? *opt.road : scenario_road(opt.id), &r.error) ||
      !loop.open_log(&r.error)) {
    link.stop();
    return r;
  }
  const int cycles = static_cast<int>(std::lround(opt.duration_s * 1e6 / kCycleUs));
  r.samples.reserve(static_cast<size_t>(cycles) + 1);
  r.lane.reserve(static_cast<size_t>(cycles) + 1);
  r.ground.reserve(static_cast<size_t>(cycles) + 1);
  Progress progress(opt.progress, run_name(opt.id));
  for (int k = 0; k <= cycles; ++k) {
    const uint64_t now_us = static_cast<uint64_t>(k) * kCycleUs;
    if (k < cycles) loop.exchange(static_cast<uint32_t>(k), now_us);
    const Sample s = loop.sample(now_us);
    r.facts.mode_max = std::max(r.facts.mode_max, s.host_mode);
    r.samples.push_back(s);
    r.lane.push_back(loop.lane_view());
    r.ground.push_back(loop.host_ground());
    if (k == cycles) break;
    DriverCommand drv;
    if (opt.driver != nullptr) {
      drv = opt.driver->command(s);
      if (drv.stop) break;
      const std::vector<WorldObject>& objects = world.objects();
      if (opt.driven == kDrivenNeighbour && (objects.empty() || !world.take_over(objects[0].track_id, drv))) {
        r.error = "this world cannot hand V2 over to a driver";
        break;
      }
    }
    const bool drives_host = opt.driver != nullptr && opt.driven == kDrivenHost;
    loop.integrate(s.t, drives_host ? &drv : nullptr);
    progress.at(k, cycles, s.t);
  }
  progress.done();
  loop.finish();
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
