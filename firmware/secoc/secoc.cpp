// SecOC profile 1 on the secured frames of hlad.dbc (firmware/secoc/secoc.hpp).
#include "firmware/secoc/secoc.hpp"

namespace hlad::secoc {
namespace {

constexpr unsigned kFreshnessShift = 20U;  // FRESHNESS at bits 20..27
constexpr unsigned kMacShift = 28U;        // MAC at bits 28..51
constexpr unsigned kCounterShift = 52U;    // COUNTER at bits 52..55
constexpr uint64_t kTruncMask = (uint64_t{1} << kTruncatedFreshnessBits) - 1U;
static_assert(kFreshnessShift + kTruncatedFreshnessBits == kMacShift && kMacShift + kMacBits == kCounterShift,
              "payload, FRESHNESS, MAC and COUNTER follow each other");

// The value nearest h (within -128 .. +127) whose low 8 bits are t.
uint64_t nearest(uint64_t h, uint8_t t) {
  const uint64_t base = h >= 128U ? h - 128U : 0U;
  return (base + ((t - base) & kTruncMask)) & kFreshnessMask;
}

}  // namespace

// FRESHNESS: bits 20..23 in byte 2's high nibble, 24..27 in byte 3's low nibble. MAC: bits 28..31
// in byte 3's high nibble, bytes 4 and 5, bits 48..51 in byte 6's low nibble. COUNTER: byte 6's
// high nibble.
uint8_t truncated_freshness(const uint8_t (&data)[kFrameBytes]) {
  return static_cast<uint8_t>((data[2] >> 4) | ((data[3] & 0x0FU) << 4));
}

uint32_t mac_field(const uint8_t (&data)[kFrameBytes]) {
  return (static_cast<uint32_t>(data[3]) >> 4) | (static_cast<uint32_t>(data[4]) << 4) |
         (static_cast<uint32_t>(data[5]) << 12) | ((static_cast<uint32_t>(data[6]) & 0x0FU) << 20);
}

void write_secured_fields(uint8_t (&data)[kFrameBytes], uint8_t truncated, uint32_t mac) {
  data[2] = static_cast<uint8_t>((data[2] & 0x0FU) | ((truncated & 0x0FU) << 4));
  data[3] = static_cast<uint8_t>((truncated >> 4) | ((mac & 0x0FU) << 4));
  data[4] = static_cast<uint8_t>(mac >> 4);
  data[5] = static_cast<uint8_t>(mac >> 12);
  data[6] = static_cast<uint8_t>((data[6] & 0xF0U) | ((mac >> 20) & 0x0FU));
}

void mac_input(uint16_t data_id, const uint8_t (&data)[kFrameBytes], uint64_t freshness,
               uint8_t (&out)[kMacInputBytes]) {
  out[0] = static_cast<uint8_t>(data_id >> 8);
  out[1] = static_cast<uint8_t>(data_id);
  // Authentic PDU: the payload (bits 0..19) and the COUNTER above it, 24 bits.
  out[2] = data[0];
  out[3] = data[1];
  out[4] = static_cast<uint8_t>((data[2] & 0x0FU) | (data[6] & 0xF0U));
  // The freshness value big-endian, from its two 32-bit halves (no 64-bit shift in a loop).
  const uint32_t hi = static_cast<uint32_t>(freshness >> 32U);
  const uint32_t lo = static_cast<uint32_t>(freshness);
  out[5] = static_cast<uint8_t>(hi >> 24U);
  out[6] = static_cast<uint8_t>(hi >> 16U);
  out[7] = static_cast<uint8_t>(hi >> 8U);
  out[8] = static_cast<uint8_t>(hi);
  out[9] = static_cast<uint8_t>(lo >> 24U);
  out[10] = static_cast<uint8_t>(lo >> 16U);
  out[11] = static_cast<uint8_t>(lo >> 8U);
  out[12] = static_cast<uint8_t>(lo);
}

void mac2(const Cmac& cmac, const uint8_t (&in0)[kMacInputBytes], const uint8_t (&in1)[kMacInputBytes],
          uint32_t* mac0, uint32_t* mac1) {
  cmac.tag2_13_first24(in0, in1, mac0, mac1);
}

// ---- sender ---------------------------------------------------------------------------------------

void Transmitter::configure(const TxParams& p) {
  cmac_ = p.cmac;
  fv_ = p.first_freshness & kFreshnessMask;
  sync_period_ = p.sync_period;
}

void Transmitter::protect2(hal::CanFrame* f0, uint16_t id0, hal::CanFrame* f1, uint16_t id1) const {
  uint8_t in0[kMacInputBytes], in1[kMacInputBytes];
  mac_input(id0, f0->data, fv_, in0);
  mac_input(id1, f1->data, fv_, in1);
  uint32_t m0 = 0, m1 = 0;
  if (cmac_ != nullptr) mac2(*cmac_, in0, in1, &m0, &m1);
  const uint8_t t = static_cast<uint8_t>(fv_ & kTruncMask);
  write_secured_fields(f0->data, t, m0);
  write_secured_fields(f1->data, t, m1);
}

void Transmitter::protect(hal::CanFrame* f, uint16_t id) const {
  hal::CanFrame idle = *f;
  protect2(f, id, &idle, id);
}

// ---- receiver -------------------------------------------------------------------------------------

void Receiver::configure(const RxParams& p) {
  params_ = p;
  if (params_.channel_count > kMaxChannels) params_.channel_count = kMaxChannels;
  if (params_.channel_count < 0) params_.channel_count = 0;
  if (params_.window > kTruncMask) params_.window = static_cast<uint16_t>(kTruncMask);
  reset();
}

void Receiver::reset() {
  for (int c = 0; c < kMaxChannels; ++c) {
    last_[c] = 0;
    synced_[c] = false;
  }
  hint_ = params_.known_freshness & kFreshnessMask;
  stats_ = RxStats{};
}

void Receiver::on_sync(uint64_t freshness) {
  hint_ = freshness & kFreshnessMask;  // the latest proposal, authentic or not (docs/security.md)
  ++stats_.syncs;
}

int Receiver::channel_of(uint32_t can_id) const {
  for (int c = 0; c < params_.channel_count; ++c) {
    if (params_.channels[c].can_id == can_id) return c;
  }
  return -1;
}

int Receiver::candidates(int channel, uint8_t truncated, uint64_t* first, uint64_t* second) const {
  int k = 0;
  if (synced_[channel]) {
    const uint64_t delta = (truncated - last_[channel]) & kTruncMask;
    if (delta >= 1U && delta <= params_.window) {
      *first = (last_[channel] + delta) & kFreshnessMask;
      k = 1;
    }
  }
  const uint64_t c = nearest(hint_, truncated);
  const bool newer = !synced_[channel] || c > last_[channel];
  if (newer && (k == 0 || c != *first)) {
    *(k == 0 ? first : second) = c;
    ++k;
  }
  return k;
}

// One AES call per two jobs (frame index, candidate value), while the budget lasts; ok[j] is the
// MAC verdict of jobs[j]; returns how many jobs were verified.
int Receiver::run(Job* jobs, int n, const hal::CanFrame* const* frames, int budget, bool* ok) const {
  int done = 0;
  for (int j = 0; j < n && j / 2 < budget; j += 2) {  // bounded by n <= kMaxBatch
    const Job& a = jobs[j];
    const Job& b = jobs[j + 1 < n ? j + 1 : j];
    const hal::CanFrame& fa = *frames[a.frame];
    const hal::CanFrame& fb = *frames[b.frame];
    uint8_t in_a[kMacInputBytes], in_b[kMacInputBytes];
    mac_input(params_.channels[a.channel].data_id, fa.data, a.value, in_a);
    mac_input(params_.channels[b.channel].data_id, fb.data, b.value, in_b);
    uint32_t mac_a = 0, mac_b = 0;
    mac2(*params_.cmac, in_a, in_b, &mac_a, &mac_b);
    ok[j] = mac_a == mac_field(fa.data);
    ok[j + 1 < n ? j + 1 : j] = j + 1 < n ? mac_b == mac_field(fb.data) : ok[j];
    done = j + 1 < n ? j + 2 : j + 1;
  }
  return done;
}

void Receiver::count(Verdict v) {
  switch (v) {
    case Verdict::kAuthentic:
      ++stats_.authentic;
      break;
    case Verdict::kStale:
      ++stats_.stale;
      break;
    case Verdict::kMacMismatch:
      ++stats_.mac_mismatch;
      break;
    case Verdict::kOverBudget:
      ++stats_.over_budget;
      break;
    case Verdict::kNotSecured:
      break;
  }
}

void Receiver::verify(const hal::CanFrame* const* frames, int n, Verdict* verdicts, int mac_budget) {
  for (int i = kMaxBatch; i < n; ++i) verdicts[i] = Verdict::kOverBudget;  // beyond one batch
  n = n > kMaxBatch ? kMaxBatch : n;
  // First pass: every frame's first candidate (the window's, else the sync frame's).
  Job first[kMaxBatch], second[kMaxBatch];
  int job_of[kMaxBatch] = {};  // -1: decided without a MAC
  uint64_t alternative[kMaxBatch];
  bool has_alternative[kMaxBatch] = {};
  int n_first = 0;
  for (int i = 0; i < n; ++i) {
    const hal::CanFrame& f = *frames[i];
    const int ch = channel_of(f.id);
    job_of[i] = -1;
    has_alternative[i] = false;
    alternative[i] = 0;
    verdicts[i] = Verdict::kNotSecured;
    if (ch < 0 || f.dlc != kFrameBytes || params_.cmac == nullptr) continue;
    uint64_t value = 0;
    const int k = candidates(ch, truncated_freshness(f.data), &value, &alternative[i]);
    if (k == 0) {  // only when synchronised: then the sync frame's proposal is not newer
      verdicts[i] = Verdict::kStale;
      continue;
    }
    has_alternative[i] = k == 2;
    job_of[i] = n_first;
    first[n_first++] = Job{i, ch, value};
  }
  bool ok1[kMaxBatch];
  const int ran1 = run(first, n_first, frames, mac_budget, ok1);
  // Second pass: frames whose first candidate failed try the sync frame's.
  int second_of[kMaxBatch];
  int n_second = 0;
  for (int i = 0; i < n; ++i) {
    const int j = job_of[i];
    second_of[i] = -1;
    if (j >= 0 && j < ran1 && !ok1[j] && has_alternative[i]) {
      second_of[i] = n_second;
      second[n_second++] = Job{i, first[j].channel, alternative[i]};
    }
  }
  bool ok2[kMaxBatch];
  const int ran2 = run(second, n_second, frames, mac_budget - (ran1 + 1) / 2, ok2);
  // In arrival order: each value is taken once, increasing.
  for (int i = 0; i < n; ++i) {
    const int j = job_of[i];
    if (j >= 0) {
      const int s2 = second_of[i];
      const bool by_window = j < ran1 && ok1[j];
      const bool by_sync = s2 >= 0 && s2 < ran2 && ok2[s2];
      const int ch = first[j].channel;
      if (!by_window && !by_sync) {
        const bool unverified = j >= ran1 || (s2 >= 0 && s2 >= ran2);
        verdicts[i] = unverified ? Verdict::kOverBudget : Verdict::kMacMismatch;
      } else {
        const uint64_t value = by_window ? first[j].value : second[s2].value;
        if (synced_[ch] && value <= last_[ch]) {
          verdicts[i] = Verdict::kStale;  // the same value again within this batch: a replay
        } else {
          stats_.resynced += by_sync || (synced_[ch] && value > last_[ch] + params_.window) ? 1U : 0U;
          last_[ch] = value;
          synced_[ch] = true;
          verdicts[i] = Verdict::kAuthentic;
        }
      }
    }
    count(verdicts[i]);
  }
}

}  // namespace hlad::secoc
