#include "firmware/supervisor/supervisor.hpp"

#include "firmware/fixed/isqrt_words.hpp"

namespace hlad::supervisor {

// ---- RxMonitor ------------------------------------------------------------------------------

void RxMonitor::reset() {
  for (int m = 0; m < kMsgCount; ++m) {
    state_[m] = MessageState{};
  }
}

void RxMonitor::reject(MessageState& s) {
  s.good_in_row = 0;
  if (s.rejects_in_row < 255U) {
    ++s.rejects_in_row;
  }
  if (s.valid && s.rejects_in_row >= params_.max_rejections) {
    s.valid = false;  // 5 rejections in a row withdraw the data (opendbc: 5 wrong counters)
    s.lost_once = true;
    s.has_counter = false;  // frames lost meanwhile: the next sound frame re-seeds the counter
    ++s.stats.rejection_runs;
  }
}

Verdict RxMonitor::on_frame(Msg m, const FrameFacts& f, uint64_t now_us) {
  const MessageCheck& row = kChecks[m];
  MessageState& s = state_[m];
  if (f.dlc != row.length) {
    ++s.stats.bad_length;
    reject(s);
    return Verdict::kBadLength;
  }
  if (row.e2e && !f.checksum_ok) {  // GCOVR_EXCL_BR_LINE: every supervised message of hlad.dbc has E2E
    ++s.stats.bad_checksum;         // the counter of a corrupt frame is not a reference either
    reject(s);
    return Verdict::kBadChecksum;
  }
  if (!f.authentic) {  // before the counter: a forged frame must not move the counter's reference
    ++s.stats.not_authentic;
    reject(s);
    return Verdict::kNotAuthentic;
  }
  if (row.e2e) {  // GCOVR_EXCL_BR_LINE: every supervised message of hlad.dbc has E2E
    const bool had = s.has_counter;
    const uint8_t advance = static_cast<uint8_t>((f.counter - s.last_counter) & 0x0FU);
    s.last_counter = static_cast<uint8_t>(f.counter & 0x0FU);  // re-synchronise on every sound frame
    s.has_counter = true;
    if (had && advance == 0U) {
      ++s.stats.frozen_counter;
      reject(s);
      return Verdict::kFrozenCounter;
    }
    if (had && advance > params_.max_counter_jump) {
      ++s.stats.counter_jump;
      reject(s);
      return Verdict::kCounterJump;
    }
  }
  bool in_range = f.codec_in_range && f.consistent;
  if (!row.gated || f.occupied) {
    for (int i = 0; i < kMaxSignals; ++i) {  // bounded by the row's capacity
      if (i < row.signal_count && (f.signal[i] < row.range[i].lo || f.signal[i] > row.range[i].hi)) {
        in_range = false;
      }
    }
  }
  if (!in_range) {
    ++s.stats.out_of_range;
    reject(s);
    return Verdict::kOutOfRange;
  }
  ++s.stats.accepted;
  s.rejects_in_row = 0;
  if (s.good_in_row < 255U) {
    ++s.good_in_row;
  }
  s.last_accept_us = now_us;
  const uint8_t needed = s.lost_once ? params_.recovery_frames : kStartupFrames;
  if (!s.valid && s.good_in_row >= needed) {
    s.valid = true;
  }
  return Verdict::kAccepted;
}

void RxMonitor::update(uint64_t now_us) {
  for (int m = 0; m < kMsgCount; ++m) {
    MessageState& s = state_[m];
    const uint64_t timeout_us = static_cast<uint64_t>(kChecks[m].timeout_ms) * 1000U;
    if (s.valid && now_us > s.last_accept_us && now_us - s.last_accept_us > timeout_us) {
      s.valid = false;
      s.lost_once = true;
      s.has_counter = false;  // the sender's counter ran on meanwhile: re-seed on the next frame
      s.good_in_row = 0;
      ++s.stats.timeouts;
    }
  }
}

uint16_t RxMonitor::invalid_bits() const {
  uint16_t bits = 0;
  for (int m = 0; m < kMsgCount; ++m) {
    if (!state_[m].valid) {
      bits = static_cast<uint16_t>(bits | (1U << fault_bit(m)));
    }
  }
  return bits;
}

bool RxMonitor::class_ok(Loss loss) const {
  bool ok = true;
  for (int m = 0; m < kMsgCount; ++m) {
    if (kChecks[m].loss == loss && !state_[m].valid) {
      ok = false;
    }
  }
  return ok;
}

// ---- ModeManager ----------------------------------------------------------------------------

void ModeManager::reset() {
  mode_ = Mode::kInit;
  previous_ = Mode::kInit;
  transitions_ = 0;
  hold_ = 0;
  changed_ = false;
}

void ModeManager::go(Mode m) {
  previous_ = mode_;
  mode_ = m;
  ++transitions_;
  changed_ = true;
  hold_ = 0;
}

Mode ModeManager::step(const ModeInputs& in) {
  changed_ = false;
  const bool all_ok = in.fault_class_ok && in.degraded_class_ok;
  switch (mode_) {  // GCOVR_EXCL_BR_LINE: only go() writes mode_, always one of the four modes
    case Mode::kInit:
      if (all_ok) {
        go(Mode::kActive);
      }
      break;
    case Mode::kActive:
      if (!in.fault_class_ok) {
        go(Mode::kFault);
      } else if (!in.degraded_class_ok) {
        go(Mode::kDegraded);
      }
      break;
    case Mode::kDegraded:
      if (!in.fault_class_ok) {
        go(Mode::kFault);
      } else if (all_ok) {
        ++hold_;  // no overflow: at recover_hold_cycles (a uint16_t) the mode leaves and hold_ resets
        if (hold_ >= params_.recover_hold_cycles) {
          go(Mode::kActive);
        }
      } else {
        hold_ = 0;  // the hold is for uninterrupted validity
      }
      break;
    case Mode::kFault:
      if (in.fault_class_ok) {
        go(Mode::kDegraded);
      }
      break;
  }
  return mode_;
}

// ---- arbitration and limits -----------------------------------------------------------------

Requests arbitrate(const Params& p, Mode mode, const Requests& nominal, bool controlled_stop) {
  switch (mode) {
    case Mode::kActive:
      return Requests{nominal.delta_f, nominal.a_x, true, false};
    case Mode::kDegraded:
      return Requests{nominal.delta_f, controlled_stop ? min(nominal.a_x, p.a_degraded) : nominal.a_x, true,
                      false};
    case Mode::kFault:
      return Requests{nominal.delta_f, min(nominal.a_x, p.a_fault), true, true};
    case Mode::kInit:
    default:
      return Requests{Radians::zero(), MetersPerSecond2::zero(), false, false};
  }
}

Radians speed_angle_limit(const Params& p, MetersPerSecond v_x) {
  const Q16 v2 = v_x * v_x;                                 // <= 1600 for v_x <= 40 m/s
  const Q16 g16 = div<Q16>(p.a_lat_max * p.wheelbase, v2);  // g = a_max L / v_x^2; v = 0 saturates
  if (g16 >= Q16::one()) {
    return p.delta_max;  // t(g = 1) = 0.89 > tan(0.5): the absolute bound binds at low speed
  }
  const Q24 g = div<Q24>(p.a_lat_max * p.wheelbase, v2) - Q24::epsilon();  // round towards safe
  const Q24 kg = mul<Q24>(p.rear_ratio, g);                                // k g < 0.58
  const Q24 w = fx::sqrt_words(Q24::one() + (kg * kg).mul_int(4));         // sqrt(1 + 4 k^2 g^2) < 1.6
  const Q30 ratio = div<Q30>(Q24::from_int(2), Q24::one() + w);            // 2 / (1 + w), in (0.77, 1]
  const Q24 t = mul<Q24>(g, fx::sqrt_words(ratio));                        // tan(delta) at a_y = a_max
  return min(fx::atan(t), p.delta_max);
}

void OutputLimiter::reset() {
  delta_prev_ = Radians::zero();
  a_prev_ = MetersPerSecond2::zero();
}

void OutputLimiter::track(Radians delta_meas, MetersPerSecond2 a_meas) {
  delta_prev_ = clamp(delta_meas, -params_.delta_max, params_.delta_max);
  a_prev_ = clamp(a_meas, params_.a_x_min, params_.a_x_max);
}

LimiterOutputs OutputLimiter::step(const LimiterInputs& in) {
  LimiterOutputs out{};
  const Radians bound = speed_angle_limit(params_, in.v_x);
  const Radians d_target = clamp(in.req.delta_f, -bound, bound);
  const Radians d_step = clamp(d_target - delta_prev_, -params_.delta_step_max, params_.delta_step_max);
  Radians delta = clamp(delta_prev_ + d_step, -bound, bound);  // the absolute bound wins
  out.delta_limited = delta != in.req.delta_f;

  const MetersPerSecond2 a_target = clamp(in.req.a_x, params_.a_x_min, params_.a_x_max);
  const MetersPerSecond2 a_step_max = in.req.emergency ? params_.a_step_fault : params_.a_step_max;
  const MetersPerSecond2 a = a_prev_ + clamp(a_target - a_prev_, -a_step_max, a_step_max);
  out.a_limited = a != in.req.a_x;

  delta_prev_ = delta;
  a_prev_ = a;
  out.delta_f = delta;
  out.a_x = a;
  out.delta_bound = bound;
  return out;
}

}  // namespace hlad::supervisor
