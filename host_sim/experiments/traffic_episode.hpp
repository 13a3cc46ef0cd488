// One traffic episode (docs/traffic.md, "Episode"): a seed, SUMO's warm-up, the host inserted
// among the traffic, a fixed duration, driven by hlad's ECU over CAN (embedded or HIL, with the
// faults of `hlad-sim run --fault` on the same bus path) or by SUMO's own driver; its files
// in DIR/<seed>/ and its row of the study's summary.
#pragma once

#include <string>
#include <vector>

#include "host_sim/experiments/traffic_metrics.hpp"
#include "host_sim/loop/faults.hpp"
#include "host_sim/sumo/road.hpp"
#include "host_sim/sumo/sumo_api.hpp"

namespace hlad::sim {

enum class TrafficDriver { kHlad, kLc2013, kSl2015 };
enum class LcModel { kLc2013, kSl2015 };

const char* driver_name(TrafficDriver d);  // hlad | lc2013 | sl2015
const char* lc_model_name(LcModel m);      // lc2013 | sl2015
bool parse_driver(const std::string& text, TrafficDriver* out);
bool parse_lc_model(const std::string& text, LcModel* out);

// What the study varies: who drives the host and in which traffic.
struct TrafficCell {
  TrafficDriver driver = TrafficDriver::kHlad;
  std::string model = "HLM-A";          // hlad's parameter set; "" for SUMO's drivers
  std::string density = "medium";       // light | medium | dense, or "file:NAME" for --demand
  LcModel lc_model = LcModel::kLc2013;  // the traffic's lane-change model
  bool operator<(const TrafficCell& o) const;
  bool operator==(const TrafficCell& o) const { return !(*this < o) && !(o < *this); }
};
std::string cell_name(const TrafficCell& c);  // e.g. hlad_HLM-A_medium_lc2013, lc2013_dense_lc2013

inline constexpr double kSumoStep =
    0.1;  // s | choice: SUMO's common step for vehicle dynamics; 10 ECU cycles
inline constexpr double kLc2013Duration =
    4.0;  // s | choice: LC2013's lateral speed = SL2015's default maxSpeedLat, 1 m/s over 4 m
inline constexpr double kLateralResolution = 0.8;  // m | choice: five sublanes per 4 m lane (SL2015)
inline constexpr double kTrafficDuration = 120.0;  // s, the default episode

struct EpisodeOptions {
  TrafficCell cell;
  int seed = 1;
  double duration_s = kTrafficDuration;
  double warmup_s = 0.0;                                  // SUMO time before the host enters
  const road::TrafficRoad* road = &road::default_road();  // --road (host_sim/sumo/road.hpp)
  std::string net;                                        // the road's .net.xml
  std::string host_add;                                   // demand/host.add.xml
  std::string traffic_add;                                // demand/traffic.add.xml; "" with a user's demand
  std::string routes;                                     // the density's .rou.xml or the user's demand
  std::string out_dir;                                    // DIR/<seed>; "" writes nothing
  // hlad's ECU: embedded default, or HIL over SocketCAN (as `hlad-sim run --can`).
  std::string can_iface, ecu_path;
  bool realtime = false;
  std::vector<FaultSpec> faults;
  // Through TraCI: a sumo-gui server runs each reloaded episode without waiting for its play button.
  bool gui_start = false;
};

// SUMO's command-line options for the episode.
std::vector<std::string> sumo_args(const EpisodeOptions& o);

// The summary.csv row of one episode, and the rows of its lane changes.
inline constexpr const char* kSummaryHeader =
    "seed,driver,model,density,lc_model,collisions,min_gap_m,min_ttc_s,ttc_below_1p5_s,lane_changes,aborts,"
    "lc_duration_mean_s,peak_ay_mps2,mean_speed_mps,stuck_s,max_imposed_decel_mps2,lc_started,peak_jerk_mps3,"
    "mode_changes,mode_max,sumo_collisions,rect_collisions,traffic_collisions";
inline constexpr const char* kLaneChangeHeader =
    "seed,driver,model,density,lc_model,from_lane,to_lane,t_start_s,t_cross_s,t_end_s,duration_s,new_"
    "follower,"
    "imposed_decel_mps2";

struct EpisodeResult {
  std::string error;  // non-empty: the episode failed (no files to trust)
  TrafficMetrics metrics;
  int mode_changes = 0, mode_max = 0;  // the ECU's; SUMO's drivers: 0
  // Vehicles within the watch range whose size the ECU's plausibility check refuses (a user's
  // demand with a 16.5 m trailer: the ECU never becomes active or degrades while it is in a slot).
  int outside_ecu_ranges = 0;
  double simulated_s = 0.0;  // warm-up and episode
  std::string summary_row;   // kSummaryHeader's columns
  std::vector<std::string> lane_change_rows;
};

// Runs the episode on `api` (loaded fresh by this call); writes trajectory.csv, metrics.json and
// (hlad) can.log into o.out_dir.
EpisodeResult run_episode(SumoApi& api, const EpisodeOptions& o);

}  // namespace hlad::sim
