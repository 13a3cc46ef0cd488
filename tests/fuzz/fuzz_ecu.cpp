// libFuzzer target hlad-fuzz-ecu: the whole ECU cycle (hlad::ecu::Ecu: generated codec unpack,
// supervisor checks, modes, decision, steering, arbitration, limits, pack) on a loopback bus, fed
// a frame sequence the fuzzer controls. The baseline is a sound vehicle (every DBC frame at its
// period, sealed, closed over a small kinematic plant) so the ECU reaches active; the input bytes
// then drop, corrupt, reseal with garbage payload, re-count, re-size and inject frames, jitter the
// clock, request resets, and move the plant. After every cycle the invariants below are checked on
// the ECU's status (fixed point, exact) and on the frames it put on the bus (as the vehicle reads
// them); a break prints what broke and abort()s, which libFuzzer reports as a crash.
//
// The actuator status is authenticated like the vehicle's (firmware/secoc, the test key); the
// input also replays recorded status frames and forges them (right freshness, guessed MAC), and
// injects sync frames with any value: the ECU's SecOC verifier sees all of it.
//
// Invariants (firmware/supervisor/supervisor.hpp, [supervisor] of hlad.params):
//   I1 every frame the ECU sends: DLC 8, valid CHECKSUM, COUNTER +1 mod 16, exactly one
//      ECU_SteeringCmd, ECU_AccelCmd and ECU_Status (or ECU_FreshnessSync in its place) per
//      cycle, decodes kOk;
//   I9 every command the ECU sends is authentic for the vehicle (SecOC with the test key), each
//      freshness value once and increasing; a status frame the ECU accepted was authentic
//      (never a forged or replayed one: its verifier's count of accepted frames never exceeds
//      the authentic frames the vehicle sent);
//   I2 REQ_ACTIVE = (mode != init); inactive commands are 0;
//   I3 |delta_f| <= delta_bound(v) <= delta_max = 0.5 rad; a_x_min <= a_x <= a_x_max;
//   I4 consecutive active cycles: |delta_k - delta_k-1| <= delta_rate_max * dt, unless the
//      absolute (speed) bound cut the angle towards zero; |a_k - a_k-1| <= jerk_max * dt
//      (jerk_fault * dt in fault);
//   I5 fault: the hazard request is on, and a_x never rises above max(previous, a_fault) (it
//      moves to a_fault or harder, docs/model.md, "Minimal-risk manoeuvres");
//   I6 active only with every supervised message valid and the actuators available;
//   I7 mode transitions are the machine's (init->active, active->degraded|fault,
//      degraded->active|fault, fault->degraded), and ->init only by a reset request;
//   I8 the wire values equal the status within the DBC's quantisation (1e-4 rad, 1e-3 m/s^2).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

#include "firmware/cycle/ecu.hpp"
#include "firmware/cycle/secured_links.hpp"
#include "firmware/secoc/secoc.hpp"
#include "firmware/secoc/test_key.hpp"
#include "hal/loopback/loopback.hpp"
#include "hlad/can_codec.hpp"
#include "tests/fuzz/fuzz_reader.hpp"

using namespace hlad;
namespace sv = hlad::supervisor;

