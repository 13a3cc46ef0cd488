// Authenticated CAN frames: AUTOSAR SecOC profile 1 (a 24-bit truncated AES-128-CMAC and an 8-bit
// truncated freshness value) on the secured messages of can_dbc/hlad.dbc. The sender writes
// FRESHNESS and MAC into each secured frame; the receiver rebuilds the full freshness value,
// verifies the MAC and accepts each value once, in increasing order. Rules, window and
// resynchronisation: firmware/secoc/README.md and docs/security.md.
//
// Frame layout (the DBC generator enforces it for every message with FRESHNESS and MAC):
//   bits 0..19 payload | 20..27 FRESHNESS | 28..51 MAC | 52..55 COUNTER | 56..63 CHECKSUM (E2E)
// MAC = the first 24 bits of CMAC(key, data id (2 bytes) | authentic PDU (3 bytes: payload bits
// 0..19, then COUNTER) | full freshness value (8 bytes, big-endian)); one AES block per frame.
#pragma once

#include <cstdint>

#include "firmware/secoc/cmac.hpp"
#include "hal/can.hpp"

namespace hlad::secoc {

inline constexpr int kMacBits = 24;
inline constexpr int kTruncatedFreshnessBits = 8;
inline constexpr int kFreshnessBits = 48;  // the full freshness value: 2^48 cycles last 89,000 years
inline constexpr uint64_t kFreshnessMask = (uint64_t{1} << kFreshnessBits) - 1U;
inline constexpr int kFrameBytes = 8;
inline constexpr int kMacInputBytes = 13;  // one CMAC block (padded)
static_assert(kMacInputBytes < kBlockBytes, "one AES block per frame");

// The secured fields of a frame.
uint8_t truncated_freshness(const uint8_t (&data)[kFrameBytes]);
uint32_t mac_field(const uint8_t (&data)[kFrameBytes]);
void write_secured_fields(uint8_t (&data)[kFrameBytes], uint8_t truncated, uint32_t mac);
// What the MAC covers.
void mac_input(uint16_t data_id, const uint8_t (&data)[kFrameBytes], uint64_t freshness,
               uint8_t (&out)[kMacInputBytes]);
// The 24-bit MACs of two inputs (one AES call).
void mac2(const Cmac& cmac, const uint8_t (&in0)[kMacInputBytes], const uint8_t (&in1)[kMacInputBytes],
          uint32_t* mac0, uint32_t* mac1);

// One secured message: its CAN id and its data id (the DBC's HladSecOcDataId).
struct Channel {
  uint32_t can_id;
  uint16_t data_id;
};
inline constexpr int kMaxChannels = 4;

// ---- sender ---------------------------------------------------------------------------------------
struct TxParams {
  const Cmac* cmac;          // the key (owned by the caller, configured before)
  uint64_t first_freshness;  // the value of the first cycle: the boot epoch << 32 (key slot)
  uint16_t sync_period;      // cycles between two sync frames (the full freshness value)
};

// The sender's freshness value counts its cycles: every secured frame of one cycle and the sync
// frame of that cycle carry the same value; end_cycle() advances it.
class Transmitter {
 public:
  void configure(const TxParams& p);
  // Writes FRESHNESS and MAC into two frames of secured messages (data ids id0, id1), one AES
  // call; the caller packs the payload and COUNTER before and seals the CHECKSUM after.
  void protect2(hal::CanFrame* f0, uint16_t id0, hal::CanFrame* f1, uint16_t id1) const;
  void protect(hal::CanFrame* f, uint16_t id) const;  // one frame (the other lane idle)
  uint64_t freshness() const { return fv_; }
  bool sync_due() const { return sync_period_ != 0U && fv_ % sync_period_ == 0U; }
  void end_cycle() { fv_ = (fv_ + 1U) & kFreshnessMask; }

 private:
  const Cmac* cmac_ = nullptr;
  uint64_t fv_ = 0;
  uint16_t sync_period_ = 0;
};

// ---- receiver -------------------------------------------------------------------------------------
enum class Verdict : uint8_t {
  kAuthentic = 0,
  kNotSecured,   // not a channel of this receiver, or not 8 bytes
  kStale,        // outside the window: older than (or as old as) the last accepted value
  kMacMismatch,  // the MAC is wrong for every candidate value: forged, or a replay
  kOverBudget,   // not verified: the cycle's MAC budget was spent (counted as a failure)
};

struct RxParams {
  const Cmac* cmac;
  Channel channels[kMaxChannels];
  int channel_count;
  uint16_t window;  // accepted: 1..window ahead of the last accepted value (at most 255)
  // The sender's value as this receiver last knew it: the first frames are verified under the
  // value nearest it until a frame or a sync frame says more (0 when provisioned; a production
  // receiver keeps it across restarts, docs/security.md).
  uint64_t known_freshness;
};

struct RxStats {
  uint32_t authentic = 0;
  uint32_t stale = 0;
  uint32_t mac_mismatch = 0;
  uint32_t over_budget = 0;
  uint32_t syncs = 0;     // sync frames taken as a resynchronisation proposal
  uint32_t resynced = 0;  // frames accepted under the sync frame's value (a jump)
};

inline constexpr int kMaxBatch = 8;  // frames per verify() call

// Per channel the last accepted full freshness value; per sender the latest sync frame's value
// (at start the known value). A frame is verified under the value ahead of the last accepted one
// by 1..window whose low 8 bits it carries; when that fails or does not exist, under the value
// nearest the latest sync frame's, which is only a proposal: the frame's MAC, over the full
// value, must verify.
class Receiver {
 public:
  void configure(const RxParams& p);
  // Start-up: no value accepted yet, the known value as the proposal.
  void reset();
  // A sync frame of the sender: the full freshness value of its cycle.
  void on_sync(uint64_t freshness);
  // Verifies frames[0 .. n) in arrival order (n <= kMaxBatch), spending at most mac_budget MACs;
  // verdicts[i] for frames[i]; the values of the authentic frames are taken, in order.
  void verify(const hal::CanFrame* const* frames, int n, Verdict* verdicts, int mac_budget);
  int channel_of(uint32_t can_id) const;
  bool synchronised(int channel) const { return synced_[channel]; }
  uint64_t last_accepted(int channel) const { return last_[channel]; }
  const RxStats& stats() const { return stats_; }

 private:
  struct Job {
    int frame;
    int channel;
    uint64_t value;
  };
  // The candidate values of one frame (0, 1 or 2 of them, the window's first).
  int candidates(int channel, uint8_t truncated, uint64_t* first, uint64_t* second) const;
  // MACs of the jobs, two per AES call, while the budget lasts; ok[j] for jobs[j]; returns how many
  // jobs were verified.
  int run(Job* jobs, int n, const hal::CanFrame* const* frames, int budget, bool* ok) const;
  void count(Verdict v);

  RxParams params_{};
  uint64_t last_[kMaxChannels] = {};
  bool synced_[kMaxChannels] = {};
  uint64_t hint_ = 0;
  RxStats stats_;
};

}  // namespace hlad::secoc
