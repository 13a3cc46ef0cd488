// SecOC profile 1 on the secured frames of hlad.dbc (firmware/secoc/secoc.hpp).
#include "firmware/secoc/secoc.hpp"

namespace hlad::secoc {
namespace {

constexpr unsigned kFreshnessShift = 20U;  // FRESHNESS at bits 20..27
constexpr unsigned kMacShift = 28U;        // MAC at bits 28..51
constexpr unsigned kCounterShift = 52U;    // COUNTER at bits 52..55
constexpr uint64_t kPayloadMask = (uint64_t{1} << kFreshnessShift) - 1U;
constexpr uint64_t kTruncMask = (uint64_t{1} << kTruncatedFreshnessBits) - 1U;
constexpr uint64_t kMacMask = (uint64_t{1} << kMacBits) - 1U;
static_assert(kFreshnessShift + kTruncatedFreshnessBits == kMacShift && kMacShift + kMacBits == kCounterShift,
              "payload, FRESHNESS, MAC and COUNTER follow each other");

uint64_t le64(const uint8_t (&data)[kFrameBytes]) {
  uint64_t v = 0;
  for (int i = kFrameBytes - 1; i >= 0; --i) v = (v << 8) | data[i];
  return v;
}

// The value nearest h (within -128 .. +127) whose low 8 bits are t.
uint64_t nearest(uint64_t h, uint8_t t) {
  const uint64_t base = h >= 128U ? h - 128U : 0U;
  return (base + ((t - base) & kTruncMask)) & kFreshnessMask;
}

uint32_t truncated_mac(const Block& tag) {  // the most significant 24 bits (SecOC truncation)
  return (static_cast<uint32_t>(tag.b[0]) << 16) | (static_cast<uint32_t>(tag.b[1]) << 8) | tag.b[2];
}

}  // namespace

uint8_t truncated_freshness(const uint8_t (&data)[kFrameBytes]) {
  return static_cast<uint8_t>((le64(data) >> kFreshnessShift) & kTruncMask);
}

uint32_t mac_field(const uint8_t (&data)[kFrameBytes]) {
  return static_cast<uint32_t>((le64(data) >> kMacShift) & kMacMask);
}

void write_secured_fields(uint8_t (&data)[kFrameBytes], uint8_t truncated, uint32_t mac) {
  uint64_t v = le64(data) & ~((kTruncMask << kFreshnessShift) | (kMacMask << kMacShift));
  v |= (static_cast<uint64_t>(truncated) << kFreshnessShift) |
       ((static_cast<uint64_t>(mac) & kMacMask) << kMacShift);
  for (uint8_t& byte : data) {
    byte = static_cast<uint8_t>(v);
    v >>= 8;
  }
}

void mac_input(uint16_t data_id, const uint8_t (&data)[kFrameBytes], uint64_t freshness,
               uint8_t (&out)[kMacInputBytes]) {
  const uint64_t v = le64(data);
  // Authentic PDU: the payload (bits 0..19) and the COUNTER above it, 24 bits.
  const uint32_t pdu =
      static_cast<uint32_t>((v & kPayloadMask) | (((v >> kCounterShift) & 0x0FU) << kFreshnessShift));
  out[0] = static_cast<uint8_t>(data_id >> 8);
  out[1] = static_cast<uint8_t>(data_id);
  out[2] = static_cast<uint8_t>(pdu);
  out[3] = static_cast<uint8_t>(pdu >> 8);
  out[4] = static_cast<uint8_t>(pdu >> 16);
  for (int i = 0; i < 8; ++i) out[5 + i] = static_cast<uint8_t>(freshness >> (56 - 8 * i));
}

void mac2(const Cmac& cmac, const uint8_t (&in0)[kMacInputBytes], const uint8_t (&in1)[kMacInputBytes],
          uint32_t* mac0, uint32_t* mac1) {
  Block t0, t1;
  cmac.tag2_short(in0, kMacInputBytes, in1, kMacInputBytes, &t0, &t1);
  *mac0 = truncated_mac(t0);
  *mac1 = truncated_mac(t1);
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

int Receiver::run(const Job* jobs, int n, const hal::CanFrame* const* frames, int budget, bool* ok) const {
  int calls = 0;
  for (int j = 0; j < n && calls < budget; j += 2) {  // bounded by n <= kMaxBatch
    const Job& a = jobs[j];
    const Job& b = jobs[j + 1 < n ? j + 1 : j];
    const hal::CanFrame& fa = *frames[a.frame];
    const hal::CanFrame& fb = *frames[b.frame];
    uint8_t in_a[kMacInputBytes], in_b[kMacInputBytes];
    mac_input(params_.channels[channel_of(fa.id)].data_id, fa.data, a.value, in_a);
    mac_input(params_.channels[channel_of(fb.id)].data_id, fb.data, b.value, in_b);
    uint32_t mac_a = 0, mac_b = 0;
    mac2(*params_.cmac, in_a, in_b, &mac_a, &mac_b);
    ok[j] = mac_a == mac_field(fa.data);
    if (j + 1 < n) ok[j + 1] = mac_b == mac_field(fb.data);
    ++calls;
  }
  return calls;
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
  if (n > kMaxBatch) {
    for (int i = kMaxBatch; i < n; ++i) verdicts[i] = Verdict::kOverBudget;  // GCOVR_EXCL_LINE
    n = kMaxBatch;
  }
  // Per frame: its candidates, whether each was verified and with which result.
  uint64_t second[kMaxBatch] = {};
  bool has_second[kMaxBatch] = {};
  Job first_jobs[kMaxBatch] = {}, second_jobs[kMaxBatch] = {};
  int job_of[kMaxBatch];  // index into first_jobs, -1: decided without a MAC
  int n_first = 0;
  for (int i = 0; i < n; ++i) {
    job_of[i] = -1;
    const hal::CanFrame& f = *frames[i];
    const int ch = channel_of(f.id);
    if (ch < 0 || f.dlc != kFrameBytes || params_.cmac == nullptr) {
      verdicts[i] = Verdict::kNotSecured;
      continue;
    }
    uint64_t first = 0;
    const int k = candidates(ch, truncated_freshness(f.data), &first, &second[i]);
    if (k == 0) {  // only when synchronised: then the sync frame's proposal is not newer
      verdicts[i] = Verdict::kStale;
      continue;
    }
    has_second[i] = k == 2;
    job_of[i] = n_first;
    first_jobs[n_first++] = Job{i, first};
  }
  bool ok1[kMaxBatch] = {};
  const int calls1 = run(first_jobs, n_first, frames, mac_budget, ok1);
  const int ran1 = calls1 * 2 < n_first ? calls1 * 2 : n_first;
  // Frames whose first candidate failed try the sync frame's.
  int n_second = 0;
  int second_of[kMaxBatch];
  for (int i = 0; i < n; ++i) {
    second_of[i] = -1;
    const int j = job_of[i];
    if (j >= 0 && j < ran1 && !ok1[j] && has_second[i]) {
      second_of[i] = n_second;
      second_jobs[n_second++] = Job{i, second[i]};
    }
  }
  bool ok2[kMaxBatch] = {};
  const int calls2 = run(second_jobs, n_second, frames, mac_budget - calls1, ok2);
  const int ran2 = calls2 * 2 < n_second ? calls2 * 2 : n_second;
  // In arrival order: each value is taken once, increasing.
  for (int i = 0; i < n; ++i) {
    const int j = job_of[i];
    if (j < 0) {
      count(verdicts[i]);
      continue;
    }
    const int s = second_of[i];
    const bool by_window = j < ran1 && ok1[j];
    const bool by_sync = s >= 0 && s < ran2 && ok2[s];
    if (!by_window && !by_sync) {
      const bool unverified = j >= ran1 || (s >= 0 && s >= ran2);
      verdicts[i] = unverified ? Verdict::kOverBudget : Verdict::kMacMismatch;
      count(verdicts[i]);
      continue;
    }
    const int ch = channel_of(frames[i]->id);
    const uint64_t value = by_window ? first_jobs[j].value : second_jobs[s].value;
    if (synced_[ch] && value <= last_[ch]) {
      verdicts[i] = Verdict::kStale;  // the same value again within this batch: a replay
    } else {
      stats_.resynced += (synced_[ch] && value > last_[ch] + params_.window) || by_sync ? 1U : 0U;
      last_[ch] = value;
      synced_[ch] = true;
      verdicts[i] = Verdict::kAuthentic;
    }
    count(verdicts[i]);
  }
}

}  // namespace hlad::secoc