namespace {

constexpr int kMaxCycles = 300;  // per input: 3 s of driving
constexpr int kTailCycles = 30;  // sound cycles after the input ends (timeouts, recovery)

[[noreturn]] void broken(const char* what, int cycle, double a, double b) {
  std::fprintf(stderr, "hlad-fuzz-ecu: INVARIANT BROKEN at cycle %d: %s (%.9g, %.9g)\n", cycle, what, a, b);
  std::abort();
}

struct Plant {
  double x = -100.0, y = -3.0, v = 12.0, yaw = 0.0;
  double delta = 0.0, accel = 0.0;
  bool steer_available = true, steer_fault = false, pt_available = true, pt_fault = false;
  void step(double d_req, double a_req) {
    const double dt = 0.01, L = 2.8, br = 1.6;
    delta += (d_req - delta) * (dt / 0.05);
    accel += (a_req - accel) * (dt / 0.1);
    const double beta = std::atan(br / L * std::tan(delta));
    x += dt * v * std::cos(yaw + beta) / std::cos(beta);
    y += dt * v * std::sin(yaw + beta) / std::cos(beta);
    yaw += dt * v * std::tan(beta) / br;
    v = std::fmax(0.0, std::fmin(39.0, v + dt * accel));
  }
};

class Harness {
 public:
  explicit Harness(int model) {
    ecu_port_ = bus_.open();
    veh_ = bus_.open();
    ecu_.configure(*ecu::kConfigs[model]);
    (void)ecu_.provision(secoc::testing::kTestSlot);  // the test key
    (void)ecu::Ecu::install_filters(*ecu_port_);
    p_ = ecu::kConfigs[model]->supervisor;
    cmac_.configure(secoc::testing::kTestKey);
    veh_tx_.configure(secoc::TxParams{&cmac_, 0U, 10});
    veh_rx_.configure(ecu::command_receiver(&cmac_));
  }

  void run(fuzz::Reader& r) {
    int tail = 0, k = 0;
    for (; k < kMaxCycles && tail < kTailCycles; ++k) {
      if (r.empty()) ++tail;
      cycle(k, r);
    }
    if (std::getenv("HLAD_FUZZ_VERBOSE") != nullptr) {  // what a seed reaches (corpus upkeep)
      std::fprintf(stderr,
                   "hlad-fuzz-ecu: %d cycles, cycles per mode init/active/degraded/fault %d/%d/%d/%d\n", k,
                   mode_cycles_[0], mode_cycles_[1], mode_cycles_[2], mode_cycles_[3]);
    }
  }

 private:
  // M packed with its own counter, not sealed.
  template <typename M>
  hal::CanFrame packed(M& m, int slot) {
    m.counter = counters_[slot];
    counters_[slot] = static_cast<uint8_t>((counters_[slot] + 1U) & 0x0FU);
    hal::CanFrame f;
    f.id = M::kId;
    f.dlc = M::kLength;
    can::pack(m, f.data);
    return f;
  }
  // One vehicle frame: sealed with its own counter, then maybe mutated by the input.
  template <typename M>
  void send(M& m, int slot, uint8_t action_flags, fuzz::Reader& r) {
    hal::CanFrame f = packed(m, slot);
    can::e2e_seal(f.id, f.data, f.dlc);
    send_frame(f, action_flags, r);
  }
  void send_frame(hal::CanFrame f, uint8_t action_flags, fuzz::Reader& r) {
    if (action_flags != 0U) {
      switch (r.u8() % 10U) {
        case 3:
          return;  // dropped
        case 4:
          f.data[r.u8() % 8U] ^= static_cast<uint8_t>(r.u8() | 1U);  // corrupt, not resealed
          break;
        case 5:
          for (int i = 0; i < 7; ++i) f.data[i] = r.u8();  // garbage payload, valid E2E
          can::e2e_seal(f.id, f.data, f.dlc);
          break;
        case 6:
          f.data[6] = static_cast<uint8_t>((f.data[6] & 0x0FU) | (r.u8() << 4));  // any COUNTER
          can::e2e_seal(f.id, f.data, f.dlc);
          break;
        case 7:
          f.dlc = static_cast<uint8_t>(r.u8() % 9U);  // wrong length
          break;
        case 8:
          (void)veh_->send(f);  // duplicated
          break;
        case 9:
          if (f.id == can::VehSteerStatus::kId || f.id == can::VehPowertrainStatus::kId) {
            const int w = f.id == can::VehSteerStatus::kId ? 0 : 1;  // a replay of a recorded frame
            if (recorded_[w].dlc == 8U) (void)veh_->send(recorded_[w]);
            if (r.u8() < 16U) recorded_[w] = f;
            secoc::write_secured_fields(f.data, secoc::truncated_freshness(f.data),
                                        (static_cast<uint32_t>(r.u8()) << 16) | r.u16());  // forged
            can::e2e_seal(f.id, f.data, f.dlc);
          }
          break;
        default:
          break;  // kept
      }
    }
    (void)veh_->send(f);
  }

