#include "firmware/target/qemu/vehicle_bus.hpp"

#include <math.h>

#include "hlad/can_codec.hpp"
#include "hlad/params.hpp"

namespace hlad::target::qemu {
namespace {
constexpr uint32_t kCycleMs = 10U;
constexpr int kMaxRxPerCycle = 16;
constexpr float kPi = 3.14159265f;

Q16 q(float v) { return Q16::from_raw(static_cast<int32_t>(lrintf(v * 65536.0f))); }
float f(Q16 v) { return static_cast<float>(v.raw()) * (1.0f / 65536.0f); }
bool due(uint32_t cycle, uint32_t period_ms) { return (cycle * kCycleMs) % period_ms == 0U; }
float wrap_pi(float a) { return a - 2.0f * kPi * floorf((a + kPi) / (2.0f * kPi)); }

constexpr float kLaneLine = static_cast<float>(params::kRoad.lane_line);
constexpr float kLength = static_cast<float>(params::kVehicle.length);
constexpr float kWidth = static_cast<float>(params::kVehicle.width);
}  // namespace

template <typename Msg>
void VehicleBus::send(Msg& m, int slot) {
  m.counter = static_cast<uint8_t>(tx_counter_[slot] & 0x0FU);
  tx_counter_[slot] = static_cast<uint8_t>((tx_counter_[slot] + 1U) & 0x0FU);
  hal::CanFrame frame;
  frame.id = Msg::kId;
  frame.dlc = Msg::kLength;
  can::pack(m, frame.data);
  if (Msg::kHasE2E) {
    can::e2e_seal(Msg::kId, frame.data, frame.dlc);
  }
  if (port_->send(frame) != hal::CanStatus::kOk) {
    ++tx_refused_;
  }
}

void VehicleBus::publish(uint32_t cycle, const Plant& plant) {
  const Car& h = plant.host();
  if (due(cycle, can::VehEgoMotion::kPeriodMs)) {
    can::VehEgoMotion m{};
    m.vx = q(h.v);
    m.yaw_rate = q(h.yaw_rate);
    m.yaw = q(wrap_pi(h.yaw));
    send(m, 0);
  }
  if (due(cycle, can::VehEgoPose::kPeriodMs)) {
    can::VehEgoPose m{};
    m.pos_x = q(h.x);
    m.pos_y = q(h.y);
    send(m, 1);
  }
  if (due(cycle, can::VehSteerStatus::kPeriodMs)) {
    can::VehSteerStatus m{};
    m.steer_angle = q(plant.delta_f());
    m.steer_available = true;
    send(m, 2);
  }
  if (due(cycle, can::VehPowertrainStatus::kPeriodMs)) {
    can::VehPowertrainStatus m{};
    m.ax_meas = q(h.a_x);
    m.pt_available = true;
    send(m, 3);
  }
  if (due(cycle, can::VehLaneInfo::kPeriodMs)) {
    can::VehLaneInfo m{};
    const bool left = h.y > kLaneLine;  // the lane the CG is in
    m.lane_centre_y = q(left ? static_cast<float>(params::kRoad.left_lane_centre)
                             : static_cast<float>(params::kRoad.right_lane_centre));
    m.lane_width = q(static_cast<float>(params::kRoad.lane_width));
    m.lane_index = left ? can::VehLaneInfo::kLaneIndexLeft : can::VehLaneInfo::kLaneIndexRight;
    m.lane_count = 2;
    send(m, 4);
  }
  if (due(cycle, can::VehObjMotion0::kPeriodMs)) {
    // Slot 0: V2, slot 1: V3 (ground-frame offsets, the CAN contract); slots 2, 3 empty.
    can::VehObjMotion0 m0{};
    can::VehObjInfo0 i0{};
    m0.dx = q(plant.v2().x - h.x);
    m0.dy = q(plant.v2().y - h.y);
    m0.vx = q(plant.v2().v);
    m0.track_id = kTrackIdV2;
    m0.valid = true;
    i0.length = q(kLength);
    i0.width = q(kWidth);
    i0.track_id = kTrackIdV2;
    send(m0, 5);
    send(i0, 6);
    can::VehObjMotion1 m1{};
    can::VehObjInfo1 i1{};
    m1.dx = q(plant.v3().x - h.x);
    m1.dy = q(plant.v3().y - h.y);
    m1.vx = q(plant.v3().v);
    m1.track_id = kTrackIdV3;
    m1.valid = true;
    i1.length = q(kLength);
    i1.width = q(kWidth);
    i1.track_id = kTrackIdV3;
    send(m1, 7);
    send(i1, 8);
    can::VehObjMotion2 m2{};
    can::VehObjInfo2 i2{};
    send(m2, 9);
    send(i2, 10);
    can::VehObjMotion3 m3{};
    can::VehObjInfo3 i3{};
    send(m3, 11);
    send(i3, 12);
  }
}

bool VehicleBus::check(int slot, const hal::CanFrame& frame, uint64_t now_us) {
  if (frame.dlc != 8U || !can::e2e_checksum_ok(frame.id, frame.data, frame.dlc)) {
    ++cmd_.rejected;
    return false;
  }
  const int counter = (frame.data[6] >> 4) & 0x0F;  // COUNTER @52, 4 bit
  const bool in_sequence = last_counter_[slot] < 0 || counter == ((last_counter_[slot] + 1) & 0x0F);
  last_counter_[slot] = counter;
  if (!in_sequence) {
    ++cmd_.rejected;
    return false;
  }
  last_ok_us_[slot] = now_us;
  ++cmd_.accepted;
  return true;
}

void VehicleBus::receive(uint64_t now_us) {
  hal::CanFrame frame;
  for (int i = 0; i < kMaxRxPerCycle && port_->receive(&frame) == hal::CanStatus::kOk; ++i) {
    if (frame.id == can::EcuSteeringCmd::kId && check(0, frame, now_us)) {
      can::EcuSteeringCmd m{};
      if (can::unpack(frame.data, frame.dlc, &m) == can::DecodeStatus::kOk) {
        cmd_.steer = f(m.steer_angle_req);
        cmd_.steer_active = m.steer_req_active;
      }
    } else if (frame.id == can::EcuAccelCmd::kId && check(1, frame, now_us)) {
      can::EcuAccelCmd m{};
      if (can::unpack(frame.data, frame.dlc, &m) == can::DecodeStatus::kOk) {
        cmd_.accel = f(m.accel_req);
        cmd_.accel_active = m.accel_req_active;
      }
    } else if (frame.id == can::EcuStatus::kId && check(2, frame, now_us)) {
      can::EcuStatus m{};
      if (can::unpack(frame.data, frame.dlc, &m) == can::DecodeStatus::kOk) {
        cmd_.mode = m.mode;
        cmd_.decision = m.decision;
        cmd_.lc_state = m.lc_state;
        cmd_.fault_bits = m.fault_bits;
        cmd_.kappa_raw = static_cast<uint32_t>(m.kappa_ego.raw());
      }
    }
  }
  // A command older than its timeout is withdrawn: the actuator hands control back.
  constexpr uint64_t kTimeoutUs = uint64_t{can::EcuSteeringCmd::kTimeoutMs} * 1000U;
  for (int s = 0; s < 2; ++s) {
    if (last_counter_[s] >= 0 && now_us - last_ok_us_[s] > kTimeoutUs) {
      bool& active = (s == 0) ? cmd_.steer_active : cmd_.accel_active;
      if (active) {
        ++cmd_.timeouts;
      }
      active = false;
    }
  }
}

}  // namespace hlad::target::qemu
