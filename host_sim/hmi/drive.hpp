// A person in the loop (`hlad-sim drive`, `hlad-sim replay`): a driver steers and accelerates V2
// (the competitor, replacing its IDM, as in the paper's Table V experiments) or V1 (the host's
// actuators take the person's commands while the ECU keeps running, a human reference drive as in
// Table III). The closed loop is run_scenario's; the driver is called once per 10 ms cycle.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "host_sim/hmi/inputs.hpp"
#include "host_sim/loop/driver.hpp"
#include "host_sim/loop/simulation.hpp"

namespace hlad::sim {

struct DriveOptions {
  ScenarioId id;  // id.competitor: V2's IDM when V1 is driven (ignored for V2)
  int driven = kDrivenNeighbour;
  double duration_s = kRunDuration;
  std::string out_dir;        // empty: write nothing
  std::string inputs_path;    // scripted inputs instead of live ones
  bool exact_inputs = false;  // replay: row k is step k, the run ends after the last row
  std::string mapping_path;   // empty: the built-in gamepad mapping
  bool window = true;         // the SDL view (needs a display)
  bool realtime = true;       // pace at 100 Hz wall time (live input always is)
  std::string screenshot;     // BMP of the window at screenshot_at (s)
  double screenshot_at = 0.0;
  // Called with every input row as it is recorded (on the drive's thread): lets a caller follow a
  // live drive by its steps rather than by the wall clock.
  std::function<void(const InputRow&)> on_input;
};

// Per-sample ECU internals the dashboard shows and trajectory.csv appends (v2_kappa, apf_risk).
struct EcuDiag {
  double v2_kappa = -1.0;  // the ECU's kappa estimate of track 2 (V2), -1 while it has none
  double apf_risk = 0.0;   // the APF risk of the target-side neighbour (Eq. 23-24)
};

struct DriveResult {
  RunResult run;
  std::vector<InputRow> inputs;
  std::vector<EcuDiag> diag;   // one per sample
  bool stopped_early = false;  // the person quit (q, Esc, window closed)
  int controller_removals = 0;
  std::string message;  // the last input notice
  std::string error;
};

DriveResult run_drive(const DriveOptions& opt);
// trajectory.csv (+ v2_kappa, apf_risk), metrics.json (+ the drive's facts), can.log (during the
// run), inputs.csv and drive.json (what replay needs) into opt.out_dir.
bool write_drive_files(const DriveOptions& opt, const DriveResult& r, std::string* err);

// drive.json read back (replay).
bool read_drive_json(const std::string& path, DriveOptions* opt, std::string* err);

// "" when the two files are byte-identical, else where they first differ.
std::string compare_files(const std::string& a, const std::string& b);

}  // namespace hlad::sim