  template <typename Mo, typename In>
  void slot(int s, uint8_t track, bool present, double x, double y, double v, uint8_t mut, fuzz::Reader& r) {
    Mo m{};
    In i{};
    if (present) {
      m.dx = Q16::from_double(x - plant_.x);
      m.dy = Q16::from_double(y - plant_.y);
      m.vx = Q16::from_double(v);
      m.track_id = track;
      m.valid = true;
      i.length = Q16::from_double(4.5);
      i.width = Q16::from_double(1.8);
      i.track_id = track;
    }
    send(m, 5 + 2 * s, mut, r);
    send(i, 6 + 2 * s, mut, r);
  }

  void publish(int k, uint8_t mut, fuzz::Reader& r) {
    can::VehEgoMotion em{};
    em.vx = Q16::from_double(plant_.v);
    em.yaw_rate = Q16::from_double(plant_.v * std::tan(plant_.delta) / 2.8);
    em.yaw = Q16::from_double(std::remainder(plant_.yaw, 2.0 * M_PI));
    send(em, 0, mut, r);
    can::VehEgoPose ep{};
    ep.pos_x = Q16::from_double(plant_.x);
    ep.pos_y = Q16::from_double(plant_.y);
    send(ep, 1, mut, r);
    if (veh_tx_.sync_due()) {  // the full freshness value, first
      can::VehFreshnessSync fs{};
      fs.freshness_lo = static_cast<uint32_t>(veh_tx_.freshness() & 0xFFFFFFU);
      fs.freshness_hi = static_cast<uint32_t>(veh_tx_.freshness() >> 24);
      send(fs, 13, mut, r);
    }
    can::VehSteerStatus ss{};
    ss.steer_angle = Q16::from_double(plant_.delta);
    ss.steer_available = plant_.steer_available;
    ss.steer_fault = plant_.steer_fault;
    can::VehPowertrainStatus ps{};
    ps.ax_meas = Q16::from_double(plant_.accel);
    ps.pt_available = plant_.pt_available;
    ps.pt_fault = plant_.pt_fault;
    hal::CanFrame fs = packed(ss, 2), fp = packed(ps, 3);
    veh_tx_.protect2(&fs, can::VehSteerStatus::kDataId, &fp, can::VehPowertrainStatus::kDataId);
    veh_tx_.end_cycle();
    can::e2e_seal(fs.id, fs.data, fs.dlc);
    can::e2e_seal(fp.id, fp.data, fp.dlc);
    authentic_sent_ += 2U;
    send_frame(fs, mut, r);
    send_frame(fp, mut, r);
    if (k % 10 == 0) {
      can::VehLaneInfo li{};
      const bool left = plant_.y > -1.0;
      li.lane_centre_y = Q16::from_double(left ? 1.0 : -3.0);
      li.lane_width = Q16::from_double(4.0);
      li.lane_index = left ? 1 : 0;
      li.lane_count = 2;
      li.speed_limit = Q16::from_double(16.67);
      send(li, 4, mut, r);
    }
    if (k % 2 == 0) {
      can::VehLaneModel lm{};
      lm.lane_offset = Q16::from_double(plant_.y - (plant_.y > -1.0 ? 1.0 : -3.0));
      send(lm, 14, mut, r);
    }
    if (k % 2 == 0) {
      const double t = k * 0.01;
      slot<can::VehObjMotion0, can::VehObjInfo0>(0, 2, true, -130.0 + 8.0 * t, 1.0, 8.0, mut, r);
      slot<can::VehObjMotion1, can::VehObjInfo1>(1, 3, true, -65.0 + 5.0 * t, -3.0, 5.0, mut, r);
      slot<can::VehObjMotion2, can::VehObjInfo2>(2, 0, false, 0, 0, 0, mut, r);
      slot<can::VehObjMotion3, can::VehObjInfo3>(3, 0, false, 0, 0, 0, mut, r);
    }
  }

