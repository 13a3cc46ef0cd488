// Sensors (through the shared frame builder) and the actuator side's E2E check.
#include "host_sim/loop/vehicle_bus.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/cycle/secured_links.hpp"
#include "hlad/can_codec.hpp"

namespace hlad::sim {

void SensorPublisher::publish(uint32_t cycle, const Vehicle& host, const std::vector<WorldObject>& objects,
                              std::vector<hal::CanFrame>* out) {
  EgoSignals<double> ego{host.state.x,    host.state.y,       host.state.yaw,         host.state.vx,
                         host.yaw_rate(), host.steer.angle(), host.powertrain.accel()};
  if (road_ != nullptr) {  // the pose in the road frame: distance along, offset, yaw to the road
    const VehicleState r = road_->to_road(host.state);
    const VehicleState d =
        single_track_derivative(host.state, 0.0, host.delta_applied, host.geom, host.disturbance);
    double dd = 0.0, dyaw = 0.0;
    road_->road_rates(host.state, d.x, d.y, d.yaw, &dd, &dyaw);
    ego.x = r.x;
    ego.y = r.y;
    ego.yaw = r.yaw;
    ego.yaw_rate = dyaw;
  }
  ObjectSignals<double> slots[kObjectSlots] = {};
  for (size_t i = 0; i < objects.size() && i < static_cast<size_t>(kObjectSlots); ++i) {
    const WorldObject& o = objects[i];
    if (std::fabs(o.state.x - ego.x) > kObjectSensorRange) continue;  // out of sight: an empty slot
    slots[i] = ObjectSignals<double>{true,       o.track_id, o.state.x,     o.state.y,
                                     o.state.vx, o.yaw_rate, o.geom.length, o.geom.width};
  }
  hal::CanFrame frames[kMaxVehicleFrames];
  LaneSignals<double> lane = VehicleFrameBuilder::straight_road_lane(ego);
  if (road_ != nullptr) {
    const LaneView v = road_->view(host.state.x, host.state.y, host.state.yaw);
    lane = LaneSignals<double>{v.lane_centre,
                               v.lane_width,
                               static_cast<uint8_t>(v.lane),
                               static_cast<uint8_t>(v.lane_count),
                               v.speed_limit,
                               v.offset,
                               v.heading,
                               v.kappa,
                               v.dkappa};
  }
  const int n = frames_.build(cycle, ego, lane, slots, frames);
  out->insert(out->end(), frames, frames + n);
}

void ActuatorGateway::provision(const secoc::Key& key) {
  cmac_.configure(key);
  reset();
}

void ActuatorGateway::reset() {
  cmd_ = CommandState{};
  e2e_ = E2ECounters{};
  for (int s = 0; s < 3; ++s) {
    last_counter_[s] = -1;
    last_ok_us_[s] = 0;
    seen_[s] = false;
    timed_out_[s] = false;
  }
  auth_failures_in_row_[0] = auth_failures_in_row_[1] = 0;
  secoc_.configure(ecu::command_receiver(&cmac_));
}

void ActuatorGateway::withdraw(int slot) {
  if (slot == 0) cmd_.steer_active = false;
  if (slot == 1) cmd_.accel_active = false;
}

// SecOC on a command (slot 0, 1): never applied unless authentic; the actuator falls back after
// kAuthFailuresToFallback failures in a row, as for a timeout.
bool ActuatorGateway::authentic(int slot, const hal::CanFrame& f) {
  if (slot > 1) return true;  // ECU_Status is not secured (it moves nothing)
  const hal::CanFrame* frames[1] = {&f};
  secoc::Verdict v = secoc::Verdict::kNotSecured;
  secoc_.verify(frames, 1, &v, 1);
  if (v == secoc::Verdict::kAuthentic) {
    auth_failures_in_row_[slot] = 0;
    return true;
  }
  ++e2e_.auth_failures;
  e2e_.stale += v == secoc::Verdict::kStale ? 1U : 0U;
  if (++auth_failures_in_row_[slot] == kAuthFailuresToFallback) {
    withdraw(slot);
    ++e2e_.auth_fallbacks;
  }
  return false;
}

bool ActuatorGateway::check(int slot, const hal::CanFrame& f, uint64_t now_us) {
  if (f.dlc != 8) {
    ++e2e_.length_errors;
    return false;
  }
  if (!can::e2e_checksum_ok(f.id, f.data, f.dlc)) {
    ++e2e_.checksum_errors;
    return false;
  }
  if (!authentic(slot, f)) return false;        // before the counter: a forgery moves nothing
  const int counter = (f.data[6] >> 4) & 0x0F;  // COUNTER @52, 4 bit
  const int advance = (counter - last_counter_[slot]) & 0x0F;
  if (seen_[slot] && !timed_out_[slot] && (advance == 0 || advance > kMaxCounterAdvance)) {
    // Not the continuation of the established sequence (a repeat, or a second sender): rejected,
    // and the sequence is kept, so an intruder cannot take the stream over while the ECU sends.
    // After the stream's timeout the next sound frame starts a new sequence.
    ++e2e_.counter_errors;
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
  } else if (f.id == can::EcuFreshnessSync::kId) {
    can::EcuFreshnessSync m{};
    if (f.dlc == 8 && can::e2e_checksum_ok(f.id, f.data, f.dlc) &&
        can::unpack(f.data, f.dlc, &m) == can::DecodeStatus::kOk) {
      secoc_.on_sync(uint64_t{m.freshness_lo} | (uint64_t{m.freshness_hi} << 24));
    }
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
    cmd_.hazard = m.hazard_req;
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
      withdraw(s);
    }
  }
  // ECU_Status has no timeout of its own in the DBC: after five of its periods without an accepted
  // frame (as the commands' timeouts) its next sound frame starts a new sequence.
  if (seen_[2] && !timed_out_[2] && now_us - last_ok_us_[2] > 5U * can::EcuStatus::kPeriodMs * 1000U) {
    timed_out_[2] = true;
  }
  const bool active[2] = {cmd_.steer_active, cmd_.accel_active};
  const double req[2] = {cmd_.steer_req, cmd_.accel_req};
  for (int s = 0; s < 2; ++s) {
    if (active[s]) {
      out_[s] = req[s];
    } else {
      if (was_active_[s]) {
        ramp_from_[s] = out_[s];
        ramp_start_us_[s] = now_us;
      }
      const double done = static_cast<double>(now_us - ramp_start_us_[s]) * 1e-6 / kFallbackRampS;
      const double safe = s == 0 || !engaged_[s] ? 0.0 : kFallbackDecel;  // never engaged: nothing to stop
      out_[s] = ramp_from_[s] + (safe - ramp_from_[s]) * std::min(1.0, std::max(0.0, done));
    }
    was_active_[s] = active[s];
    engaged_[s] = engaged_[s] || active[s];
  }
}

}  // namespace hlad::sim
