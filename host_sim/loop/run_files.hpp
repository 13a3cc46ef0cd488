// Writers and readers of a run's files: trajectory.csv (100 Hz, fixed leading columns),
// metrics.json, can.log (candump -l format), and metrics.csv rows.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "hal/can.hpp"
#include "host_sim/loop/metrics.hpp"
#include "host_sim/loop/scenario.hpp"

namespace hlad::sim {

// The fixed leading columns of trajectory.csv (host_sim/README.md), then the extras.
inline constexpr const char* kTrajectoryHeader =
    "t,host_x,host_y,host_vx,host_yaw,host_delta_f,host_ax_cmd,host_kappa,host_mode,"
    "host_decision,v2_x,v2_y,v2_vx,v2_yaw,v3_x,v3_y,v3_vx,v3_yaw,"
    "host_ax,host_delta_cmd,host_yaw_rate,host_lc_state,host_target_y,v2_ax,v2_triggered";
inline constexpr const char* kMetricsCsvHeader =
    "set,case,model,competitor,ttl_s,lct_s,sy_m,vx_max_mps,vx_avg_mps,kappa_avg,min_gap_m";

bool write_trajectory_csv(const std::string& path, const std::vector<Sample>& samples);

// A trajectory file read back as named columns.
struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> cols;
  const std::vector<double>* col(const std::string& name) const;
};
// "" on success, else the error (names the file and the line).
std::string read_csv(const std::string& path, Table* out);

// Extra run facts for metrics.json.
struct RunFacts {
  uint32_t frames_sent = 0;      // by the simulator
  uint32_t frames_received = 0;  // from the ECU
  uint32_t e2e_checksum_errors = 0;
  uint32_t e2e_counter_errors = 0;
  uint32_t command_timeouts = 0;
  uint32_t missed_cycles = 0;  // HIL: cycles whose ECU frames did not arrive in time
  int mode_max = 0;
  double competitor_trigger_s = -1.0;
  std::string transport = "loopback";
};

std::string metrics_json(const ScenarioId& id, const Metrics& m, const RunFacts& f);
bool write_text(const std::string& path, const std::string& text);
// One metrics.csv row (empty field where the paper writes "--").
std::string metrics_csv_row(const ScenarioId& id, const Metrics& m);
// Human-readable summary printed by `hlad-sim run`.
std::string metrics_text(const ScenarioId& id, const Metrics& m, const RunFacts& f);

// candump -l: "(sec.usec) IFACE ID#DATA".
class CanLog {
 public:
  ~CanLog();
  bool open(const std::string& path, const std::string& iface);
  void log(uint64_t t_us, const hal::CanFrame& f);
  bool is_open() const { return file_ != nullptr; }
  void close();

 private:
  std::FILE* file_ = nullptr;
  std::string iface_;
};

// mkdir -p; false (errno set) on failure.
bool make_dirs(const std::string& path);

}  // namespace hlad::sim