  void inject(fuzz::Reader& r) {
    const int n = r.u8() % 8;
    for (int i = 0; i < n; ++i) {
      hal::CanFrame f;
      const uint8_t sel = r.u8();
      if (sel < 192U) {
        f.id = can::kMessages[sel % static_cast<unsigned>(can::kMessageCount)].id;  // a DBC id
      } else {
        f.id = ((static_cast<uint32_t>(sel) << 8) | r.u8()) & 0x7FFU;  // any id
      }
      f.dlc = static_cast<uint8_t>(r.u8() % 9U);
      for (auto& b : f.data) b = r.u8();
      if ((sel & 1U) != 0U && f.dlc == 8U) can::e2e_seal(f.id, f.data, f.dlc);
      (void)veh_->send(f);
    }
  }

  void sync(int k, uint8_t mode_req) {
    can::SimSync s{};
    s.cycle = static_cast<uint32_t>(k);
    s.mode_req = mode_req;
    hal::CanFrame f;
    f.id = can::SimSync::kId;
    f.dlc = can::SimSync::kLength;
    can::pack(s, f.data);
    (void)veh_->send(f);
  }

  void cycle(int k, fuzz::Reader& r) {
    const uint8_t op = r.u8();
    // Clock: 10 ms, or jitter (+0..25.5 ms), or a gap (+0..2.55 s): frame timeouts on now_us.
    uint64_t dt = ecu::kCycleUs;
    if ((op & 3U) == 2U) dt += 100U * r.u8();
    if ((op & 3U) == 3U) dt += 10000U * r.u8();
    now_us_ += dt;
    bus_.set_time_us(now_us_);
    if ((op & 0x40U) != 0U) {  // the plant moves: speed 0..39 m/s, lateral offset, actuators
      const uint8_t a = r.u8(), b = r.u8();
      plant_.v = 39.0 * a / 255.0;
      plant_.y = -7.0 + 10.0 * b / 255.0;
      const uint8_t c = r.u8();
      plant_.steer_available = (c & 1U) == 0U;
      plant_.steer_fault = (c & 6U) == 6U;
      plant_.pt_available = (c & 8U) == 0U;
      plant_.pt_fault = (c & 0x30U) == 0x30U;
    }
    if ((op & 0x10U) == 0U) publish(k, static_cast<uint8_t>(op & 4U), r);
    if ((op & 8U) != 0U) inject(r);
    const bool reset = (op & 0xA0U) == 0xA0U;
    sync(k, reset ? 1 : 0);
    ecu_.step(*ecu_port_, now_us_);
    check(k);
    plant_.step(steer_.steer_req_active ? steer_.steer_angle_req.to_double() : 0.0,
                accel_.accel_req_active ? accel_.accel_req.to_double() : 0.0);
  }

