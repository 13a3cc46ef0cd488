// The ECU cycle on the loopback bus: a scripted vehicle (frames packed with the codec, sealed with
// the E2E helpers, at the DBC's periods) and a small double kinematic plant closing the loop; the
// test reads the ECU's frames off the bus like the vehicle would (ids, counters, checksums) and
// checks what they command in each mode.
#include "tests/cmocka_cxx.hpp"

#include <algorithm>
#include <cstring>
#include <new>

#include "firmware/cycle/ecu.hpp"
#include "firmware/cycle/secured_links.hpp"
#include "firmware/secoc/secoc.hpp"
#include "firmware/secoc/test_key.hpp"
#include "hal/bxcan/bxcan.hpp"
#include "hal/loopback/loopback.hpp"
#include "hlad/can_codec.hpp"

using namespace hlad;
namespace sv = hlad::supervisor;

namespace {

struct Car {
  double x, y, v, yaw;
  double length = 4.5, width = 1.8;
};

// What the scripted vehicle sends; switches to drop or corrupt messages.
struct Script {
  bool send_ego_motion = true;
  bool send_ego_pose = true;
  bool send_objects = true;
  bool send_lane = true;
  bool corrupt_ego_checksum = false;
  bool freeze_ego_counter = false;
  bool steer_available = true;
  bool forge_steer_status = false;  // VEH_SteerStatus with a wrong MAC (right counter, freshness, CRC)
  bool forge_beside = false;        // a forged VEH_SteerStatus after each authentic one
  uint8_t v2_track = 2;             // slot 0's TRACK_ID in VEH_ObjMotion_0
  uint8_t v2_info_track = 2;        // and in VEH_ObjInfo_0
  int v2_slot = 0;                  // the object slot V2 is reported in: 0, 2 or 3 (V3 is in slot 1)
  bool send_slot0 = true;           // slot 0's two frames at all (false: its track is lost, not ended)
  uint8_t lane_count = 2;           // LANE_COUNT in VEH_LaneInfo
  int lane_index_offset = 0;        // added to the true LANE_INDEX (a sensor's jump)
  double lane_centre_shift = 0.0;   // m, added to the true LANE_CENTRE_Y
  double lane_width = 4.0;          // m, LANE_WIDTH: lane 1's centre at -3 + lane_width
  // The true lane of a lateral position (0 right of the line between the two lanes, else 1).
  int lane_of(double y) const { return y > -3.0 + lane_width / 2 ? 1 : 0; }
  double centre_of(double y) const { return -3.0 + lane_width * lane_of(y); }
};

// The test's vehicle: the ego (kinematic single-track in double, Eq. 1-4 written again here) and
// up to two neighbours at constant speed.
class Rig {
 public:
  Rig() {
    ecu_port_ = bus_.open();
    veh_port_ = bus_.open();
    ecu_.configure(ecu::kConfigHlmA);
    (void)ecu_.provision(secoc::testing::kTestSlot);  // the test key
    cmac_.configure(secoc::testing::kTestKey);        // the vehicle's side of SecOC: the same key
    veh_tx_.configure(secoc::TxParams{&cmac_, 0U, 10});
    veh_rx_.configure(ecu::command_receiver(&cmac_));
  }

  // Frames the test sends as they are, bypassing the vehicle's sealing.
  void send_raw(const hal::CanFrame& f) { assert_true(veh_port_->send(f) == hal::CanStatus::kOk); }

  void send(uint32_t id, uint8_t (&data)[8], bool e2e, bool corrupt = false) {
    hal::CanFrame f;
    f.id = id;
    f.dlc = 8;
    std::memcpy(f.data, data, 8);
    if (e2e) {
      can::e2e_seal(id, f.data, 8);
      if (corrupt) f.data[7] = static_cast<uint8_t>(f.data[7] ^ 0x5A);
    }
    assert_true(veh_port_->send(f) == hal::CanStatus::kOk);
  }
  uint8_t next(int slot) {
    const uint8_t c = counters_[slot];
    counters_[slot] = static_cast<uint8_t>((c + 1) & 0x0F);
    return c;
  }

  void publish(uint32_t k) {
    uint8_t d[8];
    if (veh_tx_.sync_due()) {  // VEH_FreshnessSync first: the full value of this cycle's status
      can::VehFreshnessSync m{};
      m.freshness_lo = static_cast<uint32_t>(veh_tx_.freshness() & 0xFFFFFFU);
      m.freshness_hi = static_cast<uint32_t>(veh_tx_.freshness() >> 24);
      m.counter = next(13);
      can::pack(m, d);
      send(m.kId, d, true);
    }
    const double L = 2.8, br = 1.6;
    const double r = ego.v * std::tan(delta_) / L;  // yaw rate of the kinematic model
    (void)br;
    if (script.send_ego_motion) {
      can::VehEgoMotion m{};
      m.vx = Q16::from_double(ego.v);
      m.yaw_rate = Q16::from_double(r);
      m.yaw = Q16::from_double(ego.yaw);
      m.counter = script.freeze_ego_counter ? counters_[0] : next(0);
      can::pack(m, d);
      send(m.kId, d, true, script.corrupt_ego_checksum);
    }
    if (script.send_ego_pose) {
      can::VehEgoPose m{};
      m.pos_x = Q16::from_double(ego.x);
      m.pos_y = Q16::from_double(ego.y);
      m.counter = next(1);
      can::pack(m, d);
      send(m.kId, d, true);
    }
    {  // the actuator status, authenticated (FRESHNESS, MAC) before the CHECKSUM
      can::VehSteerStatus m{};
      m.steer_angle = Q16::from_double(delta_);
      m.steer_available = script.steer_available;
      m.counter = next(2);
      can::VehPowertrainStatus p{};
      p.ax_meas = Q16::from_double(accel_);
      p.pt_available = true;
      p.counter = next(3);
      hal::CanFrame fs, fp;
      fs.id = m.kId;
      fp.id = p.kId;
      fs.dlc = fp.dlc = 8;
      can::pack(m, fs.data);
      can::pack(p, fp.data);
      veh_tx_.protect2(&fs, can::VehSteerStatus::kDataId, &fp, can::VehPowertrainStatus::kDataId);
      if (script.forge_steer_status) {  // an attacker without the key: another MAC
        secoc::write_secured_fields(fs.data, secoc::truncated_freshness(fs.data),
                                    secoc::mac_field(fs.data) ^ 1U);
      }
      send(fs.id, fs.data, true);
      send(fp.id, fp.data, true);
      if (script.forge_beside) {  // the next COUNTER and freshness value, another angle, a guessed MAC
        can::VehSteerStatus f = m;
        f.steer_angle = Q16::from_double(0.45);
        f.counter = static_cast<uint8_t>((m.counter + 1) & 0x0F);
        can::pack(f, d);
        secoc::write_secured_fields(d, static_cast<uint8_t>(secoc::truncated_freshness(fs.data) + 1U),
                                    0x00A5A5A5U ^ k);
        send(f.kId, d, true);
      }
      veh_tx_.end_cycle();
    }
    if (script.send_lane && k % 10 == 0) {
      can::VehLaneInfo m{};
      m.lane_centre_y = Q16::from_double(script.centre_of(ego.y) + script.lane_centre_shift);
      m.lane_width = Q16::from_double(script.lane_width);
      m.lane_index = static_cast<uint8_t>(script.lane_of(ego.y) + script.lane_index_offset);
      m.lane_count = script.lane_count;
      m.speed_limit = Q16::from_double(params::kRoad.v_max);
      m.counter = next(4);
      can::pack(m, d);
      send(m.kId, d, true);
    }
    if (script.send_lane && k % 2 == 0) {  // the straight road's clothoid: offset and heading only
      can::VehLaneModel m{};
      m.lane_offset = Q16::from_double(ego.y - script.centre_of(ego.y));
      m.lane_heading = Q16::from_double(ego.yaw);
      m.counter = next(14);
      can::pack(m, d);
      send(m.kId, d, true);
    }
    if (script.send_objects && k % 2 == 0) {
      const auto v2_in = [&](int slot) { return v2_valid && script.v2_slot == slot ? &v2 : nullptr; };
      const auto track_in = [&](int slot, uint8_t id) { return script.v2_slot == slot ? id : uint8_t{0}; };
      if (script.send_slot0) {
        publish_slot<can::VehObjMotion0, can::VehObjInfo0>(0, track_in(0, script.v2_track),
                                                           track_in(0, script.v2_info_track), v2_in(0));
      }
      publish_slot<can::VehObjMotion1, can::VehObjInfo1>(1, 3, 3, v3_valid ? &v3 : nullptr);
      publish_slot<can::VehObjMotion2, can::VehObjInfo2>(2, track_in(2, script.v2_track),
                                                         track_in(2, script.v2_info_track), v2_in(2));
      publish_slot<can::VehObjMotion3, can::VehObjInfo3>(3, track_in(3, script.v2_track),
                                                         track_in(3, script.v2_info_track), v2_in(3));
    }
  }

