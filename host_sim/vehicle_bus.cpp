// Sensors and actuator E2E (DBC frames through the generated codec).
#include "host_sim/vehicle_bus.hpp"

#include <cmath>

#include "hlad/can_codec.hpp"

namespace hlad::sim {
namespace {

Q16 q(double v) { return Q16::from_double(v); }

template <typename Msg>
hal::CanFrame seal(Msg& m, uint8_t* counter) {
  m.counter = static_cast<uint8_t>(*counter & 0x0F);
  *counter = static_cast<uint8_t>((*counter + 1) & 0x0F);
  hal::CanFrame f;
  f.id = Msg::kId;
  f.dlc = Msg::kLength;
  can::pack(m, f.data);
  if (Msg::kHasE2E) can::e2e_seal(Msg::kId, f.data, f.dlc);
  return f;
}

bool due(uint32_t cycle, uint32_t period_ms) {
  return (static_cast<uint64_t>(cycle) * (kCycleUs / 1000)) % period_ms == 0;
}

double wrap_pi(double a) { return std::remainder(a, 2.0 * 3.14159265358979323846); }

template <typename Motion, typename Info>
void object_slot(const Vehicle* obj, uint8_t track, const Vehicle& host, uint8_t* cm, uint8_t* ci,
                 std::vector<hal::CanFrame>* out) {
  Motion m{};
  Info i{};
  if (obj != nullptr) {
    m.dx = q(obj->state.x - host.state.x);  // ground-frame offsets (CAN contract)
    m.dy = q(obj->state.y - host.state.y);
    m.vx = q(obj->state.vx);
    m.track_id = track;
    m.valid = true;
    i.yaw_rate = q(obj->yaw_rate());
    i.length = q(obj->geom.length);
    i.width = q(obj->geom.width);
    i.track_id = track;
  }
  out->push_back(seal(m, cm));
  out->push_back(seal(i, ci));
}

}  // namespace

void SensorPublisher::reset() {
  for (auto& c : counters_) c = 0;
}

hal::CanFrame SensorPublisher::sync_frame(uint32_t cycle, uint8_t mode_req) {
  can::SimSync s{};
  s.cycle = cycle;
  s.mode_req = mode_req;
  hal::CanFrame f;
  f.id = can::SimSync::kId;
  f.dlc = can::SimSync::kLength;
  can::pack(s, f.data);
  return f;
}

void SensorPublisher::publish(uint32_t cycle, const WorldView& w, std::vector<hal::CanFrame>* out) {
  const Vehicle& h = *w.host;
  if (due(cycle, can::VehEgoMotion::kPeriodMs)) {
    can::VehEgoMotion m{};
    m.vx = q(h.state.vx);
    m.yaw_rate = q(h.yaw_rate());
    m.yaw = q(wrap_pi(h.state.yaw));
    out->push_back(seal(m, &counters_[0]));
  }
  if (due(cycle, can::VehEgoPose::kPeriodMs)) {
    can::VehEgoPose m{};
    m.pos_x = q(h.state.x);
    m.pos_y = q(h.state.y);
    out->push_back(seal(m, &counters_[1]));
  }
  if (due(cycle, can::VehSteerStatus::kPeriodMs)) {
    can::VehSteerStatus m{};
    m.steer_angle = q(h.steer.angle());
    m.steer_available = true;
    m.steer_fault = false;
    out->push_back(seal(m, &counters_[2]));
  }
  if (due(cycle, can::VehPowertrainStatus::kPeriodMs)) {
    can::VehPowertrainStatus m{};
    m.ax_meas = q(h.powertrain.accel());
    m.pt_available = true;
    m.pt_fault = false;
    out->push_back(seal(m, &counters_[3]));
  }
  if (due(cycle, can::VehLaneInfo::kPeriodMs)) {
    can::VehLaneInfo m{};
    const bool left = h.state.y > params::kRoad.lane_line;  // the lane the CG is in
    m.lane_centre_y = q(left ? params::kRoad.left_lane_centre : params::kRoad.right_lane_centre);
    m.lane_width = q(params::kRoad.lane_width);
    m.lane_index = left ? can::VehLaneInfo::kLaneIndexLeft : can::VehLaneInfo::kLaneIndexRight;
    m.lane_count = 2;
    out->push_back(seal(m, &counters_[4]));
  }
  if (due(cycle, can::VehObjMotion0::kPeriodMs)) {
    object_slot<can::VehObjMotion0, can::VehObjInfo0>(w.v2, kTrackIdV2, h, &counters_[5],
                                                      &counters_[6], out);
    object_slot<can::VehObjMotion1, can::VehObjInfo1>(w.v3, kTrackIdV3, h, &counters_[7],
                                                      &counters_[8], out);
    object_slot<can::VehObjMotion2, can::VehObjInfo2>(nullptr, 0, h, &counters_[9], &counters_[10],
                                                      out);
    object_slot<can::VehObjMotion3, can::VehObjInfo3>(nullptr, 0, h, &counters_[11],
                                                      &counters_[12], out);
  }
}

void ActuatorGateway::reset() { *this = ActuatorGateway{}; }

bool ActuatorGateway::check(int slot, const hal::CanFrame& f, uint64_t now_us) {
  if (f.dlc != 8) {
    ++e2e_.length_errors;
    return false;
  }
  if (!can::e2e_checksum_ok(f.id, f.data, f.dlc)) {
    ++e2e_.checksum_errors;
    return false;
  }
  const int counter = (f.data[6] >> 4) & 0x0F;  // COUNTER @52, 4 bit
  if (seen_[slot] && counter != ((last_counter_[slot] + 1) & 0x0F)) {
    ++e2e_.counter_errors;
    // Resynchronise on the new sequence (a lost frame must not lock the actuator out for good);
    // the frame itself is rejected.
    last_counter_[slot] = counter;
    return false;
  }
  seen_[slot] = true;
  last_counter_[slot] = counter;
  last_ok_us_[slot] = now_us;
  timed_out_[slot] = false;
  ++e2e_.accepted;
  return true;
}

void ActuatorGateway::on_frame(const hal::CanFrame& f, uint64_t now_us) {
  if (f.id == can::EcuSteeringCmd::kId) {
    if (!check(0, f, now_us)) return;
    can::EcuSteeringCmd m{};
    if (can::unpack(f.data, f.dlc, &m) != can::DecodeStatus::kOk) return;
    cmd_.steer_req = m.steer_angle_req.to_double();
    cmd_.steer_active = m.steer_req_active;
  } else if (f.id == can::EcuAccelCmd::kId) {
    if (!check(1, f, now_us)) return;
    can::EcuAccelCmd m{};
    if (can::unpack(f.data, f.dlc, &m) != can::DecodeStatus::kOk) return;
    cmd_.accel_req = m.accel_req.to_double();
    cmd_.accel_active = m.accel_req_active;
  } else if (f.id == can::EcuStatus::kId) {
    if (!check(2, f, now_us)) return;
    can::EcuStatus m{};
    if (can::unpack(f.data, f.dlc, &m) != can::DecodeStatus::kOk) return;
    cmd_.status_valid = true;
    cmd_.mode = m.mode;
    cmd_.decision = m.decision;
    cmd_.lc_state = m.lc_state;
    cmd_.kappa = m.kappa_ego.to_double();
    cmd_.target_y = m.target_y.to_double();
    cmd_.fault_bits = m.fault_bits;
  }
}

void ActuatorGateway::supervise(uint64_t now_us) {
  const uint64_t timeout_us[2] = {uint64_t{can::EcuSteeringCmd::kTimeoutMs} * 1000,
                                  uint64_t{can::EcuAccelCmd::kTimeoutMs} * 1000};
  for (int s = 0; s < 2; ++s) {
    if (!seen_[s] || timed_out_[s]) continue;
    if (now_us - last_ok_us_[s] > timeout_us[s]) {
      timed_out_[s] = true;
      ++e2e_.timeouts;
      if (s == 0) cmd_.steer_active = false;
      if (s == 1) cmd_.accel_active = false;
    }
  }
}

}  // namespace hlad::sim