  void check(int k) {
    const ecu::Status& st = ecu_.status();
    // I1 and I8: what the vehicle reads off the bus.
    int seen[4] = {0, 0, 0, 0};
    hal::CanFrame f;
    for (int i = 0; i < 16 && veh_->receive(&f) == hal::CanStatus::kOk; ++i) {
      int s = -1;
      if (f.id == can::EcuSteeringCmd::kId) s = 0;
      if (f.id == can::EcuAccelCmd::kId) s = 1;
      if (f.id == can::EcuStatus::kId) s = 2;
      if (f.id == can::EcuFreshnessSync::kId) s = 3;
      if (s < 0) broken("I1 unexpected frame id from the ECU", k, f.id, 0);
      if (f.dlc != 8U || !can::e2e_checksum_ok(f.id, f.data, f.dlc)) broken("I1 bad E2E", k, f.id, f.dlc);
      const int c = f.data[6] >> 4;
      if (have_counter_[s] && c != ((counter_[s] + 1) & 0x0F)) broken("I1 COUNTER", k, c, counter_[s]);
      have_counter_[s] = true;
      counter_[s] = c;
      ++seen[s];
      bool ok = true;
      if (s == 0) ok = can::unpack(f.data, f.dlc, &steer_) == can::DecodeStatus::kOk;
      if (s == 1) ok = can::unpack(f.data, f.dlc, &accel_) == can::DecodeStatus::kOk;
      if (s == 2) {
        can::EcuStatus es{};
        ok = can::unpack(f.data, f.dlc, &es) == can::DecodeStatus::kOk;
        if (es.mode != static_cast<uint8_t>(st.mode)) broken("I1 status MODE", k, es.mode, 0);
      }
      if (s == 3) {
        can::EcuFreshnessSync fs{};
        ok = can::unpack(f.data, f.dlc, &fs) == can::DecodeStatus::kOk;
        veh_rx_.on_sync(uint64_t{fs.freshness_lo} | (uint64_t{fs.freshness_hi} << 24));
      }
      if (s <= 1) {  // I9
        const hal::CanFrame* one[1] = {&f};
        secoc::Verdict v = secoc::Verdict::kNotSecured;
        veh_rx_.verify(one, 1, &v, 1);
        if (v != secoc::Verdict::kAuthentic)
          broken("I9 a command is not authentic", k, f.id, static_cast<int>(v));
      }
      if (!ok) broken("I1 ECU frame does not decode", k, f.id, 0);
    }
    if (seen[0] != 1 || seen[1] != 1 || seen[2] + seen[3] != 1)
      broken("I1 one frame each per cycle", k, seen[0], seen[1]);
    if (ecu_.secoc_receiver().stats().authentic > authentic_sent_)  // I9
      broken("I9 more status frames authentic than the vehicle sent", k,
             ecu_.secoc_receiver().stats().authentic, authentic_sent_);

    const double d = st.delta_cmd.to_double(), a = st.a_cmd.to_double();
    const bool active = st.mode != sv::Mode::kInit;
    // I2
    if (st.cmd_active != active) broken("I2 REQ_ACTIVE vs mode", k, st.cmd_active, 0);
    if (steer_.steer_req_active != active || accel_.accel_req_active != active) {
      broken("I2 wire REQ_ACTIVE", k, steer_.steer_req_active, accel_.accel_req_active);
    }
    if (!active && (st.delta_cmd != Radians::zero() || st.a_cmd != MetersPerSecond2::zero())) {
      broken("I2 inactive command not zero", k, d, a);
    }
    // I8
    // Tolerance: half the DBC's step plus one Q16 step (the codec's field type).
    const double wire_d = steer_.steer_angle_req.to_double(), wire_a = accel_.accel_req.to_double();
    if (std::fabs(wire_d - d) > 0.5e-4 + 2.0 / 65536.0) broken("I8 wire angle", k, d, wire_d);
    if (std::fabs(wire_a - a) > 0.5e-3 + 2.0 / 65536.0) broken("I8 wire a_x", k, a, wire_a);
    if (active) {
      // I3
      if (abs(st.delta_cmd) > st.delta_bound)
        broken("I3 |delta| > speed bound", k, d, st.delta_bound.to_double());
      if (st.delta_bound > p_.delta_max) broken("I3 bound > delta_max", k, st.delta_bound.to_double(), 0);
      if (std::fabs(wire_d) > 0.5 + 0.5e-4) broken("I3 wire |delta| > 0.5", k, d, wire_d);
      if (st.a_cmd < p_.a_x_min || st.a_cmd > p_.a_x_max) broken("I3 a_x outside its range", k, a, 0);
      if (prev_active_) {
        // I4
        const Radians dd = abs(st.delta_cmd - prev_delta_);
        const bool cut_by_bound =
            abs(st.delta_cmd) == st.delta_bound && abs(st.delta_cmd) <= abs(prev_delta_);
        if (dd > p_.delta_step_max && !cut_by_bound)
          broken("I4 steering rate", k, d, prev_delta_.to_double());
        const MetersPerSecond2 jerk = st.mode == sv::Mode::kFault ? p_.a_step_fault : p_.a_step_max;
        if (abs(st.a_cmd - prev_a_) > jerk) broken("I4 jerk", k, a, prev_a_.to_double());
        // I5
        if (st.mode == sv::Mode::kFault && st.a_cmd > max(prev_a_, p_.a_fault))
          broken("I5 fault a_x rises", k, a, prev_a_.to_double());
        if (st.mode == sv::Mode::kFault && !st.hazard_req)
          broken("I5 fault without the hazard request", k, 0, 0);
      }
    }
    // I6
    if (st.mode == sv::Mode::kActive) {
      const ecu::Ecu::Latest& in = ecu_.latest();
      if (ecu_.monitor().invalid_bits() != 0U)
        broken("I6 active with an invalid message", k, ecu_.monitor().invalid_bits(), 0);
      if (!in.steer_available || in.steer_fault || !in.pt_available || in.pt_fault)
        broken("I6 active without actuators", k, 0, 0);
    }
    // I7
    if (st.mode != prev_mode_) {
      const sv::Mode a0 = prev_mode_, b0 = st.mode;
      const bool legal = (b0 == sv::Mode::kInit && st.reset_requested) ||
                         (a0 == sv::Mode::kInit && b0 == sv::Mode::kActive) ||
                         (a0 == sv::Mode::kActive && (b0 == sv::Mode::kDegraded || b0 == sv::Mode::kFault)) ||
                         (a0 == sv::Mode::kDegraded && (b0 == sv::Mode::kActive || b0 == sv::Mode::kFault)) ||
                         (a0 == sv::Mode::kFault && b0 == sv::Mode::kDegraded);
      // A reset in this cycle may also be followed by init->active in the same step.
      const bool reset_then_active = st.reset_requested && b0 == sv::Mode::kActive;
      if (!legal && !reset_then_active)
        broken("I7 illegal mode transition", k, static_cast<int>(a0), static_cast<int>(b0));
    }
    prev_mode_ = st.mode;
    ++mode_cycles_[static_cast<int>(st.mode) & 3];
    prev_active_ = active;
    prev_delta_ = st.delta_cmd;
    prev_a_ = st.a_cmd;
  }