  template <typename Mo, typename In>
  void publish_slot(int slot, uint8_t track, uint8_t info_track, const Car* c) {
    uint8_t d[8];
    Mo m{};
    In i{};
    if (c != nullptr) {
      m.dx = Q16::from_double(c->x - ego.x);
      m.dy = Q16::from_double(c->y - ego.y);
      m.vx = Q16::from_double(c->v);
      m.track_id = track;
      m.valid = true;
      i.length = Q16::from_double(c->length);
      i.width = Q16::from_double(c->width);
      i.track_id = info_track;
    }
    m.counter = next(5 + 2 * slot);
    i.counter = next(6 + 2 * slot);
    can::pack(m, d);
    send(m.kId, d, true);
    can::pack(i, d);
    send(i.kId, d, true);
  }

  void sync(uint32_t k, uint8_t mode_req) {
    uint8_t d[8];
    can::SimSync s{};
    s.cycle = k;
    s.mode_req = mode_req;
    can::pack(s, d);
    send(s.kId, d, false);
  }

  // Reads the ECU's frames of this cycle; checks ids, counters and checksums.
  void collect() {
    int seen = 0;
    hal::CanFrame f;
    while (veh_port_->receive(&f) == hal::CanStatus::kOk) {
      assert_int_equal(f.dlc, 8);
      assert_true(can::e2e_checksum_ok(f.id, f.data, f.dlc));
      int slot = -1;
      if (f.id == can::EcuFreshnessSync::kId) {
        can::EcuFreshnessSync m{};
        assert_true(can::unpack(f.data, f.dlc, &m) == can::DecodeStatus::kOk);
        veh_rx_.on_sync(uint64_t{m.freshness_lo} | (uint64_t{m.freshness_hi} << 24));
        ++syncs_seen;
        ++seen;  // in the status's place: three frames per cycle
        continue;
      }
      if (f.id == can::EcuSteeringCmd::kId || f.id == can::EcuAccelCmd::kId) {  // authentic, every one
        const hal::CanFrame* one[1] = {&f};
        secoc::Verdict v;
        veh_rx_.verify(one, 1, &v, 1);
        assert_true((v == secoc::Verdict::kAuthentic) == commands_authentic);
      }
      if (f.id == can::EcuSteeringCmd::kId) {
        slot = 0;
        can::EcuSteeringCmd m{};
        assert_true(can::unpack(f.data, f.dlc, &m) == can::DecodeStatus::kOk);
        steer = m;
      } else if (f.id == can::EcuAccelCmd::kId) {
        slot = 1;
        can::EcuAccelCmd m{};
        assert_true(can::unpack(f.data, f.dlc, &m) == can::DecodeStatus::kOk);
        accel = m;
      } else if (f.id == can::EcuStatus::kId) {
        slot = 2;
        can::EcuStatus m{};
        assert_true(can::unpack(f.data, f.dlc, &m) == can::DecodeStatus::kOk);
        status = m;
        assert_int_equal(m.mode, static_cast<int>(ecu_.status().mode));  // the frame is the status
        assert_int_equal(m.fault_bits, ecu_.status().fault_bits);
      }
      assert_true(slot >= 0);
      const uint8_t c = static_cast<uint8_t>(f.data[6] >> 4);  // COUNTER at bit 52
      if (rx_seen_[slot]) {
        assert_int_equal(c, (rx_counter_[slot] + 1) & 0x0F);  // +1 mod 16 per frame
      }
      rx_seen_[slot] = true;
      rx_counter_[slot] = c;
      ++seen;
    }
    assert_int_equal(seen, 3);  // exactly one of each per cycle
    ++frames_cycles_;
  }

  // Closed loop: the commands drive the plant (first-order actuators, kinematic model, 10 ms).
  void plant() {
    const double dt = 0.01;
    const double d_req = steer.steer_req_active ? steer.steer_angle_req.to_double() : 0.0;
    const double a_req = accel.accel_req_active ? accel.accel_req.to_double() : 0.0;
    delta_ += (d_req - delta_) * (dt / 0.05);
    accel_ += (a_req - accel_) * (dt / 0.1);
    const double L = 2.8, br = 1.6;
    const double beta = std::atan(br / L * std::tan(delta_));
    ego.x += dt * ego.v * std::cos(ego.yaw + beta) / std::cos(beta);
    ego.y += dt * ego.v * std::sin(ego.yaw + beta) / std::cos(beta);
    ego.yaw += dt * ego.v * std::tan(beta) / br;
    ego.v = std::max(0.0, ego.v + dt * accel_);
    v2.x += dt * v2.v;
    v3.x += dt * v3.v;
  }

  void cycle(bool closed_loop = true) {
    const uint64_t t = static_cast<uint64_t>(k_) * 10000U;
    bus_.set_time_us(t);
    publish(k_);
    sync(k_, 0);
    ecu_.step(*ecu_port_, t);
    collect();
    if (closed_loop) plant();
    ++k_;
  }
  void run(int n) {
    for (int i = 0; i < n; ++i) cycle();
  }

