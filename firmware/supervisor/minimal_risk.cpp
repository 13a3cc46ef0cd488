#include "firmware/supervisor/minimal_risk.hpp"

namespace hlad::supervisor {

void EgoEstimate::reset() {
  est_ = vehicle::State{};
  have_motion_ = false;
  have_pose_ = false;
  seeded_ = false;
}

const vehicle::State& EgoEstimate::step(const EgoMeasurement& m) {
  if (seeded_ && !(m.motion_valid && m.pose_valid)) {
    // The control acting on the car: measured where its status is valid, else what was commanded.
    const vehicle::Control u{m.powertrain_valid ? m.a_meas : m.a_cmd,
                             m.steer_valid ? m.delta_meas : m.delta_cmd};
    est_ = model_.step(est_, u, dt_);
  }
  if (m.motion_valid) {
    est_.v_x = m.measured.v_x;
    est_.yaw = m.measured.yaw;
    have_motion_ = true;
  }
  if (m.pose_valid) {
    est_.x = m.measured.x;
    est_.y = m.measured.y;
    have_pose_ = true;
  }
  seeded_ = have_motion_ && have_pose_;
  return est_;
}

void TrackCoast::reset() {
  for (int k = 0; k < kObjectSlots; ++k) {
    slot_[k] = CoastedTrack{};
  }
}

void TrackCoast::live(int k, const CoastedTrack& measured) {
  slot_[k] = measured;
  slot_[k].valid = true;
  slot_[k].live = true;
  slot_[k].age = 0;
}

void TrackCoast::lost(int k) {
  CoastedTrack& t = slot_[k];
  t.live = false;
  if (!t.valid) {
    return;
  }
  if (t.age >= coast_cycles_) {
    t = CoastedTrack{};  // beyond track_coast the prediction is no longer trusted: unknown
    return;
  }
  ++t.age;
  t.x = t.x + mul<Meters>(t.v_x, dt_);  // along its lane at its last speed
  t.v_y = MetersPerSecond::zero();      // at its last Y: its lateral speed is not known any more
}

void TrackCoast::clear(int k) {
  slot_[k] = CoastedTrack{};
}

bool MrmTimer::step(Mode mode) {
  if (mode == Mode::kActive || mode == Mode::kInit) {
    cycles_ = 0;
    return false;
  }
  if (cycles_ < stop_cycles_) {
    ++cycles_;
  }
  return mode == Mode::kDegraded && cycles_ >= stop_cycles_;
}

}  // namespace hlad::supervisor
