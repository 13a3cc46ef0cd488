// Aggressiveness estimation (paper Sec. III-B, Table I; docs/model.md, "Aggressiveness") in fixed point.
//
// kappa_lookup: the instantaneous aggressiveness kappa(v, |r|) in [0, 1], read by bilinear
// interpolation from a table that the build generates from the exact double Mamdani inference
// (tools/gen/fuzzy_mamdani.hpp -> hlad-kappagen -> hlad/kappa_table.hpp). The firmware never runs
// the inference. Estimator: one vehicle's kappa low-pass filtered (tau_kappa).
// TrackBank: an Estimator per tracked vehicle (the neighbours and the ego), keyed by track id.
#pragma once

#include <cstdint>

#include "firmware/fixed/compile_time.hpp"
#include "firmware/fixed/units.hpp"
#include "hlad/params.hpp"

namespace hlad::aggressiveness {

// Universe maxima of the fuzzy inputs (Table I). At or beyond either one the override gives kappa = 1.
inline constexpr MetersPerSecond kVMax = MetersPerSecond::from_double(20.0);
// 0.24 rad/s is not a Q24 value: the override starts at the first raw >= 0.24 (the ceiling).
inline constexpr RadiansPerSecond kRMax = RadiansPerSecond::from_raw(4026532);
static_assert(4026531.0 / 16777216.0 < 0.24 && 4026532.0 / 16777216.0 >= 0.24,
              "kRMax is the smallest Q24 value at or above 0.24 rad/s");

// kappa(v, |r|) in Q16, in [0, 1].
// - r enters as |r| (the paper's input is the yaw rate's magnitude); |Q24 min| saturates to max.
// - A negative speed (a raw CAN value below zero: sensor offset at standstill, or reversing,
//   which this model does not drive) is treated as 0 m/s.
// - v >= 20 m/s or |r| >= 0.24 rad/s (any raw value out of the universe) gives exactly 1.
// Worst error against the exact inference: <= 0.005 (measured by the generator and the tests).
Q16 kappa_lookup(MetersPerSecond v, RadiansPerSecond r);

struct Params {
  Seconds tau_kappa;  // filter time constant
  Period dt;          // the estimator's step (the 10 ms cycle)
  UnitInterval gain;  // 1 - exp(-dt/tau): the exact discretisation of the first-order lag
};

// Compile-time conversion of the parameter file (no floating point at run time). tau > 0.
// tau_kappa belongs to the model's parameter set (the calibration fits it per model).
constexpr Params make_params(const params::Model& m, const params::Control& c) {
  return Params{Seconds::from_double(m.tau_kappa), Period::from_double(c.cycle_time),
                UnitInterval::from_double(1.0 - ct::exp(-c.cycle_time / m.tau_kappa))};
}
constexpr bool every_tau_kappa_positive() {
  for (int i = 0; i < params::kModelCount; ++i) {
    if (!(params::kModels[i]->tau_kappa > 0.0)) return false;
  }
  return true;
}
static_assert(every_tau_kappa_positive(), "tau_kappa must be positive in every [model] section");
static_assert(params::kControl.cycle_time > 0.0, "the cycle time must be positive");
// The estimator's parameters before configure(): the first model's (the ECU configures its own).
inline constexpr Params kDefaultParams = make_params(*params::kModels[0], params::kControl);

// One vehicle's filtered kappa: kappa_f += (1 - exp(-dt/tau)) (kappa - kappa_f) each step, the
// exact discretisation of tau dkappa_f/dt = kappa - kappa_f with kappa held over the step. The
// first step after reset() starts the filter at that step's instantaneous kappa (no ramp from 0).
class Estimator {
 public:
  constexpr Estimator() = default;
  explicit constexpr Estimator(const Params& p) : params_(p) {}
  void configure(const Params& p) { params_ = p; }
  // One cycle: kappa_lookup(v, r) filtered. Returns the filtered kappa.
  Q16 step(MetersPerSecond v, RadiansPerSecond r) { return step_instant(kappa_lookup(v, r)); }
  // One cycle with the instantaneous kappa given (clamped to [0, 1]).
  Q16 step_instant(Q16 kappa_instant);
  void reset() {
    state_ = UnitInterval::zero();
    started_ = false;
  }
  // The filtered kappa; 0 before the first step.
  Q16 kappa() const { return fixed_cast<Q16>(state_); }
  bool started() const { return started_; }

 private:
  Params params_ = kDefaultParams;
  UnitInterval state_ = UnitInterval::zero();  // Q30 state: the Q16 rounding would stall the lag
  bool started_ = false;
};

// Capacity: the neighbours of the object list plus the ego vehicle itself.
inline constexpr int kMaxNeighbours = 4;
inline constexpr int kMaxTracks = kMaxNeighbours + 1;
// Suggested id for the ego vehicle's own track (object-list ids are expected below it).
inline constexpr uint8_t kEgoTrackId = 0xFF;

enum class TrackStatus : uint8_t {
  kOk,        // filtered kappa of a known or newly admitted track
  kNew,       // a new track: its filter started at this instantaneous kappa
  kBankFull,  // no free slot: the instantaneous kappa is returned unfiltered, nothing stored
};

// One cycle: begin_cycle(); update(id, v, r) for every vehicle seen this cycle; end_cycle() drops
// (and resets) every track not updated since begin_cycle(), so a lost track that reappears starts
// afresh from its first instantaneous kappa. A track updated twice in a cycle is stepped twice.
class TrackBank {
 public:
  constexpr TrackBank() = default;
  explicit constexpr TrackBank(const Params& p) : params_(p) {}
  void configure(const Params& p);
  void begin_cycle();
  Q16 update(uint8_t track_id, MetersPerSecond v, RadiansPerSecond r);
  void end_cycle();
  void reset();

  // The filtered kappa of a track; 0 if the bank does not hold it (see has()).
  Q16 kappa(uint8_t track_id) const;
  bool has(uint8_t track_id) const { return find(track_id) >= 0; }
  int size() const;
  // What the last update() did, and how many updates found the bank full since reset().
  TrackStatus last_status() const { return last_status_; }
  uint32_t overflow_count() const { return overflow_count_; }

 private:
  struct Slot {
    Estimator estimator;
    uint8_t id = 0;
    bool used = false;
    bool seen = false;  // updated since begin_cycle()
  };
  int find(uint8_t track_id) const;

  Params params_ = kDefaultParams;
  Slot slots_[kMaxTracks];
  TrackStatus last_status_ = TrackStatus::kOk;
  uint32_t overflow_count_ = 0;
};
static_assert(kMaxTracks > 0 && kMaxTracks <= 32, "track bank capacity");

}  // namespace hlad::aggressiveness