  hal::LoopbackBus bus_;
  hal::LoopbackBus::Endpoint* ecu_port_ = nullptr;
  hal::LoopbackBus::Endpoint* veh_port_ = nullptr;
  ecu::Ecu ecu_;
  secoc::Cmac cmac_;
  secoc::Transmitter veh_tx_;
  secoc::Receiver veh_rx_;
  int syncs_seen = 0;
  bool commands_authentic = true;  // what collect() expects of the commands' SecOC
  Script script;
  Car ego{-100.0, -3.0, 12.0, 0.0};
  Car v2{-130.0, 1.0, 8.0, 0.0};  // left lane, behind
  Car v3{-65.0, -3.0, 5.0, 0.0};  // slow leader
  bool v2_valid = true;
  bool v3_valid = true;
  can::EcuSteeringCmd steer{};
  can::EcuAccelCmd accel{};
  can::EcuStatus status{};
  uint32_t k_ = 0;
  int frames_cycles_ = 0;

 private:
  double delta_ = 0.0;
  double accel_ = 0.0;
  uint8_t counters_[16] = {};
  bool rx_seen_[3] = {};
  uint8_t rx_counter_[3] = {};
};

Rig* g_rig = nullptr;  // large: static storage, not the stack
int setup(void**) {
  static Rig* storage = nullptr;
  if (storage != nullptr) storage->~Rig();
  alignas(Rig) static unsigned char mem[sizeof(Rig)];
  storage = new (mem) Rig();
  g_rig = storage;
  return 0;
}

void test_cycle_sends_sealed_frames_with_incrementing_counters(void**) {
  Rig& r = *g_rig;
  r.run(40);  // 40 cycles: the counters wrap twice, collect() checks every frame
  assert_int_equal(r.frames_cycles_, 40);
  assert_int_equal(r.ecu_.status().cycle, 40);
  assert_true(r.syncs_seen >= 1);  // ECU_FreshnessSync, at most every 100 ms, when the status repeats
  assert_true(r.ecu_.status().key_valid);
  printf(
      "40 cycles: 120 ECU frames, every CHECKSUM valid, every COUNTER +1 mod 16, every command "
      "authentic; %d freshness syncs in the status's place\n",
      r.syncs_seen);
}

void test_cycle_goes_active_when_every_input_is_valid(void**) {
  Rig& r = *g_rig;
  r.cycle();
  assert_int_equal(r.status.mode, can::EcuStatus::kModeActive);
  assert_int_equal(r.status.fault_bits, 0);
  assert_true(r.steer.steer_req_active);
  assert_true(r.accel.accel_req_active);
}

void test_cycle_stays_init_without_inputs(void**) {
  Rig& r = *g_rig;
  r.script.send_ego_motion = false;
  r.script.send_objects = false;
  r.run(5);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeInit);
  assert_false(r.steer.steer_req_active);
  assert_false(r.accel.accel_req_active);
  assert_true((r.status.fault_bits & (1U << sv::kEgoMotion)) != 0U);
  assert_true((r.status.fault_bits & (1U << sv::kObjMotion0)) != 0U);
  assert_true((r.status.fault_bits & (1U << sv::kEgoPose)) == 0U);
}

void test_cycle_steers_towards_target_lane_when_lane_change_decided(void**) {
  Rig& r = *g_rig;
  double max_delta = 0.0;
  int first_left = -1;
  for (int i = 0; i < 600 && r.ego.y < 0.0; ++i) {  // up to 6 s
    r.cycle();
    if (first_left < 0 && r.status.decision == can::EcuStatus::kDecisionLeft) first_left = i;
    max_delta = std::max(max_delta, r.steer.steer_angle_req.to_double());
  }
  printf(
      "lane change left decided at cycle %d; target Y %.2f m; max delta_f %.4f rad; ego Y %.2f m"
      " after %u cycles; limits acted on delta in %u, on a_x in %u cycles\n",
      first_left, r.status.target_y.to_double(), max_delta, r.ego.y, r.k_,
      r.ecu_.status().delta_limited_cycles, r.ecu_.status().a_limited_cycles);
  assert_true(first_left >= 0);
  HLAD_ASSERT_NEAR(r.status.target_y.to_double(), 1.0, 0.01);  // the left lane's centre
  assert_true(max_delta > 0.0);                                // steering to the left (+Y)
  assert_true(r.ego.y > -1.0);                                 // and it crossed the lane line
}

// The lanes are the bus's: with 3.0 and 3.75 m lanes on LANE_WIDTH (lane 1's centre at 0 and
// 0.75 m) the change to the left targets that centre, not [road]'s 1 m, and completes there.
void lane_change_follows_the_bus_width(double width) {
  Rig& r = *g_rig;
  r.script.lane_width = width;
  const double target = -3.0 + width;
  r.v2.y = target;  // the left lane's car on that lane's centre
  for (int i = 0; i < 1200 && (r.status.lc_state != 0 || r.ego.y < -3.0 + width / 2); ++i) r.cycle();
  r.run(300);  // settled in the new lane
  printf("lanes of %.2f m: target Y %.3f m, ego Y %.3f m, lane-change state %u\n", width,
         r.status.target_y.to_double(), r.ego.y, static_cast<unsigned>(r.status.lc_state));
  HLAD_ASSERT_NEAR(r.status.target_y.to_double(), target, 0.01);  // half TARGET_Y's 0.02 m step
  assert_int_equal(r.status.lc_state, 0);
  HLAD_ASSERT_NEAR(r.ego.y, target, 0.2);  // lc_done_tol
}
void test_cycle_lane_change_targets_the_bus_lane_width_3_m(void**) {
  lane_change_follows_the_bus_width(3.0);
}
void test_cycle_lane_change_targets_the_bus_lane_width_3_75_m(void**) {
  lane_change_follows_the_bus_width(3.75);
}

