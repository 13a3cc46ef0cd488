// The fault matrix (hlad-sim faults, make faults; docs/model.md, "Minimal-risk manoeuvres"): every
// fault kind x when it starts (lane keeping, before the lane line, at it, after it) x how long it
// lasts (0.2, 1, 5, 30 s) x both models x the scenes of the constant-speed set (a V2 that never
// brakes) and the interaction set (IDM competitors that do), in the embedded default. Each row:
// the mode reached and when, the lane and speed at the end, the min gap, who hit whom. The checks
// (asserted by tests/faults on a subset):
//   the host never hits anything with its front or side; in the interaction set no collision at
//   all; a rear-end collision in the constant-speed set is listed with the host's deceleration
//   and mode (the reason); the safe mode reached within the message timeout plus one cycle (the
//   bus hog, which also silences ECU_Status: the actuators' fallback within the command timeout
//   plus one cycle); attacks on the commands (spoof, forge, replay, silence+forge) detected by the
//   actuators' SecOC check within one cycle and never applied: beside the ECU's frames the
//   actuators keep applying the ECU's commands, in place of them they fall back within
//   actuator_fallback_failures cycles; normal operation (active) again when the fault has ended.
#pragma once

#include <string>
#include <vector>

#include "host_sim/loop/faults.hpp"
#include "host_sim/loop/metrics.hpp"
#include "host_sim/loop/scenario.hpp"

namespace hlad::sim {

// When a fault starts, relative to the host's first lane change of the fault-free run.
enum class FaultPhase : uint8_t { kKeeping = 0, kBefore, kAt, kAfter };
inline constexpr int kFaultPhaseCount = 4;
const char* phase_name(FaultPhase p);  // "keeping" | "before" | "at" | "after"

struct FaultRow {
  std::string spec, scene, model, phase;  // scene: cs5, ia3c1 (scene_name)
  ScenarioSet set = ScenarioSet::kConstantSpeed;
  double start_s = 0.0, duration_s = 0.0;
  int lc_state_at_start = 0;  // ECU_Status LC_STATE when the fault starts (observed)
  int expected_mode = -1;     // expected_mode(): 0 init, 2 degraded, 3 fault, -1 none
  int mode_reached = 1;       // the mode column's most severe value during the fault
  double t_reach_s = -1.0;    // time from the fault's start to the expected reaction
  double limit_s = 0.0;       // the bound on t_reach_s (timeout + one cycle)
  double min_gap_m = 0.0;
  std::vector<Collision> collisions;  // who hit whom (first contact per vehicle)
  int lane_end = -1;                  // 0 right, 1 left, -1 on the line
  double vx_end = 0.0;                // m/s at the end of the run
  double vx_min = 0.0;                // m/s, the lowest speed after the fault started
  bool hazard_seen = false;           // ECU_Status HAZARD_REQ during the run
  bool resumed = false;               // active (mode 1, requests applied) at the end of the run
  // A fault of the lane camera's frames: TARGET_Y's largest distance from a lane centre of the
  // road over the run (a command toward a lane that does not exist fails the row); -1 other faults.
  double target_off_lane_m = -1.0;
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
// Bad lane info (docs/model.md, "Road geometry"), range faults on the lane camera's frames: no
// lanes (LANE_COUNT 0), a lane that does not exist (LANE_INDEX 2 of the two), a lane too wide and
// one too narrow (LANE_WIDTH 6 and 2 m), a curvature beyond the function's roads (LANE_CURVATURE
// 12 1/km, an 83 m radius), and the index of the other lane while the car stays where it is
// (`lane`: the host's lane at start_s; a jump without a lateral move). Each is rejected by the
// check rows: degraded, like any range fault of the lane info.
std::vector<std::string> lane_info_specs(double start_s, double duration_s, int lane);
// A short name of a scene (set, case, competitor): cs5, ia3c1.
std::string scene_name(const ScenarioId& id);
// One run of scene `id` (its model included) with the fault, long enough for the fault and the
// recovery after it; out_dir empty: no files.
FaultRow run_fault_case(const std::string& spec, const ScenarioId& id, const std::string& phase,
                        const std::string& out_dir);

// What a matrix spans.
struct FaultMatrixSpec {
  std::vector<ScenarioId> scenes;  // model ignored: every scene runs with each of `models`
  std::vector<std::string> models;
  std::vector<double> durations;  // s; a reset has none (one row per phase)
  std::vector<FaultPhase> phases;
  bool kinds = true;       // the rows of matrix_specs (one per fault kind)
  bool lane_info = false;  // the rows of lane_info_specs
};
// The whole matrix (make faults): every constant-speed case, every interaction case with every
// competitor, both models, every duration and phase.
FaultMatrixSpec full_fault_matrix();
// The subset ctest asserts: every kind x phase x both sets x both models (constant-speed cases 5
// and 9, interaction case 3 with Competitor-1), durations 0.2 and 5 s.
FaultMatrixSpec ctest_fault_matrix();
// The matrix before the minimal-risk work: constant-speed case 5, at the line and lane keeping,
// 1 s (36 rows).
FaultMatrixSpec classic_fault_matrix();
// Bad lane info alone (ctest too): constant-speed case 5 and interaction case 3 with Competitor-1,
// both models, every phase, 0.2 and 1 s (the full matrix has these rows at every duration).
FaultMatrixSpec lane_fault_matrix();

// The matrix on `threads` threads (deterministic: each run is independent).
std::vector<FaultRow> run_fault_matrix(const FaultMatrixSpec& m, int threads, const std::string& out_dir);
std::string fault_table(const std::vector<FaultRow>& rows);
// Counts: runs, faults by kind, collisions by class and set, failures; the rear-end list.
std::string fault_summary(const std::vector<FaultRow>& rows);

inline constexpr double kFaultDuration = 1.0;  // s, the classic matrix's duration

// When the faults start, per scene and model, from a fault-free run (so a recalibration that moves
// the lane change keeps the phases true): `at` when the host crosses the lane line during its
// first lane change (LC_STATE = 1; its middle if it does not cross), `before` halfway from the
// change's start to the line, `after` halfway from the line to the change's end, `keeping` the
// first time at least 2 s after the change with LC_STATE = 0 (else 10 s). Without a lane change
// only `keeping` (2 s) exists.
struct FaultTimes {
  double before = 1.0, at = 2.0, after = 3.0;
  double keeping = 10.0;
  bool lane_change_seen = false;
  int lane[kFaultPhaseCount] = {0, 0, 0, 0};  // the host's lane (CG) at each phase's start
  double at_phase(FaultPhase p) const;
};
FaultTimes fault_times(const ScenarioId& id);

}  // namespace hlad::sim
