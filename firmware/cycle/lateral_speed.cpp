// The tracks' lateral speed from their DY history (lateral_speed.hpp).
#include "firmware/cycle/lateral_speed.hpp"

namespace hlad::ecu {

void LateralSpeedBank::reset() {
  for (Slot& s : slots_) {
    s = Slot{};
  }
}

void LateralSpeedBank::restart(Slot& s, const LateralSpeedInput& in, uint64_t now_us) const {
  s = Slot{};
  s.track_id = in.track_id;
  s.frame_seq = in.frame_seq;
  s.y = in.y;
  s.t_us = now_us;
}

void LateralSpeedBank::clear(int k) {
  if (k >= 0 && k < kSlots) {
    slots_[k] = Slot{};
  }
}

MetersPerSecond LateralSpeedBank::step(int k, const LateralSpeedInput& in, uint64_t now_us) {
  if (k < 0 || k >= kSlots) {
    return MetersPerSecond::zero();
  }
  Slot& s = slots_[k];
  if (in.track_id == 0U) {
    clear(k);
    return MetersPerSecond::zero();
  }
  if (in.track_id != s.track_id) {
    restart(s, in, now_us);  // a new track in the slot: its history starts now
    return MetersPerSecond::zero();
  }
  if (in.frame_seq != s.frame_seq) {
    const uint64_t gap_us = now_us - s.t_us;
    if (now_us <= s.t_us || gap_us > p_.max_gap_us) {
      restart(s, in, now_us);  // stale: the last measurement is too old for a quotient
      return MetersPerSecond::zero();
    }
    const Seconds dt = Seconds::from_wide_raw(static_cast<int64_t>((gap_us << 16U) / 1000000U));
    const MetersPerSecond q = (in.y - s.y) / dt;
    if (abs(q) > p_.v_max) {
      restart(s, in, now_us);  // a jump: a re-associated track, not motion
      return MetersPerSecond::zero();
    }
    const Q16 gain = min(dt / p_.tau, Q16::one());  // first-order low-pass, exact for dt >= tau
    s.v = s.v + (q - s.v) * gain;
    s.y = in.y;
    s.t_us = now_us;
    s.frame_seq = in.frame_seq;
    if (s.samples < UINT8_MAX) {
      ++s.samples;
    }
  }
  const bool settled = s.samples >= p_.settle_samples;
  return settled && abs(s.v) >= p_.deadband ? s.v : MetersPerSecond::zero();
}

}  // namespace hlad::ecu