// Fault: the car, not the wheels, is kept straight in its lane on the best estimate left (here
// the pose and the wheel angle), braking moderately, with the hazard request. The car is given a
// heading error when the ego motion goes: straightened wheels would let it drift on at that
// heading (12 m/s x 0.03 rad = 0.36 m/s, a metre in 3 s).
void test_cycle_fault_keeps_the_car_straight_in_its_lane_and_brakes(void**) {
  Rig& r = *g_rig;
  r.v3_valid = false;  // an empty road: no lane change, no reason to brake but the fault
  r.run(50);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeActive);
  assert_false(r.status.hazard_req);
  r.script.send_ego_motion = false;  // ego motion lost
  r.ego.yaw = 0.03;
  int fault_at = -1;
  double worst_y = 0.0;
  for (int i = 0; i < 300; ++i) {
    r.cycle();
    if (fault_at < 0 && r.status.mode == can::EcuStatus::kModeFault) fault_at = i;
    worst_y = std::max(worst_y, std::fabs(r.ego.y + 3.0));
    if (i >= 10) {
      assert_int_equal(r.status.mode, can::EcuStatus::kModeFault);
      assert_true(r.status.hazard_req);
    }
    if (i >= 70) {  // the timeout, then at most 0.6 s of the fault jerk ramp from +2 m/s^2
      assert_true(r.accel.accel_req.to_double() <= params::kSupervisor.a_fault + 1e-3);
    }
  }
  printf(
      "ego motion lost: fault after %d cycles; ACCEL_REQ %.3f m/s^2; after 3 s Y %.3f m (worst %.3f off the "
      "centre), yaw %.4f rad, v %.2f m/s\n",
      fault_at + 1, r.accel.accel_req.to_double(), r.ego.y, worst_y, r.ego.yaw, r.ego.v);
  assert_true(fault_at >= 4 && fault_at <= 6);  // the 50 ms timeout, then the next cycle
  assert_true((r.status.fault_bits & (1U << sv::kEgoMotion)) != 0U);
  assert_true(r.ecu_.status().ego_estimated);
  assert_true(worst_y < 0.5);                // held in its lane (straight wheels: 1.08 m and growing)
  assert_true(std::fabs(r.ego.yaw) < 0.01);  // straight along it
  assert_true(r.ego.v < 12.0 - 3.0 * 1.5);   // braking (a_fault after the fault jerk ramp)
  assert_true(r.accel.accel_req_active && r.steer.steer_req_active);
}

void test_cycle_fault_braking_ramps_with_the_fault_jerk(void**) {
  Rig& r = *g_rig;
  r.v3_valid = false;  // empty road ahead: the decision accelerates, so the ramp is visible
  r.run(50);
  const double a0 = r.accel.accel_req.to_double();
  r.script.send_ego_motion = false;
  double prev = a0;
  double worst_step = 0.0;
  for (int i = 0; i < 100; ++i) {
    r.cycle();
    const double a = r.accel.accel_req.to_double();
    worst_step = std::max(worst_step, std::fabs(a - prev));
    prev = a;
  }
  printf("fault ramp from %.3f: largest a_x step %.4f m/s^2 per cycle (bound %.3f)\n", a0, worst_step,
         params::kSupervisor.jerk_fault * 0.01);
  assert_true(worst_step <= params::kSupervisor.jerk_fault * 0.01 + 2e-3);  // + CAN resolution
}

// Degraded by lost objects: the lost tracks are coasted for track_coast, the speed is held (no
// stop in a live lane without a reason ahead), and only after degraded_stop_after the controlled
// stop at a_degraded with the hazard request.
void test_cycle_degrades_when_objects_are_lost(void**) {
  Rig& r = *g_rig;
  r.v3_valid = false;
  r.v2.x = r.ego.x - 60.0;  // far behind in the left lane: a track to coast, no reason to change
  r.run(50);
  const double v_entry = r.ego.v;
  r.script.send_objects = false;
  int degraded_at = -1, coast_cycles = 0;
  double worst_step = 0.0, v_low = r.ego.v;
  double prev = r.accel.accel_req.to_double();
  const int stop_cycle = static_cast<int>(params::kSupervisor.degraded_stop_after / 0.01);
  for (int i = 0; i < stop_cycle + 150; ++i) {
    r.cycle();
    if (degraded_at < 0 && r.status.mode == can::EcuStatus::kModeDegraded) degraded_at = i;
    worst_step = std::max(worst_step, std::fabs(r.accel.accel_req.to_double() - prev));
    prev = r.accel.accel_req.to_double();
    coast_cycles += r.ecu_.status().coasting > 0 ? 1 : 0;
    if (i < stop_cycle) {
      v_low = std::min(v_low, r.ego.v);
      assert_false(r.status.hazard_req);
    }
  }
  printf(
      "objects lost: degraded after %d cycles, a track coasted for %d cycles, speed %.2f -> lowest %.2f m/s "
      "before the stop; then ACCEL_REQ %.3f m/s^2, hazard %d, largest step %.4f\n",
      degraded_at + 1, coast_cycles, v_entry, v_low, r.accel.accel_req.to_double(),
      static_cast<int>(r.status.hazard_req), worst_step);
  assert_true(degraded_at >= 9 && degraded_at <= 12);  // 100 ms timeout after the last frame
  assert_true((r.status.fault_bits & (1U << sv::kObjMotion0)) != 0U);
  // track_coast = 1 s counted from the loss (the 100 ms timeout before it shows as degraded)
  const int coast = static_cast<int>(params::kSupervisor.track_coast / 0.01);
  assert_true(coast_cycles >= coast - 12 && coast_cycles <= coast + 1);
  assert_true(v_low > v_entry - 0.5);  // the speed held: no braking without a reason
  HLAD_ASSERT_NEAR(r.accel.accel_req.to_double(), params::kSupervisor.a_degraded, 1e-3);
  assert_true(r.status.hazard_req);
  assert_true(worst_step <= params::kSupervisor.jerk_max * 0.01 + 2e-3);
  assert_true(r.steer.steer_req_active);
}

void test_cycle_degraded_starts_no_new_lane_change(void**) {
  Rig& r = *g_rig;
  r.v2_valid = false;  // an empty road: no reason to change lanes
  r.v3_valid = false;
  r.run(20);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeActive);
  assert_int_equal(r.status.lc_state, 0);
  r.script.send_lane = false;  // lane info lost: degraded after its 500 ms timeout
  r.run(60);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeDegraded);
  r.v3_valid = true;  // now a slow leader appears (the active ECU changes lanes at once)
  r.v3.x = r.ego.x + 35.0;
  r.v3.v = 5.0;
  int changes = 0;
  double y_min = r.ego.y, y_max = r.ego.y;
  for (int i = 0; i < 300; ++i) {
    r.cycle();
    changes += r.status.lc_state != 0 ? 1 : 0;
    y_min = std::min(y_min, r.ego.y);
    y_max = std::max(y_max, r.ego.y);
  }
  printf("degraded with a slow leader 35 m ahead: %d cycles in a lane change, Y in [%.3f, %.3f]\n", changes,
         y_min, y_max);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeDegraded);
  assert_int_equal(changes, 0);
  HLAD_ASSERT_NEAR(r.status.target_y.to_double(), -3.0, 0.01);  // keeps its lane
  assert_true(y_max - y_min < 0.2);
}

void test_cycle_bad_checksums_and_frozen_counters_lead_to_fault(void**) {
  Rig& r = *g_rig;
  r.run(10);
  r.script.corrupt_ego_checksum = true;
  r.run(4);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeActive);  // 4 rejections: still valid
  r.cycle();
  assert_int_equal(r.status.mode, can::EcuStatus::kModeFault);  // the 5th in a row
  assert_int_equal(r.ecu_.monitor().state(sv::kEgoMotion).stats.bad_checksum, 5);
  // recovery: valid frames return -> after recovery_frames the ego is valid, fault -> degraded
  r.script.corrupt_ego_checksum = false;
  r.run(params::kSupervisor.recovery_frames - 1);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeFault);
  r.cycle();
  assert_int_equal(r.status.mode, can::EcuStatus::kModeDegraded);
  // degraded -> active after the hold
  const int hold = static_cast<int>(params::kSupervisor.recover_hold / 0.01 + 0.5);
  r.run(hold - 1);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeDegraded);
  r.cycle();
  assert_int_equal(r.status.mode, can::EcuStatus::kModeActive);
  // frozen counter
  r.script.freeze_ego_counter = true;  // the first frozen frame still carries the next value
  r.run(6);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeFault);
  assert_true(r.ecu_.monitor().state(sv::kEgoMotion).stats.frozen_counter >= 5);
}

