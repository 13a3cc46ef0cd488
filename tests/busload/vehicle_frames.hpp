// The bus-load tests' vehicle: the DBC's frames for 10 ms cycle k of a car driving straight at
// 12 m/s in the right lane with one neighbour (slot 0), sealed with per-message counters; and the
// unrelated traffic of a flood (identifiers the ECU does not consume, 0x000 the highest priority).
#pragma once

#include <cstdint>
#include <cstring>

#include "hal/can.hpp"
#include "hlad/can_codec.hpp"

namespace hlad::test {

inline constexpr int kMaxVehicleFrames = 16;
// 500 kbit/s, 8-byte standard frames (~125 bits with stuffing): ~4000 frames/s, 40 per 10 ms.
inline constexpr int kBusFramesPerCycle = 40;

// The identifiers the ECU consumes (its acceptance filters must pass exactly these).
inline bool ecu_consumes(uint32_t id) {
  return id == can::SimSync::kId || id == can::VehEgoMotion::kId || id == can::VehEgoPose::kId ||
         id == can::VehLaneInfo::kId || id == can::VehSteerStatus::kId ||
         id == can::VehPowertrainStatus::kId || (id >= can::VehObjMotion0::kId && id <= can::VehObjInfo3::kId);
}

// The i-th flood frame: identifiers that are not the ECU's (the filters must drop them), spread
// over the whole range, 0x000 first (a bus hog's favourite).
inline hal::CanFrame flood_frame(uint32_t i) {
  hal::CanFrame f;
  uint32_t id = (i * 97U) & 0x7FFU;
  while (ecu_consumes(id) || id == can::EcuSteeringCmd::kId || id == can::EcuAccelCmd::kId ||
         id == can::EcuStatus::kId) {
    id = (id + 1U) & 0x7FFU;
  }
  f.id = id;
  f.dlc = 8;
  for (int b = 0; b < 8; ++b) f.data[b] = static_cast<uint8_t>(i >> (b % 4 * 8));
  return f;
}

class VehicleFrames {
 public:
  // Frames of cycle k into out (at most kMaxVehicleFrames); returns how many.
  int make(uint32_t k, hal::CanFrame* out) {
    n_ = 0;
    out_ = out;
    can::VehEgoMotion em{};
    em.vx = Q16::from_double(12.0);
    add(em, 0);
    can::VehEgoPose ep{};
    ep.pos_x = Q16::from_double(-100.0 + 0.12 * k);
    ep.pos_y = Q16::from_double(-3.0);
    add(ep, 1);
    can::VehSteerStatus ss{};
    ss.steer_available = true;
    add(ss, 2);
    can::VehPowertrainStatus ps{};
    ps.pt_available = true;
    add(ps, 3);
    if (k % 10 == 0) {
      can::VehLaneInfo li{};
      li.lane_centre_y = Q16::from_double(-3.0);
      li.lane_width = Q16::from_double(4.0);
      li.lane_count = 2;
      add(li, 4);
    }
    if (k % 2 == 0) {
      can::VehObjMotion0 m0{};
      m0.dx = Q16::from_double(-30.0);
      m0.dy = Q16::from_double(4.0);
      m0.vx = Q16::from_double(8.0);
      m0.track_id = 2;
      m0.valid = true;
      add(m0, 5);
      can::VehObjInfo0 i0{};
      i0.length = Q16::from_double(4.5);
      i0.width = Q16::from_double(1.8);
      i0.track_id = 2;
      add(i0, 6);
      can::VehObjMotion1 m1{};
      add(m1, 7);
      can::VehObjInfo1 i1{};
      add(i1, 8);
      can::VehObjMotion2 m2{};
      add(m2, 9);
      can::VehObjInfo2 i2{};
      add(i2, 10);
      can::VehObjMotion3 m3{};
      add(m3, 11);
      can::VehObjInfo3 i3{};
      add(i3, 12);
    }
    return n_;
  }
  static hal::CanFrame sync(uint32_t k) {
    can::SimSync s{};
    s.cycle = k;
    hal::CanFrame f;
    f.id = can::SimSync::kId;
    f.dlc = can::SimSync::kLength;
    can::pack(s, f.data);
    return f;
  }

 private:
  template <typename M>
  void add(M& m, int slot) {
    m.counter = c_[slot];
    c_[slot] = static_cast<uint8_t>((c_[slot] + 1U) & 0x0FU);
    hal::CanFrame& f = out_[n_++];
    f.id = M::kId;
    f.dlc = M::kLength;
    can::pack(m, f.data);
    can::e2e_seal(f.id, f.data, f.dlc);
  }
  uint8_t c_[16] = {};
  hal::CanFrame* out_ = nullptr;
  int n_ = 0;
};

}  // namespace hlad::test
