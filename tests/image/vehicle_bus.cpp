#include "tests/image/vehicle_bus.hpp"

#include "firmware/cycle/secured_links.hpp"
#include "firmware/secoc/test_key.hpp"
#include "hlad/can_codec.hpp"
#include "hlad/params.hpp"

namespace hlad::target::qemu {
namespace {
constexpr int kMaxRxPerCycle = 16;
constexpr float kLength = static_cast<float>(params::kVehicle.length);
constexpr float kWidth = static_cast<float>(params::kVehicle.width);

float f(Q16 v) {
  return static_cast<float>(v.raw()) * (1.0f / 65536.0f);
}

// V2 and V3 drive straight: no yaw rate.
sim::ObjectSignals<float> object(const Car& c, uint8_t track_id) {
  return sim::ObjectSignals<float>{true, track_id, c.x, c.y, c.v, 0.0f, kLength, kWidth};
}
}  // namespace

VehicleBus::VehicleBus(hal::CanPort* port) : port_(port) {
  frames_.provision(secoc::testing::kTestKey, 0U);
  cmac_.configure(secoc::testing::kTestKey);
  secoc_.configure(ecu::command_receiver(&cmac_));
}

void VehicleBus::publish(uint32_t cycle, const Plant& plant) {
  const Car& h = plant.host();
  const sim::EgoSignals<float> ego{h.x, h.y, h.yaw, h.v, h.yaw_rate, plant.delta_f(), h.a_x};
  const sim::ObjectSignals<float> slots[sim::kObjectSlots] = {
      object(plant.v2(), kTrackIdV2), object(plant.v3(), kTrackIdV3), {}, {}};
  hal::CanFrame frames[sim::kMaxVehicleFrames];
  const int n = frames_.build(cycle, ego, slots, frames);
  for (int i = 0; i < n; ++i) {
    if (port_->send(frames[i]) != hal::CanStatus::kOk) ++tx_refused_;
  }
}

bool VehicleBus::check(int slot, const hal::CanFrame& frame, uint64_t now_us) {
  if (frame.dlc != 8U || !can::e2e_checksum_ok(frame.id, frame.data, frame.dlc)) {
    ++cmd_.rejected;
    return false;
  }
  if (slot < 2) {  // the commands: SecOC before the counter
    const hal::CanFrame* one[1] = {&frame};
    secoc::Verdict v = secoc::Verdict::kNotSecured;
    secoc_.verify(one, 1, &v, 1);
    if (v != secoc::Verdict::kAuthentic) {
      ++cmd_.rejected;
      return false;
    }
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
    } else if (frame.id == can::EcuFreshnessSync::kId && frame.dlc == 8U &&
               can::e2e_checksum_ok(frame.id, frame.data, frame.dlc)) {
      can::EcuFreshnessSync m{};
      if (can::unpack(frame.data, frame.dlc, &m) == can::DecodeStatus::kOk) {
        secoc_.on_sync(uint64_t{m.freshness_lo} | (uint64_t{m.freshness_hi} << 24));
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