void test_cycle_actuator_unavailable_degrades(void**) {
  Rig& r = *g_rig;
  r.run(5);
  r.script.steer_available = false;
  r.cycle();
  assert_int_equal(r.status.mode, can::EcuStatus::kModeDegraded);
  assert_true((r.status.fault_bits & sv::kFaultActuator) != 0U);
}

// A steering actuator that does not apply the requests leaves the lateral path to the car: the
// controlled stop starts at once, not after degraded_stop_after, and ends when it is back.
void test_cycle_steering_unavailable_starts_the_stop_at_once(void**) {
  Rig& r = *g_rig;
  r.run(5);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeActive);
  assert_false(r.ecu_.status().controlled_stop);
  r.script.steer_available = false;
  r.cycle();
  assert_int_equal(r.status.mode, can::EcuStatus::kModeDegraded);
  assert_true(r.ecu_.status().controlled_stop);
  r.run(100);  // 1 s: the jerk-limited ramp has reached the stop's deceleration
  assert_true(r.ecu_.status().controlled_stop);
  assert_true(r.ecu_.status().a_cmd.to_double() <= params::kSupervisor.a_degraded + 1e-3);
  r.script.steer_available = true;
  r.cycle();
  assert_false(r.ecu_.status().controlled_stop);  // 1 s of the 10 s timer: no stop due
}

void test_cycle_sync_reset_returns_to_init(void**) {
  Rig& r = *g_rig;
  r.run(20);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeActive);
  r.sync(r.k_, can::SimSync::kModeReqReset);  // the reset request arrives before the cycle's data
  r.cycle();
  assert_true(r.ecu_.status().reset_requested);
  assert_int_equal(r.ecu_.status().cycle, 1);             // the ECU counts cycles from zero again
  assert_int_equal(r.ecu_.status().mode_transitions, 1);  // init -> active on the same cycle's data
}

// The actuator status is authenticated: a VEH_SteerStatus with the right COUNTER, freshness value
// and CHECKSUM but a wrong MAC is rejected before its counter check; max_rejections of them in a
// row invalidate the message (degraded), as lost frames would, and authentic frames bring it back.
void test_cycle_rejects_a_forged_actuator_status(void**) {
  Rig& r = *g_rig;
  r.run(5);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeActive);
  r.script.forge_steer_status = true;
  r.run(6);
  assert_int_equal(r.ecu_.monitor().state(sv::kSteerStatus).stats.not_authentic, 6);
  assert_int_equal(r.ecu_.monitor().state(sv::kSteerStatus).stats.frozen_counter, 0);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeDegraded);
  assert_true((r.status.fault_bits & (1U << sv::kSteerStatus)) != 0U);
  assert_int_equal(r.ecu_.status().rx_not_authentic, 6);
  r.script.forge_steer_status = false;
  r.run(150);  // recovery_frames, then recover_hold (1 s) of valid inputs
  assert_int_equal(r.status.mode, can::EcuStatus::kModeActive);
}

// Forged status frames beside the authentic ones: each is rejected, the authentic stream is
// accepted throughout (its counter reference untouched), the ECU stays active and never takes the
// forged angle as the measured one.
void test_cycle_keeps_the_authentic_status_beside_forged_ones(void**) {
  Rig& r = *g_rig;
  r.run(5);
  r.script.forge_beside = true;
  r.run(100);
  const sv::MessageStats& st = r.ecu_.monitor().state(sv::kSteerStatus).stats;
  assert_int_equal(st.not_authentic, 100);
  assert_int_equal(st.accepted, 105);
  assert_int_equal(st.frozen_counter + st.counter_jump, 0);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeActive);
  assert_true(std::fabs(r.ecu_.latest().steer_angle.to_double()) < 0.1);
}

// Without a valid key slot (blank flash) nothing the ECU receives verifies and nothing it sends
// is authentic: it stays in init, no request active, key_valid false.
void test_cycle_without_a_key_stays_in_init(void**) {
  Rig& r = *g_rig;
  secoc::KeySlot blank;
  std::memset(&blank, 0xFF, sizeof blank);
  assert_true(r.ecu_.provision(blank) == secoc::SlotCheck::kBlank);
  r.ecu_.reset();
  r.commands_authentic = false;
  r.run(30);
  assert_false(r.ecu_.status().key_valid);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeInit);
  assert_false(r.steer.steer_req_active);
  assert_false(r.accel.accel_req_active);
}

// A parameter set the steering refuses (e_n_max = 0 is outside params_in_range) keeps the ECU in
// init with every input valid: no request ever active, config_valid false in the status.
void test_cycle_refused_parameter_set_stays_in_init(void**) {
  Rig& r = *g_rig;
  ecu::Config c = ecu::kConfigHlmA;
  c.steering.e_n_max = Meters::zero();
  r.ecu_.configure(c);
  (void)r.ecu_.provision(secoc::testing::kTestSlot);  // the test key
  r.run(30);
  assert_false(r.ecu_.status().config_valid);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeInit);
  assert_false(r.steer.steer_req_active);
  assert_false(r.accel.accel_req_active);
  assert_int_equal(r.ecu_.status().mode_transitions, 0);
}

// An object slot is estimated and handed to the decision only when VALID is set, the track id is
// not 0 and the motion and info frames agree on it; otherwise its track id reads 0 in the status.
void test_cycle_object_slot_needs_one_nonzero_track_id(void**) {
  Rig& r = *g_rig;
  r.run(10);
  assert_int_equal(r.ecu_.status().track_id[0], 2);  // V2: motion and info both say track 2
  assert_int_equal(r.ecu_.status().track_id[1], 3);
  assert_true(r.ecu_.status().kappa_track[0] > Q16::zero());
  r.script.v2_info_track = 5;  // the info frame names another track
  r.run(4);
  assert_int_equal(r.ecu_.status().track_id[0], 0);
  assert_true(r.ecu_.status().kappa_track[0] == Q16::zero());
  assert_int_equal(r.ecu_.status().track_id[1], 3);  // the other slot is unaffected
  r.script.v2_track = 0;  // VALID set, but no track id (and the info frame says 0 too)
  r.script.v2_info_track = 0;
  r.run(4);
  assert_int_equal(r.ecu_.status().track_id[0], 0);
  r.script.v2_track = 2;
  r.script.v2_info_track = 2;
  r.run(4);
  assert_int_equal(r.ecu_.status().track_id[0], 2);  // consistent again: used again
}

