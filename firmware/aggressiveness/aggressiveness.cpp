// Aggressiveness estimation: the table lookup, the per-vehicle filter, the track bank.
#include "firmware/aggressiveness/aggressiveness.hpp"

#include "hlad/kappa_table.hpp"

namespace hlad::aggressiveness {

namespace {

namespace tbl = table;

constexpr int kNv = tbl::kVIntervals;
constexpr int kNr = tbl::kRIntervals;
static_assert(tbl::kFracBits == 14, "the table stores Q14 kappa");
static_assert(tbl::kVMax == 20.0 && tbl::kRMax == 0.24,
              "table universe = the estimator's universe (Table I)");
static_assert(kVMax.raw() == 20 * 65536, "20 m/s is exact in Q16");
static_assert(kNv >= 1 && kNv <= 256 && kNr >= 1 && kNr <= 256, "table size (the scale formats below)");

// Node position = input / step, as Q16 node units: pos = (raw * scale) >> shift, the scale a
// compile-time constant (relative error < 2e-8: under 2e-6 of a node, below a Q16 weight step).
// v: Q16 input, scale = kNv / 20 in Q24 (<= 12.8).  |r|: Q24 input, scale = kNr / 0.24 in Q20 (<= 1067).
using VScale = Fixed<int32_t, 24>;
using RScale = Fixed<int32_t, 20>;
constexpr int64_t kVScale = VScale::from_double(static_cast<double>(kNv) / tbl::kVMax).raw();
constexpr int64_t kRScale = RScale::from_double(static_cast<double>(kNr) / tbl::kRMax).raw();
static_assert(kVScale < INT32_MAX && kRScale < INT32_MAX, "scales inside their formats");
constexpr int kVShift = MetersPerSecond::kFracBits + VScale::kFracBits - 16;   // -> Q16
constexpr int kRShift = RadiansPerSecond::kFracBits + RScale::kFracBits - 16;  // -> Q16
constexpr int64_t kOneQ16 = int64_t{1} << 16;
// Largest products stay far inside int64 (inputs below the maxima).
static_assert(int64_t{20 * 65536} * kVScale < (int64_t{1} << 62), "v product range");
static_assert(int64_t{4026532} * kRScale < (int64_t{1} << 62), "r product range");

// Cell index and weight (Q16 in [0, 1]) for a node position; the last cell takes the clamped end.
struct Cell {
  int index;
  int64_t weight;
};
constexpr Cell cell(int64_t pos, int intervals) {
  if (pos < 0) return Cell{0, 0};  // not reached (inputs are >= 0 here); keeps the index in range
  const int64_t i = pos >> 16;
  if (i >= intervals) return Cell{intervals - 1, kOneQ16};  // scale rounding at the very top
  return Cell{static_cast<int>(i), pos & (kOneQ16 - 1)};
}

// The cell's four nodes, out of line: the table's decoding (firmware/aggressiveness/README.md)
// once per lookup, its block found once for the four corners.
[[gnu::noinline]] void corners(int i, int j, int16_t (&q)[4]) {
  tbl::cell(i, j, q);
}

}  // namespace

Q16 kappa_lookup(MetersPerSecond v, RadiansPerSecond r) {
  const RadiansPerSecond r_abs = abs(r);                // saturating: |min()| = max(), which overrides below
  if (v >= kVMax || r_abs >= kRMax) return Q16::one();  // the paper's override, exactly
  const int64_t v_raw = v.raw() < 0 ? 0 : v.raw();      // negative speed -> standstill
  const Cell cv = cell((v_raw * kVScale) >> kVShift, kNv);
  const Cell cr = cell((static_cast<int64_t>(r_abs.raw()) * kRScale) >> kRShift, kNr);
  int16_t q[4];  // (i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)
  corners(cv.index, cr.index, q);
  // Bilinear: along v in Q14 * Q16 = Q30, then along |r| to Q46, one rounding to Q16.
  const int64_t a0 = int64_t{q[0]} * kOneQ16 + (int64_t{q[1]} - q[0]) * cv.weight;
  const int64_t a1 = int64_t{q[2]} * kOneQ16 + (int64_t{q[3]} - q[2]) * cv.weight;
  const int64_t q46 = a0 * kOneQ16 + (a1 - a0) * cr.weight;
  const Q16 k = Q16::from_wide_raw(fixed_detail::shift_right_round(q46, 30));
  return clamp(k, Q16::zero(), Q16::one());
}

Q16 Estimator::step_instant(Q16 kappa_instant) {
  const UnitInterval x = fixed_cast<UnitInterval>(clamp(kappa_instant, Q16::zero(), Q16::one()));
  if (!started_) {
    state_ = x;  // a new vehicle starts from its first instantaneous kappa
    started_ = true;
  } else {
    state_ = state_ + params_.gain * (x - state_);  // exact discretisation of the first-order lag
  }
  return kappa();
}

void TrackBank::configure(const Params& p) {
  params_ = p;
  for (auto& s : slots_) s.estimator.configure(p);
}

void TrackBank::begin_cycle() {
  for (auto& s : slots_) s.seen = false;
}

int TrackBank::find(uint8_t track_id) const {
  for (int i = 0; i < kMaxTracks; ++i) {
    if (slots_[i].used && slots_[i].id == track_id) return i;
  }
  return -1;
}

Q16 TrackBank::update(uint8_t track_id, MetersPerSecond v, RadiansPerSecond r) {
  int i = find(track_id);
  last_status_ = TrackStatus::kOk;
  if (i < 0) {
    for (int k = 0; k < kMaxTracks && i < 0; ++k) {
      if (!slots_[k].used) i = k;
    }
    if (i < 0) {
      last_status_ = TrackStatus::kBankFull;  // the known tracks keep their slots
      ++overflow_count_;
      return kappa_lookup(v, r);
    }
    Slot& s = slots_[i];
    s.used = true;
    s.id = track_id;
    s.estimator.configure(params_);
    s.estimator.reset();
    last_status_ = TrackStatus::kNew;
  }
  Slot& s = slots_[i];
  s.seen = true;
  return s.estimator.step(v, r);
}

void TrackBank::end_cycle() {
  for (auto& s : slots_) {
    if (s.used && !s.seen) {
      s.used = false;  // lost: its filter restarts if the id comes back
      s.estimator.reset();
    }
  }
}

void TrackBank::reset() {
  for (auto& s : slots_) {
    s.used = false;
    s.seen = false;
    s.estimator.reset();
  }
  last_status_ = TrackStatus::kOk;
  overflow_count_ = 0;
}

Q16 TrackBank::kappa(uint8_t track_id) const {
  const int i = find(track_id);
  return i < 0 ? Q16::zero() : slots_[i].estimator.kappa();
}

int TrackBank::size() const {
  int n = 0;
  for (const auto& s : slots_) n += s.used ? 1 : 0;
  return n;
}

}  // namespace hlad::aggressiveness
