// The bus-load tests' vehicle: the DBC's frames for 10 ms cycle k of a car driving straight at
// 12 m/s in the right lane with one neighbour (slot 0) 30 m behind in the left lane, from the
// simulator's frame builder (host_sim/loop/vehicle_frames.hpp); and the unrelated traffic of a
// flood (identifiers the ECU does not consume, 0x000 the highest priority).
#pragma once

#include <cstdint>

#include "firmware/secoc/test_key.hpp"
#include "hal/can.hpp"
#include "hlad/can_codec.hpp"
#include "host_sim/loop/vehicle_frames.hpp"

namespace hlad::test {

inline constexpr int kMaxVehicleFrames = sim::kMaxVehicleFrames;
// 500 kbit/s, 8-byte standard frames (~125 bits with stuffing): ~4000 frames/s, 40 per 10 ms.
inline constexpr int kBusFramesPerCycle = 40;

// The identifiers the ECU consumes (its acceptance filters must pass exactly these).
inline bool ecu_consumes(uint32_t id) {
  return id == can::SimSync::kId || id == can::VehEgoMotion::kId || id == can::VehEgoPose::kId ||
         id == can::VehLaneInfo::kId || id == can::VehLaneModel::kId || id == can::VehSteerStatus::kId ||
         id == can::VehPowertrainStatus::kId || id == can::VehFreshnessSync::kId ||
         (id >= can::VehObjMotion0::kId && id <= can::VehObjInfo3::kId);
}

// The i-th flood frame: identifiers that are not the ECU's (the filters must drop them), spread
// over the whole range, 0x000 first (a bus hog's favourite).
inline hal::CanFrame flood_frame(uint32_t i) {
  hal::CanFrame f;
  uint32_t id = (i * 97U) & 0x7FFU;
  while (ecu_consumes(id) || id == can::EcuSteeringCmd::kId || id == can::EcuAccelCmd::kId ||
         id == can::EcuFreshnessSync::kId || id == can::EcuStatus::kId) {
    id = (id + 1U) & 0x7FFU;
  }
  f.id = id;
  f.dlc = 8;
  for (int b = 0; b < 8; ++b) f.data[b] = static_cast<uint8_t>(i >> (b % 4 * 8));
  return f;
}

class VehicleFrames {
 public:
  VehicleFrames() { frames_.provision(secoc::testing::kTestKey, 0U); }  // the ECU's test key
  // Frames of cycle k into out (at most kMaxVehicleFrames); returns how many.
  int make(uint32_t k, hal::CanFrame* out) {
    const double x = -100.0 + 0.12 * k;
    const sim::EgoSignals<double> ego{x, -3.0, 0.0, 12.0, 0.0, 0.0, 0.0};
    const sim::ObjectSignals<double> neighbour{true, 2, x - 30.0, 1.0, 8.0, 0.0, 4.5, 1.8};
    const sim::ObjectSignals<double> slots[sim::kObjectSlots] = {neighbour, {}, {}, {}};
    return frames_.build(k, ego, slots, out);
  }
  static hal::CanFrame sync(uint32_t k) { return sim::VehicleFrameBuilder::sync_frame(k, 0); }

 private:
  sim::VehicleFrameBuilder frames_;
};

}  // namespace hlad::test