// The ECU on the bxCAN driver over a register block: each TXRQ makes its mailbox pending (TME
// cleared) until the test frees it, so the number of free mailboxes decides how many of the
// cycle's three frames (steering, accel, status, in that order) go out. A frame not sent counts
// in tx_failed and sets the CAN-bus fault bit in the next cycle's status; so does bus-off (ESR.BOFF).
struct PendingMailboxes {
  hal::BxcanRegs regs{};
  static void model(void* self) {
    hal::BxcanRegs& r = static_cast<PendingMailboxes*>(self)->regs;
    for (int m = 0; m < 3; ++m) {
      if ((r.tx[m].TIR & hal::bxcan::kIrTxrq) != 0U) {
        r.tx[m].TIR &= ~hal::bxcan::kIrTxrq;
        r.TSR &= ~(hal::bxcan::kTsrTme0 << m);
      }
    }
  }
  void free_mailboxes(int n) {
    regs.TSR = 0;
    for (int m = 0; m < n; ++m) regs.TSR |= hal::bxcan::kTsrTme0 << m;
  }
};

void test_cycle_unsent_frames_set_the_can_bus_bit(void**) {
  static PendingMailboxes hw;
  static hal::BxcanPort port(&hw.regs, &PendingMailboxes::model, &hw);
  static ecu::Ecu e;
  e.configure(ecu::kConfigHlmA);
  (void)e.provision(secoc::testing::kTestSlot);  // the test key
  uint64_t t = 0;
  const auto cycle = [&](int free_mailboxes) {
    hw.free_mailboxes(free_mailboxes);
    e.step(port, t);
    t += ecu::kCycleUs;
    return (e.status().fault_bits & sv::kFaultCanBus) != 0U;
  };
  assert_false(cycle(3));  // all three sent
  assert_int_equal(e.status().tx_failed, 0);
  assert_false(cycle(0));  // none sent: the bit follows in the next status
  assert_int_equal(e.status().tx_failed, 1);
  assert_true(cycle(1));  // steering sent, accel and status not
  assert_int_equal(e.status().tx_failed, 2);
  assert_true(cycle(2));  // steering and accel sent, status not
  assert_int_equal(e.status().tx_failed, 3);
  assert_true(cycle(3));  // all sent: this status still reports the last cycle's loss
  assert_int_equal(e.status().tx_failed, 3);
  assert_false(cycle(3));
  hw.regs.ESR = hal::bxcan::kEsrBoff;  // bus-off: reported at once, and nothing is sent
  assert_true(cycle(3));
  assert_int_equal(e.status().tx_failed, 4);
  hw.regs.ESR = 0;
  assert_true(cycle(3));  // the bus-off cycle's sends failed
  assert_false(cycle(3));
  assert_int_equal(e.status().tx_failed, 4);
}

void test_make_config_at_run_time_equals_compile_time(void**) {
  volatile int index = 1;  // defeats constant folding: a real run-time call
  const ecu::Config c = ecu::make_config(*params::kModels[index]);
  assert_true(c.supervisor.delta_max == ecu::kConfigHlmB.supervisor.delta_max);
  assert_true(c.aggressiveness.gain == ecu::kConfigHlmB.aggressiveness.gain);
  assert_true(c.decision.k_slat == ecu::kConfigHlmB.decision.k_slat);
  assert_true(c.steering.delta_f_max == ecu::kConfigHlmB.steering.delta_f_max);
  assert_string_equal(c.model_name, "HLM-B");
}

// check_config: a [model] set the ECU cannot take is refused with the module that refuses it.
void test_check_config_names_the_refusing_module(void**) {
  const auto check = [](auto change) {
    params::Model m = params::kHlmB;
    change(m);
    return ecu::check_config(m);
  };
  assert_true(ecu::check_config(params::kHlmA) == ecu::ConfigCheck::kOk);
  assert_true(check([](params::Model&) {}) == ecu::ConfigCheck::kOk);
  assert_true(check([](params::Model& m) { m.apf_a = 0.0; }) == ecu::ConfigCheck::kDecision);
  assert_true(check([](params::Model& m) { m.tau_kappa = 0.0; }) == ecu::ConfigCheck::kAggressiveness);
  assert_true(check([](params::Model& m) { m.lc_path_time = -1.0; }) == ecu::ConfigCheck::kLanePath);
  assert_true(check([](params::Model& m) { m.lc_path_lead = -0.1; }) == ecu::ConfigCheck::kLanePath);
  assert_true(check([](params::Model& m) { m.lc_path_lead = 3.5; }) == ecu::ConfigCheck::kLanePath);
  assert_true(check([](params::Model& m) { m.lc_feedforward = -0.1; }) == ecu::ConfigCheck::kLanePath);
  assert_true(check([](params::Model& m) { m.lc_feedforward = 4.5; }) == ecu::ConfigCheck::kLanePath);
  assert_true(check([](params::Model& m) { m.tau_d = 0.0; }) == ecu::ConfigCheck::kSteering);
  assert_true(check([](params::Model& m) { m.tau_N = -1.0; }) == ecu::ConfigCheck::kSteering);
  assert_true(check([](params::Model& m) { m.tau_F = 0.0; }) == ecu::ConfigCheck::kSteering);
  assert_true(check([](params::Model& m) { m.varpi_1 = 200.0; }) ==
              ecu::ConfigCheck::kSteering);  // > 100 rad/m
}

// A lost slot is coasted for track_coast (test_cycle_degrades_when_objects_are_lost); but when its
// track is live in another slot (the sensor moved it) the lost slot is the same vehicle: it is
// cleared at once instead of being coasted as a second, stale copy. Slot 0's frames stop (lost:
// degraded) while track 2 goes on in slot 2.
void test_cycle_track_moved_to_another_slot_is_not_coasted(void**) {
  Rig& r = *g_rig;
  r.v3_valid = false;
  r.v2.x = r.ego.x - 60.0;  // far behind in the left lane: no reason to change lanes
  r.run(20);
  assert_int_equal(r.ecu_.status().track_id[0], 2);
  r.script.send_slot0 = false;
  r.script.v2_slot = 2;  // the same track, now reported in slot 2
  int coasting = 0;
  for (int i = 0; i < 40; ++i) {
    r.cycle();
    coasting = std::max(coasting, static_cast<int>(r.ecu_.status().coasting));
  }
  printf(
      "track 2 moved from lost slot 0 to slot 2: track id in slot 2 %d, at most %d track(s) coasted, mode "
      "%d\n",
      r.ecu_.status().track_id[2], coasting, r.status.mode);
  assert_int_equal(r.ecu_.status().track_id[2], 2);
  assert_int_equal(coasting, 0);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeDegraded);  // slot 0's frames lost
}

