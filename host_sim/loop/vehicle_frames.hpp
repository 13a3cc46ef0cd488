// The vehicle side's CAN frames from vehicle states: ego motion, pose, steering and powertrain
// status, lane information and the four object slots, each sealed with its own COUNTER and the
// CHECKSUM, at the DBC's cycle times; the actuator status authenticated (FRESHNESS and MAC,
// firmware/secoc) with the key given to provision(), and VEH_FreshnessSync every 100 ms. One builder for
// every publisher: host_sim's vehicle bus (double), the QEMU image's plant (float, tests/image) and the
// bus-load tests. Header only, no heap, no double arithmetic unless instantiated with double: it compiles for
// the Cortex-M4F.
#pragma once

#include <math.h>

#include <cstdint>

#include "firmware/secoc/secoc.hpp"
#include "hal/can.hpp"
#include "hlad/can_codec.hpp"
#include "hlad/params.hpp"

namespace hlad::sim {

inline constexpr uint32_t kVehicleCycleMs = 10U;  // the 10 ms control cycle the frames are due in
inline constexpr int kObjectSlots = 4;            // VEH_ObjMotion_0..3 / VEH_ObjInfo_0..3
inline constexpr int kMaxVehicleFrames = 16;      // 6 ego frames + 2 syncs + 2 per object slot

// The host as its own sensors measure it (SI units, ISO 8855 ground frame).
template <typename Real>
struct EgoSignals {
  Real x, y;         // m, CG position
  Real yaw;          // rad, any range (the frame carries it wrapped to (-pi, pi])
  Real vx;           // m/s
  Real yaw_rate;     // rad/s
  Real steer_angle;  // rad, road-wheel angle acting on the car
  Real ax;           // m/s^2, powertrain output
};

// The host's lane as the lane camera reports it (docs/model.md, "Road geometry").
template <typename Real>
struct LaneSignals {
  Real lane_centre_y;  // m, the lane centre's Y in the pose's frame (the road frame with a road model)
  Real lane_width;     // m
  uint8_t lane_index;  // 0 = rightmost
  uint8_t lane_count;
  Real speed_limit;  // m/s
  Real offset;       // m, the CG from the lane centre, left + (c0)
  Real heading;      // rad, the yaw relative to the lane (c1)
  Real kappa;        // 1/m, the lane centre's curvature (c2)
  Real dkappa;       // 1/m^2, its rate along the lane (c3)
};

// Another vehicle in an object slot; valid = false leaves the slot empty (all signals 0).
template <typename Real>
struct ObjectSignals {
  bool valid;
  uint8_t track_id;
  Real x, y;  // m, ground frame (the frame carries the offsets from the host)
  Real vx;    // m/s
  Real yaw_rate;
  Real length, width;  // m
};

namespace frames_detail {

// Round to nearest Q16 the way each publisher's own arithmetic does: double through the fixed
// point type's constructor, float on the FPU (no double at run time on the M4F).
inline Q16 to_q16(double v) {
  return Q16::from_double(v);
}
inline Q16 to_q16(float v) {
  return Q16::from_raw(static_cast<int32_t>(lrintf(v * 65536.0f)));
}

inline double wrap_pi(double a) {
  return remainder(a, 2.0 * 3.14159265358979323846);
}
inline float wrap_pi(float a) {
  constexpr float kPi = 3.14159265f;
  return a - 2.0f * kPi * floorf((a + kPi) / (2.0f * kPi));
}

inline bool due(uint32_t cycle, uint32_t period_ms) {
  return (static_cast<uint64_t>(cycle) * kVehicleCycleMs) % period_ms == 0U;
}

}  // namespace frames_detail

class VehicleFrameBuilder {
 public:
  // The actuator side's key and the first freshness value (its epoch << 32). Without it the
  // status frames carry no valid MAC (the ECU rejects them).
  void provision(const secoc::Key& key, uint64_t first_freshness) {
    cmac_.configure(key);
    secoc_.configure(secoc::TxParams{&cmac_, first_freshness, kSyncPeriodCycles});
  }
  // The alive counters start again; the freshness value goes on (it never repeats).
  void reset() {
    for (uint8_t& c : counters_) c = 0U;
    steer_available_ = true;
    pt_available_ = true;
  }
  // What the actuators report in their status: false while they do not apply the ECU's requests
  // (their fallback after a lost or ambiguous command stream).
  void set_available(bool steer, bool powertrain) {
    steer_available_ = steer;
    pt_available_ = powertrain;
  }