  hal::LoopbackBus bus_;
  hal::LoopbackBus::Endpoint* ecu_port_ = nullptr;
  hal::LoopbackBus::Endpoint* veh_ = nullptr;
  ecu::Ecu ecu_;
  sv::Params p_{};
  Plant plant_;
  uint64_t now_us_ = 0;
  uint8_t counters_[16] = {};
  bool have_counter_[4] = {};
  int counter_[4] = {};
  secoc::Cmac cmac_;
  secoc::Transmitter veh_tx_;  // the vehicle's side: authenticates the actuator status
  secoc::Receiver veh_rx_;     // and verifies the ECU's commands
  hal::CanFrame recorded_[2] = {};
  uint32_t authentic_sent_ = 0;
  can::EcuSteeringCmd steer_{};
  can::EcuAccelCmd accel_{};
  sv::Mode prev_mode_ = sv::Mode::kInit;
  int mode_cycles_[4] = {};
  bool prev_active_ = false;
  Radians prev_delta_ = Radians::zero();
  MetersPerSecond2 prev_a_ = MetersPerSecond2::zero();
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Reader r(data, size);
  const int model = r.u8() % params::kModelCount;
  alignas(Harness) static unsigned char mem[sizeof(Harness)];  // large: static, not the stack
  Harness* h = new (mem) Harness(model);
  h->run(r);
  h->~Harness();
  return 0;
}