// Engaged (init -> active) off the lane centre, heading away from it: the ECU was restarted in a
// lane change and takes the change over, in the direction the car is heading.
void resumes_change(double y, double yaw, int8_t direction, double target_y) {
  Rig& r = *g_rig;
  r.ego.y = y;
  r.ego.yaw = yaw;
  r.v3.y = y > -1.0 ? 1.0 : -3.0;  // the leader it was leaving, in the origin lane
  r.v2.y = y > -1.0 ? -3.0 : 1.0;  // the target lane's vehicle, far behind
  r.v2.x = r.ego.x - 60.0;
  r.script.send_objects = false;  // init: the objects missing
  r.run(3);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeInit);
  r.script.send_objects = true;
  r.run(12);  // the objects' first frames, then the engagement
  printf("engaged at Y %.2f m, yaw %.3f rad: mode %d, decision %d, lane-change state %d, target Y %.2f m\n",
         y, yaw, r.status.mode, r.status.decision, r.status.lc_state, r.status.target_y.to_double());
  assert_int_equal(r.status.mode, can::EcuStatus::kModeActive);
  assert_int_equal(r.status.lc_state, can::EcuStatus::kLcStateChanging);
  assert_int_equal(r.status.decision, direction);
  HLAD_ASSERT_NEAR(r.status.target_y.to_double(), target_y, 0.01);
}
void test_cycle_resumes_a_change_to_the_left_after_a_restart(void**) {
  resumes_change(-2.3, 0.04, can::EcuStatus::kDecisionLeft, 1.0);
}
void test_cycle_resumes_a_change_to_the_right_after_a_restart(void**) {
  resumes_change(0.3, -0.04, can::EcuStatus::kDecisionRight, -3.0);
}

// More secured frames in one cycle than it verifies (kMaxSecuredRxPerCycle): the two authentic
// status frames come first and are taken; eight frames without a valid MAC after them (four of
// each status message, below max_rejections in a row), the last two beyond the capacity and
// rejected unverified, are all rejected; the ECU stays active.
void test_cycle_secured_frames_beyond_the_capacity_are_rejected(void**) {
  Rig& r = *g_rig;
  r.run(10);
  const sv::MessageStats& steer = r.ecu_.monitor().state(sv::kSteerStatus).stats;
  const sv::MessageStats& pt = r.ecu_.monitor().state(sv::kPowertrainStatus).stats;
  const uint32_t steer_ok = steer.accepted, pt_ok = pt.accepted;
  const uint32_t steer_bad = steer.not_authentic, pt_bad = pt.not_authentic;
  const uint64_t t = static_cast<uint64_t>(r.k_) * 10000U;
  r.bus_.set_time_us(t);
  r.publish(r.k_);  // this cycle's authentic status frames first
  for (int i = 0; i < 8; ++i) {
    uint8_t d[8] = {};  // MAC and freshness fields zero: not authentic
    r.send(i % 2 == 0 ? can::VehSteerStatus::kId : can::VehPowertrainStatus::kId, d, true);
  }
  r.sync(r.k_, 0);
  r.ecu_.step(*r.ecu_port_, t);
  r.collect();
  ++r.k_;
  printf(
      "2 authentic + 8 forged status frames in one cycle (capacity %d): accepted %u/%u, rejected %u/%u, mode "
      "%d\n",
      ecu::kMaxSecuredRxPerCycle, steer.accepted - steer_ok, pt.accepted - pt_ok,
      steer.not_authentic - steer_bad, pt.not_authentic - pt_bad, r.status.mode);
  assert_int_equal(steer.accepted - steer_ok, 1);
  assert_int_equal(pt.accepted - pt_ok, 1);
  assert_int_equal(steer.not_authentic - steer_bad, 4);
  assert_int_equal(pt.not_authentic - pt_bad, 4);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeActive);
}

// An empty road of three lanes, the car active in lane 0; returns the lane info's rejections so far.
uint32_t active_on_three_empty_lanes(Rig& r) {
  r.v2_valid = false;
  r.v3_valid = false;
  r.script.lane_count = 3;
  r.run(20);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeActive);
  return r.ecu_.monitor().state(sv::kLaneInfo).stats.out_of_range;
}

// A lane index two lanes over (0 -> 2 of 3 lanes) without the car moving is no lane change: the
// lane info is rejected frame by frame, invalidated after max_rejections, the ECU degraded; the
// target lane stays the one the car is in.
void test_cycle_lane_index_two_lanes_over_is_rejected(void**) {
  Rig& r = *g_rig;
  const uint32_t before = active_on_three_empty_lanes(r);
  r.script.lane_index_offset = 2;
  r.run(80);  // eight lane-info frames
  const sv::MessageStats& st = r.ecu_.monitor().state(sv::kLaneInfo).stats;
  printf("lane index 0 -> 2 of 3 in place: %u frames rejected, mode %d, target Y %.2f m\n",
         st.out_of_range - before, r.status.mode, r.status.target_y.to_double());
  assert_true(st.out_of_range - before >= 5);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeDegraded);
  HLAD_ASSERT_NEAR(r.status.target_y.to_double(), -3.0, 0.01);
}

// A lane index that is not the lane its own centre lies in (index 1 of 3 with the centre of lane
// 0, Y = -3) is rejected from the first frame (there is no earlier frame to compare with): the
// decision's lanes and the camera's never disagree about which lane is which. Sound frames after
// it are taken and the ECU drives.
void test_cycle_lane_index_not_the_lane_of_its_centre_is_rejected(void**) {
  Rig& r = *g_rig;
  r.v2_valid = false;
  r.v3_valid = false;
  r.script.lane_count = 3;
  r.script.lane_index_offset = 1;
  r.run(80);
  const sv::MessageStats& st = r.ecu_.monitor().state(sv::kLaneInfo).stats;
  printf("lane index 1 of 3 with lane 0's centre: %u frames rejected, mode %d\n", st.out_of_range,
         r.status.mode);
  assert_true(st.out_of_range >= 5);
  assert_true(r.status.mode != can::EcuStatus::kModeActive);
  r.script.lane_index_offset = 0;
  r.run(300);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeActive);
  HLAD_ASSERT_NEAR(r.status.target_y.to_double(), -3.0, 0.01);
}

// A new lane index whose centre is its own lane's but which is no one-lane move from the last
// accepted frame while the car stays in lane 0 of 3 (two lanes over: index 2 at Y = 5; one lane
// over with its centre 2.1 m instead of a lane width away: index 1 at Y = -0.9): rejected until
// the lane info is invalid (max_rejections in a row), the ECU degraded, the target lane the car's.
void lane_jump_with_its_own_centre_is_rejected(int index_offset, double centre_shift) {
  Rig& r = *g_rig;
  const uint32_t before = active_on_three_empty_lanes(r);
  r.script.lane_index_offset = index_offset;
  r.script.lane_centre_shift = centre_shift;
  bool degraded = false;
  for (int k = 0; k < 60; ++k) {  // six lane-info frames
    r.run(1);
    degraded = degraded || r.status.mode == can::EcuStatus::kModeDegraded;
    HLAD_ASSERT_NEAR(r.status.target_y.to_double(), -3.0, 0.01);
  }
  const uint32_t rejected = r.ecu_.monitor().state(sv::kLaneInfo).stats.out_of_range - before;
  printf("lane index 0 -> %d of 3, centre %+.1f m: %u frames rejected, degraded %d\n", index_offset,
         centre_shift, rejected, degraded ? 1 : 0);
  assert_int_equal(rejected, 5);
  assert_true(degraded);
}

