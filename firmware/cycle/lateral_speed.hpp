// The lateral speed of each object slot's track in the road frame, from its DY history
// (docs/model.md, "Lateral speed of the tracks"): the object list
// carries DX, DY and VX but no heading, so a vehicle changing lanes shows only in how its Y moves.
// Y = the host's Y + DY at each new motion frame; the speed is a first-order low-pass of the
// difference quotient, bounded; a new track, a stale slot or a jump restarts it at 0.
#pragma once

#include <cstdint>

#include "firmware/fixed/units.hpp"
#include "firmware/supervisor/supervisor.hpp"

namespace hlad::ecu {

struct LateralSpeedParams {
  // Low-pass time constant: a lane change's lateral speed (1-1.5 m/s) builds over about 1 s, so
  // 0.2 s follows it within a fifth of its rise and averages the quotient of DY quantised at
  // 0.01 m over 20 ms frames (0.5 m/s a step).
  Seconds tau = Seconds::from_double(0.2);
  // A difference quotient beyond this is a jump (a re-associated track), not motion: no car moves
  // sideways faster in traffic (SUMO's SL2015 maximum 1 m/s, a hard swerve about 2 m/s).
  MetersPerSecond v_max = MetersPerSecond::from_double(3.0);
  // Below this the track is taken as keeping its lane: sensor noise on DY, a car weaving in it.
  MetersPerSecond deadband = MetersPerSecond::from_double(0.1);
  // Frames further apart than this are a stale track: the quotient restarts (frames come every 20 ms).
  uint32_t max_gap_us = 200000;
  // Quotients before the estimate is reported (two: one is a single frame's quantisation step).
  uint8_t settle_samples = 2;
};

struct LateralSpeedInput {
  uint8_t track_id;   // 0: no usable track in the slot
  uint8_t frame_seq;  // counts the slot's accepted motion frames: a new value is a new measurement
  Meters y;           // the track's Y in the road frame (the host's Y + DY)
};

class LateralSpeedBank {
 public:
  static constexpr int kSlots = supervisor::kObjectSlots;
  void configure(const LateralSpeedParams& p) { p_ = p; }
  void reset();
  // One cycle for slot k at time now_us: the track's lateral speed (0 until settled, for a stale
  // or jumping track, and within the deadband).
  MetersPerSecond step(int k, const LateralSpeedInput& in, uint64_t now_us);
  // Slot k holds no usable track: its history ends (the next track starts from 0).
  void clear(int k);

 private:
  struct Slot {
    uint8_t track_id = 0;
    uint8_t frame_seq = 0;
    uint8_t samples = 0;
    Meters y = Meters::zero();
    uint64_t t_us = 0;
    MetersPerSecond v = MetersPerSecond::zero();
  };
  void restart(Slot& s, const LateralSpeedInput& in, uint64_t now_us) const;

  LateralSpeedParams p_{};
  Slot slots_[kSlots]{};
};

}  // namespace hlad::ecu
