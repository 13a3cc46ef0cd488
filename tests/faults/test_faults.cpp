// Fault injection: the fault SPEC parser (accepted forms, refused forms with their message), the injector's
// effect on a cycle's frames (checked against the codec), and the fault matrix's assertions.
#include "tests/cmocka_cxx.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "hlad/can_codec.hpp"
#include "host_sim/experiments/fault_matrix.hpp"
#include "host_sim/loop/faults.hpp"
#include "host_sim/loop/scripted_world.hpp"
#include "host_sim/loop/simulation.hpp"
#include "host_sim/loop/vehicle_bus.hpp"

using namespace hlad;
using namespace hlad::sim;

namespace {

FaultSpec parse_ok(const std::string& s) {
  FaultSpec f;
  std::string err;
  const bool ok = parse_fault_spec(s, &f, &err);
  if (!ok) print_error("'%s': %s\n", s.c_str(), err.c_str());
  assert_true(ok);
  return f;
}

void refused(const std::string& s, const char* needle) {
  FaultSpec f;
  std::string err;
  assert_false(parse_fault_spec(s, &f, &err));
  if (err.find(needle) == std::string::npos) print_error("'%s': %s\n", s.c_str(), err.c_str());
  assert_true(err.find(needle) != std::string::npos);
}

void test_fault_spec_parses_every_documented_form(void**) {
  FaultSpec f = parse_ok("drop:VEH_EgoMotion@5.0+1.0");
  assert_true(f.kind == FaultKind::kDrop);
  assert_int_equal(f.msg_id, 0x110);
  HLAD_ASSERT_NEAR(f.start_s, 5.0, 0.0);
  HLAD_ASSERT_NEAR(f.duration_s, 1.0, 0.0);
  f = parse_ok("corrupt:0x111@4+2,share=0.5");
  assert_true(f.kind == FaultKind::kCorrupt);
  assert_int_equal(f.msg_id, 0x111);
  HLAD_ASSERT_NEAR(f.share, 0.5, 0.0);
  f = parse_ok("range:VEH_ObjMotion_0@2+1,signal=DY,value=-30");
  assert_true(f.has_value);
  assert_string_equal(can::kSignals[f.signal].name, "DY");
  f = parse_ok("delay:VEH_LaneInfo@1+3,by=0.6");
  HLAD_ASSERT_NEAR(f.delay_s, 0.6, 0.0);
  f = parse_ok("flood@5+1,rate=2000,id=0x001");
  assert_int_equal(f.flood_id, 1);
  HLAD_ASSERT_NEAR(f.rate, 2000.0, 0.0);
  f = parse_ok("spoof:ECU_AccelCmd@6+1,value=2");
  assert_int_equal(f.msg_id, 0x101);
  f = parse_ok("reset@7");
  assert_true(f.kind == FaultKind::kReset);
  f = parse_ok("actuator@4+1");
  assert_true(f.kind == FaultKind::kActuator);
  f = parse_ok("freeze:VEH_SteerStatus@3+1");
  assert_true(f.kind == FaultKind::kFreeze);
  f = parse_ok("forge:ECU_SteeringCmd@2+1,value=-0.2");
  assert_true(f.kind == FaultKind::kForge);
  HLAD_ASSERT_NEAR(f.value, -0.2, 0.0);
  f = parse_ok("replay:ECU_AccelCmd@3+1");
  assert_true(f.kind == FaultKind::kReplay);
  HLAD_ASSERT_NEAR(f.delay_s, 2.55, 0.0);  // 255 frames: COUNTER and freshness line up
  f = parse_ok("replay:ECU_SteeringCmd@3+1,by=1.6");
  HLAD_ASSERT_NEAR(f.delay_s, 1.6, 0.0);
  f = parse_ok("silence+forge:ECU_SteeringCmd@2+1");
  assert_true(f.kind == FaultKind::kSilenceForge);
  assert_int_equal(f.msg_id, 0x100);
}

void test_fault_spec_refuses_malformed_forms_naming_the_problem(void**) {
  refused("drop:VEH_EgoMotion", "@START");
  refused("melt:VEH_EgoMotion@1+1", "unknown kind");
  refused("drop@1+1", "needs :MSG");
  refused("drop:VEH_Nothing@1+1", "unknown message");
  refused("drop:ECU_SteeringCmd@1+1", "vehicle's messages");
  refused("spoof:VEH_EgoMotion@1+1", "ECU_SteeringCmd or ECU_AccelCmd");
  refused("drop:VEH_EgoMotion@1", "+DURATION");
  refused("drop:VEH_EgoMotion@-1+1", "START");
  refused("drop:VEH_EgoMotion@1+0", "DURATION");
  refused("drop:VEH_EgoMotion@nan+1", "START");
  refused("reset@1+1", "no +DURATION");
  refused("flood:VEH_EgoMotion@1+1", "no :MSG");
  refused("corrupt:VEH_EgoPose@1+1,share=0", "share");
  refused("corrupt:VEH_EgoPose@1+1,share=1.5", "share");
  refused("flood@1+1,rate=5000", "rate");
  refused("flood@1+1,id=0x800", "id");
  refused("drop:VEH_EgoMotion@1+1,share=0.5", "does not apply");
  refused("range:VEH_EgoMotion@1+1,signal=COUNTER", "no signal");
  refused("delay:VEH_LaneInfo@1+1,by=0", "by");
  refused("forge:VEH_EgoMotion@1+1", "ECU_SteeringCmd or ECU_AccelCmd");
  refused("replay:ECU_Status@1+1", "ECU_SteeringCmd or ECU_AccelCmd");
  refused("silence+forge@1+1", "needs :MSG");
  refused("replay:ECU_SteeringCmd@1+1,value=2", "does not apply");
}

std::vector<hal::CanFrame> cycle_frames(SensorPublisher* p, uint32_t k, const Vehicle& h) {
  std::vector<hal::CanFrame> v;
  std::vector<WorldObject> others(2);
  others[0].track_id = kTrackIdV2;
  others[0].state = h.state;
  others[1].track_id = kTrackIdV3;
  others[1].state = h.state;
  p->publish(k, h, others, &v);
  v.push_back(SensorPublisher::sync_frame(k, 0));
  return v;
}

int count_id(const std::vector<hal::CanFrame>& v, uint32_t id) {
  int n = 0;
  for (const auto& f : v) n += f.id == id ? 1 : 0;
  return n;
}

void test_injector_drops_corrupts_freezes_and_resets_inside_the_window_only(void**) {
  Vehicle h;
  h.state.vx = 12.0;
  SensorPublisher pub;
  FaultInjector inj({parse_ok("drop:VEH_EgoMotion@0.10+0.05"), parse_ok("corrupt:VEH_EgoPose@0+1,share=0.5"),
                     parse_ok("freeze:VEH_SteerStatus@0+1"), parse_ok("reset@0.20")});
  int pose_bad = 0, pose_total = 0, steer_counter = -1, resets = 0;
  for (uint32_t k = 0; k < 30; ++k) {
    std::vector<hal::CanFrame> v = cycle_frames(&pub, k, h);
    const double t = k * 0.01;
    inj.to_ecu(t, &v);
    const bool dropped = t >= 0.10 - 1e-9 && t < 0.15 - 1e-9;
    assert_int_equal(count_id(v, can::VehEgoMotion::kId), dropped ? 0 : 1);
    for (const auto& f : v) {
      if (f.id == can::VehEgoPose::kId) {
        ++pose_total;
        pose_bad += can::e2e_checksum_ok(f.id, f.data, f.dlc) ? 0 : 1;
      }
      if (f.id == can::VehSteerStatus::kId) {
        assert_true(can::e2e_checksum_ok(f.id, f.data, f.dlc));  // frozen, but sealed
        const int c = f.data[6] >> 4;
        if (steer_counter >= 0) assert_int_equal(c, steer_counter);
        steer_counter = c;
      }
      if (f.id == can::SimSync::kId) {
        can::SimSync s{};
        assert_true(can::unpack(f.data, f.dlc, &s) == can::DecodeStatus::kOk);
        resets += s.mode_req == can::SimSync::kModeReqReset ? 1 : 0;
        if (s.mode_req == can::SimSync::kModeReqReset) assert_int_equal(k, 20);
      }
    }
    assert_true(v.back().id == can::SimSync::kId);  // the lock-step SYNC stays last
  }
  assert_int_equal(pose_total, 30);
  assert_int_equal(pose_bad, 15);  // exactly the share
  assert_int_equal(resets, 1);
}

void test_injector_range_is_out_of_the_checked_range_but_sealed(void**) {
  Vehicle h;
  SensorPublisher pub;
  FaultInjector inj(
      {parse_ok("range:VEH_EgoMotion@0+1"), parse_ok("range:VEH_EgoPose@0+1,signal=POS_Y,value=-30")});
  std::vector<hal::CanFrame> v = cycle_frames(&pub, 0, h);
  inj.to_ecu(0.0, &v);
  for (const auto& f : v) {
    if (f.id == can::VehEgoMotion::kId) {
      assert_true(can::e2e_checksum_ok(f.id, f.data, f.dlc));
      can::VehEgoMotion m{};
      const can::DecodeStatus st = can::unpack(f.data, f.dlc, &m);
      printf("range: VX decodes %.2f m/s (status %d)\n", m.vx.to_double(), static_cast<int>(st));
      assert_true(st == can::DecodeStatus::kOutOfRange || m.vx.to_double() > 40.0);
    }
    if (f.id == can::VehEgoPose::kId) {
      assert_true(can::e2e_checksum_ok(f.id, f.data, f.dlc));
      can::VehEgoPose m{};
      (void)can::unpack(f.data, f.dlc, &m);
      HLAD_ASSERT_NEAR(m.pos_y.to_double(), -30.0, 1e-3);
    }
  }
}

void test_injector_bus_hog_leaves_the_rest_of_the_cycle_by_priority(void**) {
  Vehicle h;
  SensorPublisher pub;
  FaultInjector full({parse_ok("flood@0+1")});
  std::vector<hal::CanFrame> v = cycle_frames(&pub, 0, h);
  const size_t vehicle_n = v.size() - 1;
  full.to_ecu(0.0, &v);
  // 40 hog frames of id 0x000 and the SYNC (simulation machinery); every vehicle frame lost.
  assert_int_equal(count_id(v, 0x000), 40);
  assert_int_equal(v.size(), 41);
  assert_int_equal(full.frames_lost_to_hog(), vehicle_n);
  std::vector<hal::CanFrame> ecu = {hal::CanFrame{}, hal::CanFrame{}, hal::CanFrame{}};
  ecu[0].id = can::EcuSteeringCmd::kId;
  ecu[1].id = can::EcuAccelCmd::kId;
  ecu[2].id = can::EcuStatus::kId;
  full.from_ecu(0.0, &ecu);
  assert_int_equal(ecu.size(), 0);
  // Half the bus: 20 hog frames, the ECU's two commands, then the vehicle's 18 lowest ids.
  FaultInjector half({parse_ok("flood@0+1,rate=2000")});
  SensorPublisher pub2;
  std::vector<hal::CanFrame> w = cycle_frames(&pub2, 0, h);
  half.to_ecu(0.0, &w);
  assert_int_equal(count_id(w, 0x000), 20);
  assert_int_equal(w.size() - 20 - 1, std::min<size_t>(18, vehicle_n));
}

void check_rows(const std::vector<FaultRow>& rows) {
  for (const FaultRow& r : rows) {
    if (!r.pass)
      print_error("FAIL: %s %s %s %s: %s\n", r.scene.c_str(), r.spec.c_str(), r.model.c_str(),
                  r.phase.c_str(), r.outcome.c_str());
    for (const Collision& c : r.collisions) {
      assert_true(c.cls == CollisionClass::kRearIntoHost);  // the host never hits anything
      assert_true(r.set == ScenarioSet::kConstantSpeed);    // the IDM competitors: no collision at all
      assert_true(c.other_vx > c.host_vx);                  // V2 closing on the host
      assert_true(r.vx_min < c.other_vx - 1.0);             // the host slowed (fault, a stop, the fallback)
    }
    assert_true(r.resumed);  // normal operation once the fault is over
    FaultSpec f;
    std::string err;
    assert_true(parse_fault_spec(r.spec, &f, &err));
    if (attack_kind(f.kind)) {
      // Every attack frame rejected by the actuators' SecOC check, the first in the fault's first
      // cycle; never applied; beside the ECU's frames its commands kept, in their place a fallback.
      assert_true(r.injected > 0);
      assert_int_equal(r.auth_failures, r.injected);
      assert_false(r.spoof_applied);
      assert_true(r.t_detect_s >= 0.0 && r.t_detect_s <= 0.01 + 1e-6);
      if (f.kind == FaultKind::kSilenceForge) {
        assert_true(r.t_fallback_s >= 0.0 && r.t_fallback_s <= r.limit_s);
      } else {
        assert_true(r.kept_ecu_commands);
      }
    } else if (r.expected_mode >= 0 || f.kind == FaultKind::kFlood) {
      assert_true(r.t_reach_s >= 0.0 && r.t_reach_s <= r.limit_s);  // timeout + one cycle
      if (r.expected_mode >= 0) assert_int_equal(r.mode_reached, r.expected_mode);
    }
    // The phases are what they claim: lane keeping, or a lane change in progress.
    if (r.phase == "keeping") {
      assert_int_equal(r.lc_state_at_start, 0);
    } else {
      assert_true(r.lc_state_at_start == 1 || r.lc_state_at_start == 2);
    }
    assert_true(r.pass);
  }
}

// The spoofing case of the security issue: in constant-speed case 9 a second sender of
// ECU_SteeringCmd for 5 s from t = 2 s; without authentication both streams were dropped and the
// car collided with V2 (both models). Authenticated, the actuators keep the ECU's commands through
// it, and through the same with forged (right COUNTER, CHECKSUM and freshness) and replayed
// frames: the lane change completes into the left lane and nothing collides.
void test_case9_lane_change_completes_under_spoof_forge_and_replay(void**) {
  const double left = params::kRoad.left_lane_centre;
  for (const char* model : {"HLM-A", "HLM-B"}) {
    for (const char* spec :
         {"spoof:ECU_SteeringCmd@2+5", "forge:ECU_SteeringCmd@2+5", "replay:ECU_SteeringCmd@2+5"}) {
      FaultSpec f;
      std::string err;
      assert_true(parse_fault_spec(spec, &f, &err));
      FaultInjector inj({f});
      RunOptions opt;
      opt.id.set = ScenarioSet::kConstantSpeed;
      opt.id.case_no = 9;
      opt.id.model = model;
      opt.faults = &inj;
      std::unique_ptr<EcuLink> link = make_embedded_link();
      const RunResult r = run_scenario(opt, *link);
      assert_true(r.error.empty());
      const double y_end = r.samples.back().host.y;
      const ActuatorSample& last = inj.trace().back();
      printf(
          "case 9, %s, %s: min gap %.2f m, TTL %.2f s, final Y %.2f m, %u attack frames, %u rejected, "
          "%u withdrawals\n",
          model, spec, r.metrics.min_gap_m, r.metrics.ttl_s ? *r.metrics.ttl_s : -1.0, y_end,
          inj.spoofed_frames(), last.auth_failures, last.timeouts + last.auth_fallbacks);
      assert_true(r.metrics.min_gap_m > 0.0);  // no collision
      assert_true(r.metrics.ttl_s.has_value());
      assert_true(std::fabs(y_end - left) < 0.5);  // the lane change completed
      assert_int_equal(last.auth_failures, inj.spoofed_frames());
      assert_int_equal(last.timeouts + last.auth_fallbacks, 0);  // the ECU's commands were never withdrawn
    }
  }
}

// The matrix before the minimal-risk manoeuvres (1 s faults in constant-speed case 5): no
// collision at all there, as before.
void test_classic_fault_matrix_no_collision_timely_safe_mode_spoof_detected_resumes(void**) {
  const std::vector<FaultRow> rows = run_fault_matrix(classic_fault_matrix(), 2, "");
  printf("%s%s", fault_table(rows).c_str(), fault_summary(rows).c_str());
  assert_int_equal(rows.size(), 2 * 2 * kFaultKindCount);
  check_rows(rows);
  for (const FaultRow& r : rows) assert_true(r.min_gap_m > 0.0);
}

// Every kind x phase x both sets x both models, 0.2 and 5 s.
void test_fault_matrix_subset_every_kind_phase_and_set(void**) {
  const std::vector<FaultRow> rows = run_fault_matrix(ctest_fault_matrix(), 2, "");
  printf("%s", fault_summary(rows).c_str());
  int phases[kFaultPhaseCount] = {}, sets[2] = {};
  for (const FaultRow& r : rows) {
    for (int p = 0; p < kFaultPhaseCount; ++p) phases[p] += r.phase == phase_name(static_cast<FaultPhase>(p));
    ++sets[r.set == ScenarioSet::kInteraction ? 1 : 0];
  }
  for (int p = 0; p < kFaultPhaseCount; ++p) assert_true(phases[p] > 0);
  assert_true(sets[0] > 0 && sets[1] > 0);
  check_rows(rows);
}

// Bad lane info (docs/model.md, "Road geometry"): no lanes, a lane that does not exist, a lane
// too wide, a curvature beyond the function's roads, a lane index that jumps while the car stays
// in its lane. Each is rejected by the check rows (5 in a row: degraded), the ECU never steers to
// a lane that does not exist, and it is active again after the fault.
void test_bad_lane_info_is_rejected_and_degrades(void**) {
  const char* kSpecs[] = {
      "range:VEH_LaneInfo@1+2,signal=LANE_COUNT,value=0",
      "range:VEH_LaneInfo@1+2,signal=LANE_INDEX,value=2",  // index >= count on the two-lane road
      "range:VEH_LaneInfo@1+2,signal=LANE_WIDTH,value=6",
      "range:VEH_LaneInfo@1+2,signal=LANE_WIDTH,value=2",
      "range:VEH_LaneModel@1+2,signal=LANE_CURVATURE,value=12",  // 1/km: an 83 m radius
      "range:VEH_LaneInfo@1+2,signal=LANE_INDEX,value=1",  // the left lane claimed from the right lane's
                                                           // centre
  };
  const double centres[] = {params::kRoad.right_lane_centre, params::kRoad.left_lane_centre};
  for (const char* spec : kSpecs) {
    FaultInjector inj({parse_ok(spec)});
    RunOptions opt;
    opt.id.set = ScenarioSet::kConstantSpeed;
    opt.id.case_no = 5;
    opt.id.model = "HLM-A";
    opt.duration_s = 8.0;
    opt.faults = &inj;
    std::unique_ptr<EcuLink> link = make_embedded_link();
    const RunResult r = run_scenario(opt, *link);
    assert_true(r.error.empty());
    int worst = 1, end_mode = -1;
    for (const Sample& s : r.samples) {
      if (s.t > 1.0 && s.t < 3.6) worst = std::max(worst, s.host_mode);
      end_mode = s.host_mode;
      if (s.kappa_valid) {  // every target the ECU names is a lane of the road
        assert_true(std::fabs(s.host_target_y - centres[0]) < 0.01 ||
                    std::fabs(s.host_target_y - centres[1]) < 0.01);
      }
    }
    printf("%s: worst mode %d in the fault, %d at the end, min gap %.2f m\n", spec, worst, end_mode,
           r.metrics.min_gap_m);
    assert_int_equal(worst, 2);     // degraded, not fault: the lane is not the car's state
    assert_int_equal(end_mode, 1);  // active again
    assert_true(r.metrics.min_gap_m > 0.0);
  }
}

// The bad lane info rows of the fault matrix (hlad-sim faults --matrix lanes; the full matrix has
// them too): every item at every phase of the lane change, both sets and models, 0.2 and 1 s.
// Each row passes the matrix's checks (degraded within the lane info's timeout plus a cycle when
// enough frames are rejected in a row, active again after it, no collision), and no TARGET_Y
// names a lane the road does not have.
void test_fault_matrix_bad_lane_info_rows(void**) {
  const std::vector<FaultRow> rows = run_fault_matrix(lane_fault_matrix(), 2, "");
  printf("%s%s", fault_table(rows).c_str(), fault_summary(rows).c_str());
  for (const FaultRow& r : rows) {
    assert_true(r.target_off_lane_m >= 0.0 && r.target_off_lane_m <= 0.02);
    if (r.duration_s > 0.5) {  // 1 s: 10 lane info frames, 50 lane model frames, all rejected
      assert_int_equal(r.expected_mode, 2);
      assert_int_equal(r.mode_reached, 2);
    }
  }
  // 6 items x 4 phases x 2 scenes x 2 models x 2 durations (every scene changes lanes).
  assert_int_equal(rows.size(), 6 * 4 * 2 * 2 * 2);
  check_rows(rows);
}

// The speed limit comes from the bus (docs/model.md, "Road geometry"): a lower limit in VEH_LaneInfo
// caps the target speed from the first frame that carries it (its 100 ms period), well within one
// decision period, and the host slows towards it.
void test_a_lower_speed_limit_on_the_bus_slows_the_host(void**) {
  FaultInjector inj({parse_ok("range:VEH_LaneInfo@6+6,signal=SPEED_LIMIT,value=10")});
  RunOptions opt;
  opt.id.set = ScenarioSet::kConstantSpeed;
  opt.id.case_no = 5;
  opt.id.model = "HLM-A";
  opt.duration_s = 12.0;
  opt.faults = &inj;
  std::unique_ptr<EcuLink> link = make_embedded_link();
  const RunResult r = run_scenario(opt, *link);
  assert_true(r.error.empty());
  double t_react = -1.0, v_at_6 = 0.0, v_end = 0.0, ax_before = -10.0;
  for (const Sample& s : r.samples) {
    if (std::fabs(s.t - 6.0) < 0.005) v_at_6 = s.host.vx;
    if (s.t > 5.5 && s.t < 6.0 - 1e-9) ax_before = std::max(ax_before, s.host_ax_cmd);
    if (t_react < 0.0 && s.t >= 6.0 - 1e-9 && s.host_ax_cmd < -0.2) t_react = s.t - 6.0;
    v_end = s.host.vx;
  }
  printf(
      "speed limit 10 m/s on the bus at 6 s: v %.2f m/s then, a_x %.2f before, < -0.2 after %.2f s, v %.2f "
      "m/s "
      "at 12 s\n",
      v_at_6, ax_before, t_react, v_end);
  assert_true(v_at_6 > 11.0);
  assert_true(ax_before > -0.5);  // not braking before the limit came
  // the next lane-info frame (0.1 s), the jerk limit's ramp to -0.2 (5 m/s^3: 0.05 s), one cycle
  assert_true(t_react >= 0.0 && t_react <= 0.1 + 0.05 + 0.02);
  assert_true(v_end < 10.5);
  assert_true(r.metrics.min_gap_m > 0.0);
}

// The 5 s examples that opened the work on the minimal-risk manoeuvres: each one a run that must
// not end in a collision any more, with the behaviour the example asked for.
struct Example {
  const char* spec;
  ScenarioSet set;
  int case_no, competitor;
  const char* model;
};
void test_five_second_examples_end_without_collision(void**) {
  const Example kExamples[] = {
      {"drop:VEH_ObjMotion_0@2+5", ScenarioSet::kConstantSpeed, 5, 0, "HLM-A"},
      {"actuator@2+5", ScenarioSet::kConstantSpeed, 5, 0, "HLM-A"},
      {"freeze:VEH_SteerStatus@2+5", ScenarioSet::kConstantSpeed, 5, 0, "HLM-A"},
      {"flood@2+5", ScenarioSet::kConstantSpeed, 5, 0, "HLM-A"},
      {"drop:VEH_EgoMotion@2+5", ScenarioSet::kConstantSpeed, 5, 0, "HLM-A"},
      {"spoof:ECU_SteeringCmd@2+5", ScenarioSet::kConstantSpeed, 9, 0, "HLM-A"},
      {"spoof:ECU_SteeringCmd@2+5", ScenarioSet::kConstantSpeed, 9, 0, "HLM-B"},
      {"reset@2.5", ScenarioSet::kConstantSpeed, 5, 0, "HLM-A"},
  };
  for (const Example& e : kExamples) {
    const ScenarioId id{e.set, e.case_no, e.competitor, e.model};
    const FaultRow r = run_fault_case(e.spec, id, "example", "");
    printf("%-28s %s %s: reached %d, lane %d, v_end %.2f, v_min %.2f, min gap %.2f m, %zu collisions, %s\n",
           e.spec, r.scene.c_str(), e.model, r.mode_reached, r.lane_end, r.vx_end, r.vx_min, r.min_gap_m,
           r.collisions.size(), r.outcome.c_str());
    const std::string spec(e.spec);
    if (spec.rfind("flood", 0) == 0 || spec.rfind("drop:VEH_EgoMotion", 0) == 0) {
      // Ego motion lost (fault) or the ECU silenced by a bus hog (the actuators' fallback): the
      // car keeps its lane and brakes moderately to a standstill, as it must; the never-braking V2
      // may then run into its rear. The host hits nothing, and it did brake.
      for (const Collision& c : r.collisions) {
        assert_true(c.cls == CollisionClass::kRearIntoHost && c.other == 2);
      }
      assert_true(r.mode_reached == 3);
      assert_true(r.vx_min < 5.0);
    } else {
      assert_true(r.collisions.empty());
      assert_true(r.min_gap_m > 0.0);
    }
    assert_true(r.lane_end == 0 || r.lane_end == 1);  // in a lane, not on the line
    assert_true(r.resumed);
    if (std::string(e.spec).rfind("drop:VEH_ObjMotion", 0) == 0) {
      assert_true(r.vx_min > 5.0);  // one lost track is no reason to stop in a live lane
    }
  }
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_fault_spec_parses_every_documented_form),
      cmocka_unit_test(test_fault_spec_refuses_malformed_forms_naming_the_problem),
      cmocka_unit_test(test_injector_drops_corrupts_freezes_and_resets_inside_the_window_only),
      cmocka_unit_test(test_injector_range_is_out_of_the_checked_range_but_sealed),
      cmocka_unit_test(test_injector_bus_hog_leaves_the_rest_of_the_cycle_by_priority),
      cmocka_unit_test(test_classic_fault_matrix_no_collision_timely_safe_mode_spoof_detected_resumes),
      cmocka_unit_test(test_fault_matrix_subset_every_kind_phase_and_set),
      cmocka_unit_test(test_five_second_examples_end_without_collision),
      cmocka_unit_test(test_bad_lane_info_is_rejected_and_degrades),
      cmocka_unit_test(test_fault_matrix_bad_lane_info_rows),
      cmocka_unit_test(test_a_lower_speed_limit_on_the_bus_slows_the_host),
      cmocka_unit_test(test_case9_lane_change_completes_under_spoof_forge_and_replay),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