void test_cycle_lane_index_two_lanes_over_with_its_centre_is_rejected(void**) {
  lane_jump_with_its_own_centre_is_rejected(2, 8.0);
}

void test_cycle_lane_index_one_over_without_a_lane_width_is_rejected(void**) {
  lane_jump_with_its_own_centre_is_rejected(1, 2.1);
}

// Engaged off the lane centre but heading back to it (or along it): nothing to resume, the car
// keeps the lane it is in; on an empty road no change starts.
void keeps_lane_when_engaged(double y, double yaw, double lane_y) {
  Rig& r = *g_rig;
  r.ego.y = y;
  r.ego.yaw = yaw;
  r.v2_valid = false;
  r.v3_valid = false;
  r.script.send_objects = false;
  r.run(3);
  r.script.send_objects = true;
  r.run(12);
  printf("engaged at Y %.2f m, yaw %.3f rad: mode %d, lane-change state %d, target Y %.2f m\n", y, yaw,
         r.status.mode, r.status.lc_state, r.status.target_y.to_double());
  assert_int_equal(r.status.mode, can::EcuStatus::kModeActive);
  assert_int_equal(r.status.lc_state, can::EcuStatus::kLcStateKeep);
  HLAD_ASSERT_NEAR(r.status.target_y.to_double(), lane_y, 0.01);
}
void test_cycle_engaged_heading_back_to_the_centre_resumes_nothing(void**) {
  keeps_lane_when_engaged(-2.3, -0.04, -3.0);  // above the right lane's centre, heading down to it
  setup(nullptr);
  keeps_lane_when_engaged(0.3, 0.04, 1.0);  // below the left lane's centre, heading up to it
  setup(nullptr);
  keeps_lane_when_engaged(-2.3, 0.0, -3.0);  // off the centre, along the lane
  setup(nullptr);
  keeps_lane_when_engaged(0.3, 0.0, 1.0);
}

// A change to the right (past a slow leader in the left lane) that loses the ego motion 0.5 s in
// goes on in fault: the target lane has room by the safe-gap rule, so no abort is requested, and
// the car brakes to a stop inside the right lane (the fault braking can stop it before the centre).
void test_cycle_change_to_the_right_completes_in_fault(void**) {
  Rig& r = *g_rig;
  r.ego.y = 1.0;
  r.v3.y = 1.0;  // slow leader ahead in the left lane
  r.v2.y = -3.0;
  r.v2.x = r.ego.x - 60.0;  // the right lane's vehicle far behind
  int started = -1;
  for (int i = 0; i < 600 && started < 0; ++i) {
    r.cycle();
    if (r.status.lc_state == can::EcuStatus::kLcStateChanging) started = i;
  }
  assert_true(started >= 0);
  assert_int_equal(r.status.decision, can::EcuStatus::kDecisionRight);
  r.run(50);  // half a second into the change
  r.script.send_ego_motion = false;
  bool aborted = false;
  for (int i = 0; i < 600; ++i) {
    r.cycle();
    aborted = aborted || r.ecu_.status().abort_requested;
  }
  printf(
      "change right started at cycle %d, ego motion lost 0.5 s in: mode %d, abort requested %d, after 6 s Y "
      "%.2f m, v %.2f m/s\n",
      started, r.status.mode, static_cast<int>(aborted), r.ego.y, r.ego.v);
  assert_int_equal(r.status.mode, can::EcuStatus::kModeFault);
  assert_false(aborted);
  assert_true(std::fabs(r.ego.y + 3.0) < 2.0 - 0.9);  // the whole car inside the right lane (4 m wide)
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_setup(test_cycle_sends_sealed_frames_with_incrementing_counters, setup),
      cmocka_unit_test_setup(test_cycle_goes_active_when_every_input_is_valid, setup),
      cmocka_unit_test_setup(test_cycle_stays_init_without_inputs, setup),
      cmocka_unit_test_setup(test_cycle_steers_towards_target_lane_when_lane_change_decided, setup),
      cmocka_unit_test_setup(test_cycle_fault_keeps_the_car_straight_in_its_lane_and_brakes, setup),
      cmocka_unit_test_setup(test_cycle_fault_braking_ramps_with_the_fault_jerk, setup),
      cmocka_unit_test_setup(test_cycle_degrades_when_objects_are_lost, setup),
      cmocka_unit_test_setup(test_cycle_degraded_starts_no_new_lane_change, setup),
      cmocka_unit_test_setup(test_cycle_bad_checksums_and_frozen_counters_lead_to_fault, setup),
      cmocka_unit_test_setup(test_cycle_actuator_unavailable_degrades, setup),
      cmocka_unit_test_setup(test_cycle_steering_unavailable_starts_the_stop_at_once, setup),
      cmocka_unit_test_setup(test_cycle_sync_reset_returns_to_init, setup),
      cmocka_unit_test_setup(test_make_config_at_run_time_equals_compile_time, setup),
      cmocka_unit_test_setup(test_check_config_names_the_refusing_module, setup),
      cmocka_unit_test_setup(test_cycle_rejects_a_forged_actuator_status, setup),
      cmocka_unit_test_setup(test_cycle_keeps_the_authentic_status_beside_forged_ones, setup),
      cmocka_unit_test_setup(test_cycle_without_a_key_stays_in_init, setup),
      cmocka_unit_test_setup(test_cycle_refused_parameter_set_stays_in_init, setup),
      cmocka_unit_test_setup(test_cycle_object_slot_needs_one_nonzero_track_id, setup),
      cmocka_unit_test_setup(test_cycle_track_moved_to_another_slot_is_not_coasted, setup),
      cmocka_unit_test_setup(test_cycle_resumes_a_change_to_the_left_after_a_restart, setup),
      cmocka_unit_test_setup(test_cycle_resumes_a_change_to_the_right_after_a_restart, setup),
      cmocka_unit_test_setup(test_cycle_engaged_heading_back_to_the_centre_resumes_nothing, setup),
      cmocka_unit_test_setup(test_cycle_lane_index_two_lanes_over_is_rejected, setup),
      cmocka_unit_test_setup(test_cycle_lane_index_not_the_lane_of_its_centre_is_rejected, setup),
      cmocka_unit_test_setup(test_cycle_lane_index_two_lanes_over_with_its_centre_is_rejected, setup),
      cmocka_unit_test_setup(test_cycle_lane_index_one_over_without_a_lane_width_is_rejected, setup),
      cmocka_unit_test_setup(test_cycle_secured_frames_beyond_the_capacity_are_rejected, setup),
      cmocka_unit_test_setup(test_cycle_change_to_the_right_completes_in_fault, setup),
      cmocka_unit_test_setup(test_cycle_lane_change_targets_the_bus_lane_width_3_m, setup),
      cmocka_unit_test_setup(test_cycle_lane_change_targets_the_bus_lane_width_3_75_m, setup),
      cmocka_unit_test(test_cycle_unsent_frames_set_the_can_bus_bit),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