  // The frames due in 10 ms cycle k (a frame of period P ms when k * 10 % P == 0) into out, which
  // holds kMaxVehicleFrames; returns how many were written.
  template <typename Real>
  int build(uint32_t cycle, const EgoSignals<Real>& ego, const ObjectSignals<Real> (&objects)[kObjectSlots],
            hal::CanFrame* out) {
    return build(cycle, ego, straight_road_lane(ego), objects, out);
  }
  // The same with the lane from a road model (host_sim/loop/road.hpp).
  template <typename Real>
  int build(uint32_t cycle, const EgoSignals<Real>& ego, const LaneSignals<Real>& lane,
            const ObjectSignals<Real> (&objects)[kObjectSlots], hal::CanFrame* out) {
    using frames_detail::due;
    static_assert(can::VehSteerStatus::kPeriodMs == kVehicleCycleMs &&
                      can::VehPowertrainStatus::kPeriodMs == kVehicleCycleMs,
                  "both secured status frames go every cycle, authenticated together");
    int n = 0;
    if (secoc_.sync_due()) out[n++] = freshness_sync();  // first: the full value before the frames
    if (due(cycle, can::VehEgoMotion::kPeriodMs)) out[n++] = seal(ego_motion(ego), 0);
    if (due(cycle, can::VehEgoPose::kPeriodMs)) out[n++] = seal(ego_pose(ego), 1);
    out[n] = packed(steer_status(ego, steer_available_), 2);
    out[n + 1] = packed(powertrain_status(ego, pt_available_), 3);
    secoc_.protect2(&out[n], can::VehSteerStatus::kDataId, &out[n + 1], can::VehPowertrainStatus::kDataId);
    can::e2e_seal(out[n].id, out[n].data, out[n].dlc);
    can::e2e_seal(out[n + 1].id, out[n + 1].data, out[n + 1].dlc);
    n += 2;
    secoc_.end_cycle();
    if (due(cycle, can::VehLaneInfo::kPeriodMs)) out[n++] = seal(lane_info(lane), 4);
    if (due(cycle, can::VehLaneModel::kPeriodMs)) out[n++] = seal(lane_model(lane), 14);
    if (due(cycle, can::VehObjMotion0::kPeriodMs)) {
      n = object_slot<can::VehObjMotion0, can::VehObjInfo0>(objects[0], ego, 5, out, n);
      n = object_slot<can::VehObjMotion1, can::VehObjInfo1>(objects[1], ego, 7, out, n);
      n = object_slot<can::VehObjMotion2, can::VehObjInfo2>(objects[2], ego, 9, out, n);
      n = object_slot<can::VehObjMotion3, can::VehObjInfo3>(objects[3], ego, 11, out, n);
    }
    return n;
  }

  // SIM_Sync for cycle k (simulation machinery, no E2E); mode_req 1 asks the ECU to reset.
  static hal::CanFrame sync_frame(uint32_t cycle, uint8_t mode_req) {
    can::SimSync s{};
    s.cycle = cycle;
    s.mode_req = mode_req;
    hal::CanFrame f;
    f.id = can::SimSync::kId;
    f.dlc = can::SimSync::kLength;
    can::pack(s, f.data);
    return f;
  }

  // The lane the host's CG is in on the paper's straight two-lane road ([road] of the parameters).
  template <typename Real>
  static LaneSignals<Real> straight_road_lane(const EgoSignals<Real>& e) {
    // Folded at compile time: no double at run time in a float build.
    constexpr Real kLine = static_cast<Real>(params::kRoad.lane_line);
    constexpr Real kLeft = static_cast<Real>(params::kRoad.left_lane_centre);
    constexpr Real kRight = static_cast<Real>(params::kRoad.right_lane_centre);
    constexpr Real kWidth = static_cast<Real>(params::kRoad.lane_width);
    constexpr Real kLimit = static_cast<Real>(params::kRoad.v_max);
    const bool left = e.y > kLine;
    const Real centre = left ? kLeft : kRight;
    return LaneSignals<Real>{centre, kWidth,       static_cast<uint8_t>(left ? 1U : 0U), 2U,
                             kLimit, e.y - centre, frames_detail::wrap_pi(e.yaw),        Real(0),
                             Real(0)};
  }

