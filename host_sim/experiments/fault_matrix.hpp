// make faults: the fault matrix (every fault kind x a lane change in progress and lane keeping x
// both models) in the embedded default, with the checks asserted by tests/faults:
//   no collision (min_gap_m > 0); the safe mode reached within the message timeout plus one cycle
//   (for the bus hog, which also silences ECU_Status, the actuators' fallback within the command
//   timeout plus one cycle); attacks on the commands (spoof, forge, replay, silence+forge)
//   detected by the actuators' SecOC check within one cycle and never applied: beside the ECU's
//   frames the actuators keep applying the ECU's commands, in place of them they fall back within
//   actuator_fallback_failures cycles; normal operation (active) again when the fault has ended.
#pragma once

#include <string>
#include <vector>

#include "host_sim/loop/faults.hpp"

namespace hlad::sim {

struct FaultRow {
  std::string spec, model, phase;  // phase: "changing" (lane change in progress) | "keeping"
  double start_s = 0.0, duration_s = 0.0;
  int lc_state_at_start = 0;  // ECU_Status LC_STATE when the fault starts (observed)
  int expected_mode = -1;     // expected_mode(): 0 init, 2 degraded, 3 fault, -1 none
  int mode_reached = 1;       // the mode column's most severe value during the fault
  double t_reach_s = -1.0;    // time from the fault's start to the expected reaction
  double limit_s = 0.0;       // the bound on t_reach_s (timeout + one cycle)
  double min_gap_m = 0.0;
  bool resumed = false;             // active (mode 1, requests applied) at the end of the run
  uint32_t e2e_counter_errors = 0;  // at the actuator side, during the run
  bool spoof_applied = false;       // a spoofed request reached the actuators
  uint32_t injected = 0;            // attack frames put on the bus
  uint32_t auth_failures = 0;       // of them rejected by the actuators' SecOC check, during the run
  double t_detect_s = -1.0;         // from the fault's start to the first rejected attack frame
  bool kept_ecu_commands = false;   // attack beside the ECU's frames: never withdrawn meanwhile
  double t_fallback_s = -1.0;       // attack in place of the ECU's frames: to the withdrawal
  bool pass = false;
  std::string outcome;
};

// The matrix's SPECs for a fault starting at start_s lasting duration_s (one per kind).
std::vector<std::string> matrix_specs(double start_s, double duration_s);
// One run: constant-speed case `case_no` (the matrix: 5) of `model` for 15 s with the fault;
// out_dir empty: no files.
FaultRow run_fault_case(const std::string& spec, const std::string& model, const std::string& phase,
                        const std::string& out_dir, int case_no = 5);
// The whole matrix on `threads` threads (deterministic: each run is independent).
std::vector<FaultRow> run_fault_matrix(int threads, const std::string& out_dir);
std::string fault_table(const std::vector<FaultRow>& rows);

inline constexpr double kFaultDuration = 1.0;  // s

// When the faults start, per model, from a fault-free run of the same case (so a recalibration
// that moves the lane change keeps the phases true): `changing` is when the host crosses the lane
// line during the first lane change (LC_STATE = 1; its middle if it does not cross), `keeping` the
// first time at least 2 s after it with LC_STATE = 0 and at least 4 s of run left (the recovery
// must fit), else 10 s.
struct FaultTimes {
  double changing = 2.0;
  double keeping = 10.0;
  bool lane_change_seen = false;
};
FaultTimes fault_times(const std::string& model);

}  // namespace hlad::sim
