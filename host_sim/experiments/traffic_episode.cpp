// One traffic episode (host_sim/experiments/traffic_episode.hpp).
#include "host_sim/experiments/traffic_episode.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <sstream>
#include <tuple>

#include "firmware/supervisor/supervisor.hpp"
#include "host_sim/loop/simulation.hpp"
#include "host_sim/loop/vehicle_bus.hpp"
#include "host_sim/sumo/object_selection.hpp"
#include "host_sim/sumo/road.hpp"
#include "host_sim/sumo/sumo_traffic.hpp"
#include "host_sim/sumo/sumo_world.hpp"

namespace hlad::sim {

const char* driver_name(TrafficDriver d) {
  switch (d) {
    case TrafficDriver::kHlad:
      return "hlad";
    case TrafficDriver::kLc2013:
      return "lc2013";
    default:
      return "sl2015";
  }
}

const char* lc_model_name(LcModel m) {
  return m == LcModel::kLc2013 ? "lc2013" : "sl2015";
}

bool parse_driver(const std::string& text, TrafficDriver* out) {
  for (TrafficDriver d : {TrafficDriver::kHlad, TrafficDriver::kLc2013, TrafficDriver::kSl2015}) {
    if (text == driver_name(d)) {
      *out = d;
      return true;
    }
  }
  return false;
}

bool parse_lc_model(const std::string& text, LcModel* out) {
  for (LcModel m : {LcModel::kLc2013, LcModel::kSl2015}) {
    if (text == lc_model_name(m)) {
      *out = m;
      return true;
    }
  }
  return false;
}

bool TrafficCell::operator<(const TrafficCell& o) const {
  return std::make_tuple(density, static_cast<int>(lc_model), static_cast<int>(driver), model) <
         std::make_tuple(o.density, static_cast<int>(o.lc_model), static_cast<int>(o.driver), o.model);
}

std::string cell_name(const TrafficCell& c) {
  std::string n = driver_name(c.driver);
  if (c.driver == TrafficDriver::kHlad) n += "_" + c.model;
  std::string density = c.density;
  for (char& ch : density) {
    if (ch == ':' || ch == '/') ch = '-';
  }
  return n + "_" + density + "_" + lc_model_name(c.lc_model);
}

namespace {

std::string num(double v, int prec) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

}  // namespace

std::vector<std::string> sumo_args(const EpisodeOptions& o) {
  std::string add = o.host_add;
  if (!o.traffic_add.empty()) add += "," + o.traffic_add;
  // The end leaves room for a late insertion of the host.
  const std::string end = num(o.warmup_s + o.duration_s + 120.0, 1);
  std::vector<std::string> a = {"-n", o.net, "-a", add, "-r", o.routes, "--seed", std::to_string(o.seed),
                                "--step-length", num(kSumoStep, 3), "--begin", "0", "--end", end,
                                // Every contact is a collision, and SUMO keeps the vehicles in the run.
                                "--collision.action", "warn", "--collision.mingap-factor", "0",
                                // A stuck vehicle stays stuck (no teleport out of a jam).
                                "--time-to-teleport", "-1", "--no-step-log", "true", "--duration-log.disable",
                                "true", "--xml-validation", "never"};
  if (o.gui_start) a.push_back("--start");
  if (o.cell.lc_model == LcModel::kLc2013) {
    a.insert(a.end(), {"--lanechange.duration", num(kLc2013Duration, 1)});
  } else {
    a.insert(a.end(), {"--lateral-resolution", num(kLateralResolution, 2)});
  }
  return a;
}

namespace {

std::string opt_csv(const std::optional<double>& v, int prec) {
  return v ? num(*v, prec) : "";
}
std::string opt_json(const std::optional<double>& v, int prec) {
  return v ? num(*v, prec) : "null";
}

// One row of trajectory.csv: the host, the ECU's status (hlad) and the object slots.
struct TrajectoryRow {
  double t = 0.0;
  VehicleState host;
  const Sample* ecu = nullptr;  // hlad's sample at t, nullptr for SUMO's drivers
  const SlotSample* slots = nullptr;
};

constexpr const char* kTrajectoryHead =
    "t,host_x,host_y,host_vx,host_yaw,host_lane,host_mode,host_decision,host_lc_state,host_ax_cmd,host_delta_"
    "f,"
    "host_target_y";

bool write_trajectory(const std::string& path, const std::vector<TrajectoryRow>& rows, int lanes) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fputs(kTrajectoryHead, f);
  for (int k = 0; k < kObjectSlots; ++k) {
    std::fprintf(f, ",s%d_id,s%d_track,s%d_x,s%d_y,s%d_vx,s%d_yaw_rate,s%d_length,s%d_width", k, k, k, k, k,
                 k, k, k);
  }
  std::fputc('\n', f);
  for (const TrajectoryRow& r : rows) {
    std::fprintf(f, "%.2f,%.4f,%.4f,%.4f,%.6f,%d", r.t, r.host.x, r.host.y, r.host.vx, r.host.yaw,
                 road::lane_of(r.host.y, lanes));
    if (r.ecu != nullptr) {
      std::fprintf(f, ",%d,%d,%d,%.4f,%.6f,%.3f", r.ecu->host_mode, r.ecu->host_decision,
                   r.ecu->host_lc_state, r.ecu->host_ax_cmd, r.ecu->host_delta_f, r.ecu->host_target_y);
    } else {
      std::fputs(",,,,,,", f);
    }
    for (int k = 0; k < kObjectSlots; ++k) {
      if (k < r.slots->count) {
        const WorldObject& o = r.slots->object[k];
        std::fprintf(f, ",%s,%u,%.4f,%.4f,%.4f,%.6f,%.2f,%.2f", r.slots->id[k].c_str(), o.track_id, o.state.x,
                     o.state.y, o.state.vx, o.yaw_rate, o.geom.length, o.geom.width);
      } else {
        std::fputs(",,,,,,,,", f);
      }
    }
    std::fputc('\n', f);
  }
  return std::fclose(f) == 0;
}

std::string metrics_text(const EpisodeOptions& o, const EpisodeResult& r, const RunFacts* facts, double t0) {
  const TrafficMetrics& m = r.metrics;
  std::ostringstream j;
  j << "{\n";
  j << "  \"seed\": " << o.seed << ",\n";
  j << "  \"driver\": \"" << driver_name(o.cell.driver) << "\",\n";
  j << "  \"model\": " << (o.cell.driver == TrafficDriver::kHlad ? "\"" + o.cell.model + "\"" : "null")
    << ",\n";
  j << "  \"density\": \"" << o.cell.density << "\",\n";
  j << "  \"lc_model\": \"" << lc_model_name(o.cell.lc_model) << "\",\n";
  j << "  \"road\": \"" << o.road->name << "\",\n";
  j << "  \"duration_s\": " << num(m.duration_s, 2) << ",\n";
  j << "  \"warmup_s\": " << num(o.warmup_s, 1) << ",\n";
  j << "  \"host_entered_at_sumo_s\": " << num(t0, 1) << ",\n";
  j << "  \"sumo_step_s\": " << num(kSumoStep, 2) << ",\n";
  j << "  \"collisions\": " << m.collisions << ",\n";
  j << "  \"sumo_collisions\": " << m.sumo_collisions << ",\n";
  j << "  \"rect_collisions\": " << m.rect_collisions << ",\n";
  j << "  \"traffic_collisions\": " << m.traffic_collisions << ",\n";
  j << "  \"min_gap_m\": " << num(m.min_gap_m, 3) << ",\n";
  if (!m.min_gap_with.empty()) {
    j << "  \"min_gap_at_s\": " << num(m.min_gap_t, 2) << ",\n";
    j << "  \"min_gap_with\": \"" << m.min_gap_with << "\",\n";
  }
  j << "  \"min_ttc_s\": " << opt_json(m.min_ttc_s, 3) << ",\n";
  if (m.min_ttc_s) {
    j << "  \"min_ttc_at_s\": " << num(m.min_ttc_t, 2) << ",\n";
    j << "  \"min_ttc_with\": \"" << m.min_ttc_with << "\",\n";
    j << "  \"min_ttc_host_is\": \"" << (m.min_ttc_host_behind ? "behind" : "ahead") << "\",\n";
  }
  j << "  \"ttc_below_1p5_s\": " << num(m.ttc_below_s, 1) << ",\n";
  j << "  \"lane_changes_started\": " << m.lc_started << ",\n";
  j << "  \"lane_changes_completed\": " << m.lc_completed << ",\n";
  j << "  \"lane_changes_aborted\": " << m.lc_aborted << ",\n";
  j << "  \"lc_duration_mean_s\": " << opt_json(m.lc_duration_mean_s, 2) << ",\n";
  j << "  \"peak_ay_mps2\": " << num(m.peak_ay_mps2, 3) << ",\n";
  j << "  \"peak_jerk_mps3\": " << num(m.peak_jerk_mps3, 3) << ",\n";
  j << "  \"mean_speed_mps\": " << num(m.mean_speed_mps, 3) << ",\n";
  j << "  \"stuck_s\": " << num(m.stuck_s, 1) << ",\n";
  j << "  \"max_imposed_decel_mps2\": " << opt_json(m.max_imposed_decel_mps2, 3) << ",\n";
  j << "  \"lane_change_list\": [";
  for (size_t i = 0; i < m.lane_changes.size(); ++i) {
    const LaneChange& lc = m.lane_changes[i];
    j << (i ? ",\n    " : "\n    ") << "{\"from_lane\": " << lc.from_lane << ", \"to_lane\": " << lc.to_lane
      << ", \"t_start_s\": " << num(lc.t_start, 2) << ", \"t_cross_s\": " << num(lc.t_cross, 2)
      << ", \"t_end_s\": " << opt_json(lc.t_end, 2) << ", \"new_follower\": \"" << lc.new_follower
      << "\", \"imposed_decel_mps2\": " << opt_json(lc.imposed_decel, 3) << "}";
  }
  j << (m.lane_changes.empty() ? "" : "\n  ") << "],\n";
  j << "  \"ecu_mode_changes\": " << r.mode_changes << ",\n";
  j << "  \"ecu_mode_max\": " << r.mode_max << ",\n";
  j << "  \"vehicles_outside_ecu_ranges\": " << r.outside_ecu_ranges << ",\n";
  if (facts != nullptr) {
    j << "  \"transport\": \"" << facts->transport << "\",\n";
    j << "  \"frames_sent\": " << facts->frames_sent << ",\n";
    j << "  \"frames_received\": " << facts->frames_received << ",\n";
    j << "  \"e2e_checksum_errors\": " << facts->e2e_checksum_errors << ",\n";
    j << "  \"e2e_counter_errors\": " << facts->e2e_counter_errors << ",\n";
    j << "  \"command_timeouts\": " << facts->command_timeouts << ",\n";
    j << "  \"missed_cycles\": " << facts->missed_cycles << ",\n";
  }
  j << "  \"faults\": [";
  for (size_t i = 0; i < o.faults.size(); ++i) j << (i ? ", " : "") << "\"" << o.faults[i].text << "\"";
  j << "]\n}\n";
  return j.str();
}

std::string summary_row(const EpisodeOptions& o, const EpisodeResult& r) {
  const TrafficMetrics& m = r.metrics;
  const bool hlad = o.cell.driver == TrafficDriver::kHlad;
  std::ostringstream s;
  s << o.seed << ',' << driver_name(o.cell.driver) << ',' << (hlad ? o.cell.model : "") << ','
    << o.cell.density << ',' << lc_model_name(o.cell.lc_model) << ',' << m.collisions << ','
    << num(m.min_gap_m, 3) << ',' << opt_csv(m.min_ttc_s, 3) << ',' << num(m.ttc_below_s, 1) << ','
    << m.lc_completed << ',' << m.lc_aborted << ',' << opt_csv(m.lc_duration_mean_s, 2) << ','
    << num(m.peak_ay_mps2, 3) << ',' << num(m.mean_speed_mps, 3) << ',' << num(m.stuck_s, 1) << ','
    << opt_csv(m.max_imposed_decel_mps2, 3) << ',' << m.lc_started << ',' << num(m.peak_jerk_mps3, 3) << ','
    << (hlad ? std::to_string(r.mode_changes) : "") << ',' << (hlad ? std::to_string(r.mode_max) : "") << ','
    << m.sumo_collisions << ',' << m.rect_collisions << ',' << m.traffic_collisions;
  return s.str();
}

std::vector<std::string> lane_change_rows(const EpisodeOptions& o, const TrafficMetrics& m) {
  std::vector<std::string> rows;
  for (const LaneChange& lc : m.lane_changes) {
    std::ostringstream s;
    s << o.seed << ',' << driver_name(o.cell.driver) << ','
      << (o.cell.driver == TrafficDriver::kHlad ? o.cell.model : "") << ',' << o.cell.density << ','
      << lc_model_name(o.cell.lc_model) << ',' << lc.from_lane << ',' << lc.to_lane << ','
      << num(lc.t_start, 2) << ',' << num(lc.t_cross, 2) << ',' << opt_csv(lc.t_end, 2) << ','
      << opt_csv(lc.duration(), 2) << ',' << lc.new_follower << ',' << opt_csv(lc.imposed_decel, 3);
    rows.push_back(s.str());
  }
  return rows;
}

// The distinct vehicles whose length or width lies outside VEH_ObjInfo's plausibility ranges.
int outside_ecu_ranges(const TrafficTrace& trace) {
  const supervisor::MessageCheck* info = nullptr;
  for (const supervisor::MessageCheck& c : supervisor::kChecks) {
    if (c.id == can::VehObjInfo0::kId) info = &c;
  }
  if (info == nullptr) return 0;
  const supervisor::SignalRange& len = info->range[1];  // YAW_RATE, LENGTH, WIDTH
  const supervisor::SignalRange& wid = info->range[2];
  std::set<std::string> seen;
  for (const TrafficStep& s : trace.steps) {
    for (const TrafficVehicle& v : s.others) {
      if (v.length < len.lo.to_double() || v.length > len.hi.to_double() || v.width < wid.lo.to_double() ||
          v.width > wid.hi.to_double()) {
        seen.insert(v.id);
      }
    }
  }
  return static_cast<int>(seen.size());
}

// The ECU's mode changes after it first became active (a clean run: none).
void count_modes(const std::vector<Sample>& samples, EpisodeResult* r) {
  bool active = false;
  int last = -1;
  for (const Sample& s : samples) {
    r->mode_max = std::max(r->mode_max, s.host_mode);
    if (active && s.host_mode != last) ++r->mode_changes;
    if (s.host_mode == 1) active = true;
    last = s.host_mode;
  }
}

bool finish_files(const EpisodeOptions& o, const std::vector<TrajectoryRow>& rows, EpisodeResult* r,
                  const RunFacts* facts, double t0) {
  r->summary_row = summary_row(o, *r);
  r->lane_change_rows = lane_change_rows(o, r->metrics);
  if (o.out_dir.empty()) return true;
  const std::string traj = o.out_dir + "/trajectory.csv", mj = o.out_dir + "/metrics.json";
  if (!make_dirs(o.out_dir) || !write_trajectory(traj, rows, o.road->lanes)) {
    r->error = traj + ": cannot write (" + std::strerror(errno) + ")";
    return false;
  }
  if (!write_text(mj, metrics_text(o, *r, facts, t0))) {
    r->error = mj + ": cannot write (" + std::strerror(errno) + ")";
    return false;
  }
  return true;
}

void run_hlad(const EpisodeOptions& o, SumoTraffic& traffic, double t0, EpisodeResult* out) {
  SumoWorld world(traffic, static_cast<size_t>(std::lround(o.duration_s * 1e6 / kCycleUs)));
  RunOptions ro;
  ro.id.model = o.cell.model;
  ro.duration_s = o.duration_s;
  ro.out_dir = o.out_dir;
  ro.world = &world;
  // The default road is the paper's (nullptr); the others are given with their lanes and limit.
  const RoadSpec road_spec = road::spec(*o.road);
  if (o.road != &road::default_road()) ro.road = &road_spec;
  FaultInjector injector(o.faults);
  if (!o.faults.empty()) ro.faults = &injector;
  // On more than two lanes the ECU drives the keep-right rule, as the three-lane scenes do.
  std::unique_ptr<EcuLink> link = !o.can_iface.empty() ? make_hil_link(o.can_iface, o.ecu_path, o.realtime)
                                  : o.road->keep_right ? make_scene_link(ScenarioSet::kHighway, o.cell.model)
                                                       : make_embedded_link();
  const RunResult r = run_scenario(ro, *link);
  if (!r.error.empty() || !world.error().empty()) {
    out->error = !world.error().empty() ? world.error() : r.error;
    return;
  }
  if (r.facts.missed_cycles > 0) {
    out->error =
        "the ECU missed " + std::to_string(r.facts.missed_cycles) + " cycles (" + r.facts.transport + ")";
    return;
  }
  TrafficTrace& trace = traffic.trace();
  for (TrafficStep& s : trace.steps) {
    const size_t j = static_cast<size_t>(std::lround(s.t / (kCycleUs * 1e-6)));
    if (j >= r.samples.size()) continue;
    s.mode = r.samples[j].host_mode, s.decision = r.samples[j].host_decision,
    s.lc_state = r.samples[j].host_lc_state;
  }
  out->metrics = traffic_metrics(trace);
  out->outside_ecu_ranges = outside_ecu_ranges(trace);
  count_modes(r.samples, out);
  std::vector<TrajectoryRow> rows;
  const std::vector<SlotSample>& slots = world.slots();
  rows.reserve(r.samples.size());
  for (size_t j = 0; j < r.samples.size() && j < slots.size(); ++j) {
    rows.push_back(TrajectoryRow{r.samples[j].t, r.samples[j].host, &r.samples[j], &slots[j]});
  }
  finish_files(o, rows, out, &r.facts, t0);
}

// The slots an ECU would have had at a SUMO step (SUMO's drivers: for trajectory.csv).
SlotSample slots_at(const SumoTraffic& traffic, double lateral_speed) {
  const std::vector<TrackedVehicle>& others = traffic.others();
  std::vector<SlotCandidate> where;
  for (const TrackedVehicle& o : others) where.push_back(SlotCandidate{o.v.state.x, o.v.state.y});
  const VehicleState& h = traffic.host().state;
  SlotSample s;
  s.t = traffic.t();
  for (int k : order_objects(h.x, h.y, lateral_speed, where, road::kSensorRange, traffic.road().lanes)) {
    if (s.count == kObjectSlots) break;
    const TrackedVehicle& o = others[static_cast<size_t>(k)];
    WorldObject& w = s.object[s.count];
    w.track_id = o.track_id;
    w.state = o.v.state;
    w.geom.length = o.v.length, w.geom.width = o.v.width;
    w.yaw_rate = o.yaw_rate;
    w.ax = o.v.accel;
    s.id[s.count++] = o.v.id;
  }
  return s;
}

void run_sumo_driver(const EpisodeOptions& o, SumoTraffic& traffic, double t0, EpisodeResult* out) {
  const int steps = static_cast<int>(std::lround(o.duration_s / kSumoStep));
  std::vector<SlotSample> slots;
  slots.reserve(static_cast<size_t>(steps) + 1);
  std::vector<VehicleState> hosts;
  double last_y = traffic.host().state.y;
  slots.push_back(slots_at(traffic, 0.0));
  hosts.push_back(traffic.host().state);
  for (int k = 1; k <= steps; ++k) {
    if (!traffic.step(nullptr)) {
      out->error = traffic.error();
      return;
    }
    const VehicleState& h = traffic.host().state;
    slots.push_back(slots_at(traffic, (h.y - last_y) / kSumoStep));
    hosts.push_back(h);
    last_y = h.y;
  }
  std::vector<TrajectoryRow> rows;
  for (size_t k = 0; k < slots.size(); ++k)
    rows.push_back(TrajectoryRow{slots[k].t, hosts[k], nullptr, &slots[k]});
  out->metrics = traffic_metrics(traffic.trace());
  finish_files(o, rows, out, nullptr, t0);
}

}  // namespace

EpisodeResult run_episode(SumoApi& api, const EpisodeOptions& o) {
  EpisodeResult out;
  SumoTraffic traffic(api);
  TrafficSetup setup;
  setup.sumo_args = sumo_args(o);
  setup.step_s = kSumoStep;
  setup.warmup_s = o.warmup_s;
  setup.hlad_drives = o.cell.driver == TrafficDriver::kHlad;
  setup.road = o.road;
  if (!traffic.start(setup, &out.error)) return out;
  const double entered = api.time();  // SUMO's time when the host entered
  if (setup.hlad_drives) {
    run_hlad(o, traffic, entered, &out);
  } else {
    run_sumo_driver(o, traffic, entered, &out);
  }
  out.simulated_s = entered + o.duration_s;
  return out;
}

}  // namespace hlad::sim