 private:
  template <typename Real>
  static can::VehEgoMotion ego_motion(const EgoSignals<Real>& e) {
    can::VehEgoMotion m{};
    m.vx = frames_detail::to_q16(e.vx);
    m.yaw_rate = frames_detail::to_q16(e.yaw_rate);
    m.yaw = frames_detail::to_q16(frames_detail::wrap_pi(e.yaw));
    return m;
  }
  template <typename Real>
  static can::VehEgoPose ego_pose(const EgoSignals<Real>& e) {
    can::VehEgoPose m{};
    m.pos_x = frames_detail::to_q16(e.x);
    m.pos_y = frames_detail::to_q16(e.y);
    return m;
  }
  template <typename Real>
  static can::VehSteerStatus steer_status(const EgoSignals<Real>& e, bool available) {
    can::VehSteerStatus m{};
    m.steer_angle = frames_detail::to_q16(e.steer_angle);
    m.steer_available = available;
    return m;
  }
  template <typename Real>
  static can::VehPowertrainStatus powertrain_status(const EgoSignals<Real>& e, bool available) {
    can::VehPowertrainStatus m{};
    m.ax_meas = frames_detail::to_q16(e.ax);
    m.pt_available = available;
    return m;
  }

  template <typename Real>
  static can::VehLaneInfo lane_info(const LaneSignals<Real>& l) {
    can::VehLaneInfo m{};
    m.lane_centre_y = frames_detail::to_q16(l.lane_centre_y);
    m.lane_width = frames_detail::to_q16(l.lane_width);
    m.lane_index = l.lane_index;
    m.lane_count = l.lane_count;
    m.speed_limit = frames_detail::to_q16(l.speed_limit);
    return m;
  }
  // The camera-style clothoid, curvature in 1/km and its rate in 1/km^2 (the DBC's units).
  template <typename Real>
  static can::VehLaneModel lane_model(const LaneSignals<Real>& l) {
    can::VehLaneModel m{};
    m.lane_offset = frames_detail::to_q16(l.offset);
    m.lane_heading = frames_detail::to_q16(l.heading);
    m.lane_curvature = frames_detail::to_q16(l.kappa * Real(1000));
    const Real rate = l.dkappa * Real(1000000);
    const Real clamped = rate > Real(1023) ? Real(1023) : (rate < Real(-1024) ? Real(-1024) : rate);
    m.lane_curv_rate = static_cast<int16_t>(clamped < Real(0) ? clamped - Real(0.5) : clamped + Real(0.5));
    return m;
  }
  // Offsets object minus host in the ground frame (the CAN contract); an empty slot stays zero.
  template <typename Motion, typename Info, typename Real>
  int object_slot(const ObjectSignals<Real>& o, const EgoSignals<Real>& e, int counter, hal::CanFrame* out,
                  int n) {
    Motion m{};
    Info i{};
    if (o.valid) {
      m.dx = frames_detail::to_q16(o.x - e.x);
      m.dy = frames_detail::to_q16(o.y - e.y);
      m.vx = frames_detail::to_q16(o.vx);
      m.track_id = o.track_id;
      m.valid = true;
      i.yaw_rate = frames_detail::to_q16(o.yaw_rate);
      i.length = frames_detail::to_q16(o.length);
      i.width = frames_detail::to_q16(o.width);
      i.track_id = o.track_id;
    }
    out[n] = seal(m, counter);
    out[n + 1] = seal(i, counter + 1);
    return n + 2;
  }

  // Msg with its next COUNTER, not yet sealed.
  template <typename Msg>
  hal::CanFrame packed(Msg m, int counter) {
    uint8_t& c = counters_[counter];
    m.counter = static_cast<uint8_t>(c & 0x0FU);
    c = static_cast<uint8_t>((c + 1U) & 0x0FU);
    hal::CanFrame f;
    f.id = Msg::kId;
    f.dlc = Msg::kLength;
    can::pack(m, f.data);
    return f;
  }
  template <typename Msg>
  hal::CanFrame seal(Msg m, int counter) {
    hal::CanFrame f = packed(m, counter);
    if (Msg::kHasE2E) can::e2e_seal(Msg::kId, f.data, f.dlc);
    return f;
  }
  // VEH_FreshnessSync: the full freshness value of this cycle's status frames.
  hal::CanFrame freshness_sync() {
    can::VehFreshnessSync m{};
    m.freshness_lo = static_cast<uint32_t>(secoc_.freshness() & 0xFFFFFFU);
    m.freshness_hi = static_cast<uint32_t>((secoc_.freshness() >> 24) & 0xFFFFFFU);
    return seal(m, 13);
  }

  static constexpr uint16_t kSyncPeriodCycles =
      static_cast<uint16_t>(can::VehFreshnessSync::kPeriodMs / kVehicleCycleMs);
  uint8_t counters_[15] = {};  // one COUNTER per message, in the order above, the sync, the lane model
  secoc::Cmac cmac_;
  secoc::Transmitter secoc_;
  bool steer_available_ = true;
  bool pt_available_ = true;
};

}  // namespace hlad::sim
