// The STM32F4-class bxCAN peripheral (RM0090 ch. 32) as a CanPort: init with the INRQ/INAK
// handshake and bit timing, 32-bit mask acceptance filters for standard ids into FIFO0, send into
// a free TX mailbox, the FIFO0 interrupt copying frames into a static ring, bus state from ESR.
// The register block comes in through a pointer: the target passes CAN1 (0x40006400), the host
// tests a fake block in RAM plus a hook that models the hardware's reaction to writes.
// Clock enable (RCC_APB1ENR.CAN1EN), pins (AF9) and the NVIC are the board's job, not this one's.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "hal/can.hpp"

namespace hlad::hal {

// ---- register block (RM0090 rev 19, 32.9.5 "bxCAN register map") --------------------------
struct BxcanTxMailbox {
  volatile uint32_t TIR;   // identifier, TXRQ
  volatile uint32_t TDTR;  // DLC, time
  volatile uint32_t TDLR;  // data bytes 0..3
  volatile uint32_t TDHR;  // data bytes 4..7
};
struct BxcanRxMailbox {
  volatile uint32_t RIR;
  volatile uint32_t RDTR;  // DLC, FMI, time
  volatile uint32_t RDLR;
  volatile uint32_t RDHR;
};
struct BxcanFilterBank {
  volatile uint32_t FR1;  // 32-bit mask mode: identifier
  volatile uint32_t FR2;  // 32-bit mask mode: mask
};
struct BxcanRegs {
  volatile uint32_t MCR;     // 0x000
  volatile uint32_t MSR;     // 0x004
  volatile uint32_t TSR;     // 0x008
  volatile uint32_t RF0R;    // 0x00C
  volatile uint32_t RF1R;    // 0x010
  volatile uint32_t IER;     // 0x014
  volatile uint32_t ESR;     // 0x018
  volatile uint32_t BTR;     // 0x01C
  uint32_t reserved0[88];    // 0x020..0x17F
  BxcanTxMailbox tx[3];      // 0x180, 0x190, 0x1A0
  BxcanRxMailbox rx[2];      // 0x1B0 FIFO0, 0x1C0 FIFO1
  uint32_t reserved1[12];    // 0x1D0..0x1FF
  volatile uint32_t FMR;     // 0x200
  volatile uint32_t FM1R;    // 0x204
  uint32_t reserved2;        // 0x208
  volatile uint32_t FS1R;    // 0x20C
  uint32_t reserved3;        // 0x210
  volatile uint32_t FFA1R;   // 0x214
  uint32_t reserved4;        // 0x218
  volatile uint32_t FA1R;    // 0x21C
  uint32_t reserved5[8];     // 0x220..0x23F
  BxcanFilterBank bank[28];  // 0x240..0x31C
};
static_assert(offsetof(BxcanRegs, BTR) == 0x01C, "RM0090 register map");
static_assert(offsetof(BxcanRegs, tx) == 0x180, "RM0090 register map");
static_assert(offsetof(BxcanRegs, rx) == 0x1B0, "RM0090 register map");
static_assert(offsetof(BxcanRegs, FMR) == 0x200, "RM0090 register map");
static_assert(offsetof(BxcanRegs, FA1R) == 0x21C, "RM0090 register map");
static_assert(offsetof(BxcanRegs, bank) == 0x240, "RM0090 register map");
static_assert(sizeof(BxcanRegs) == 0x320, "RM0090 register map");

inline constexpr uintptr_t kBxcan1Base = 0x40006400U;  // CAN1 on APB1 (RM0090 table 1)

namespace bxcan {
// MCR
inline constexpr uint32_t kMcrInrq = 1U << 0;
inline constexpr uint32_t kMcrSleep = 1U << 1;
inline constexpr uint32_t kMcrTxfp = 1U << 2;
inline constexpr uint32_t kMcrRflm = 1U << 3;
inline constexpr uint32_t kMcrNart = 1U << 4;
inline constexpr uint32_t kMcrAbom = 1U << 6;
inline constexpr uint32_t kMcrDbf = 1U << 16;  // freeze CAN while the core is halted by a debugger
// MSR
inline constexpr uint32_t kMsrInak = 1U << 0;
inline constexpr uint32_t kMsrSlak = 1U << 1;
// TSR: transmit mailbox empty flags
inline constexpr uint32_t kTsrTme0 = 1U << 26;
// RF0R
inline constexpr uint32_t kRfFmpMask = 3U << 0;
inline constexpr uint32_t kRfFull = 1U << 3;
inline constexpr uint32_t kRfFovr = 1U << 4;
inline constexpr uint32_t kRfRfom = 1U << 5;
// IER
inline constexpr uint32_t kIerFmpie0 = 1U << 1;
inline constexpr uint32_t kIerFovie0 = 1U << 3;
// ESR
inline constexpr uint32_t kEsrEwgf = 1U << 0;
inline constexpr uint32_t kEsrEpvf = 1U << 1;
inline constexpr uint32_t kEsrBoff = 1U << 2;
inline constexpr uint32_t kEsrLecShift = 4;
inline constexpr uint32_t kEsrLecMask = 7U << kEsrLecShift;
inline constexpr uint32_t kEsrTecShift = 16;
inline constexpr uint32_t kEsrRecShift = 24;
// TIR / RIR
inline constexpr uint32_t kIrTxrq = 1U << 0;
inline constexpr uint32_t kIrRtr = 1U << 1;
inline constexpr uint32_t kIrIde = 1U << 2;
inline constexpr uint32_t kIrStidShift = 21;
// FMR
inline constexpr uint32_t kFmrFinit = 1U << 0;

// Filter banks owned by CAN1 with the reset CAN2SB = 14 (banks 14..27 belong to CAN2).
inline constexpr int kFilterBanks = 14;
inline constexpr int kTxMailboxes = 3;
inline constexpr int kFifoDepth = 3;  // hardware FIFO0 holds three frames
// Bounded busy waits for INAK: each poll is one APB1 read (~50 ns at 42 MHz with the loop), so
// 100000 polls are ~5 ms, far longer than the 11 recessive bits (22 us) the handshake needs.
inline constexpr uint32_t kInitWaitPolls = 100000U;
}  // namespace bxcan

// ---- bit timing --------------------------------------------------------------------------------
// One bit = SYNC_SEG (1 tq) + BS1 + BS2, tq = prescaler / f_APB1. The register holds each field
// minus one: BTR = (SJW-1) << 24 | (BS2-1) << 20 | (BS1-1) << 16 | (BRP-1).
struct BxcanTiming {
  uint32_t apb1_hz;
  uint16_t prescaler;  // 1..1024
  uint8_t bs1;         // 1..16 tq
  uint8_t bs2;         // 1..8 tq
  uint8_t sjw;         // 1..4 tq
};

constexpr uint32_t bxcan_tq_per_bit(const BxcanTiming& t) {
  return 1U + t.bs1 + t.bs2;
}
constexpr uint32_t bxcan_bitrate(const BxcanTiming& t) {
  return t.apb1_hz / (static_cast<uint32_t>(t.prescaler) * bxcan_tq_per_bit(t));
}
// Sample point in per mille of the bit (end of BS1).
constexpr uint32_t bxcan_sample_point_permille(const BxcanTiming& t) {
  return (1000U * (1U + t.bs1) + bxcan_tq_per_bit(t) / 2U) / bxcan_tq_per_bit(t);
}
constexpr bool bxcan_timing_valid(const BxcanTiming& t) {
  return t.prescaler >= 1 && t.prescaler <= 1024 && t.bs1 >= 1 && t.bs1 <= 16 && t.bs2 >= 1 && t.bs2 <= 8 &&
         t.sjw >= 1 && t.sjw <= 4 && t.sjw <= t.bs2;
}
constexpr uint32_t bxcan_btr(const BxcanTiming& t) {
  return (static_cast<uint32_t>(t.sjw - 1U) << 24) | (static_cast<uint32_t>(t.bs2 - 1U) << 20) |
         (static_cast<uint32_t>(t.bs1 - 1U) << 16) | static_cast<uint32_t>(t.prescaler - 1U);
}

// 500 kbit/s at APB1 = 42 MHz (STM32F407 at 168 MHz, APB1 = HCLK/4):
// tq = 6 / 42 MHz = 142.857 ns; 1 + 11 + 2 = 14 tq = 2.000 us = 500 kbit/s exactly;
// sample point (1 + 11) / 14 = 85.7 % (CiA 301 recommends 87.5 %, SAE J2284 allows 85..90 %);
// SJW = 1 tq (the oscillators are crystals).
inline constexpr BxcanTiming kBxcan500kAt42MHz = {42000000U, 6, 11, 2, 1};
static_assert(bxcan_timing_valid(kBxcan500kAt42MHz), "bit timing fields in range");
static_assert(bxcan_tq_per_bit(kBxcan500kAt42MHz) == 14, "14 tq per bit");
static_assert(bxcan_bitrate(kBxcan500kAt42MHz) == 500000U, "500 kbit/s exactly");
static_assert(42000000U % (6U * 14U) == 0U, "no bit-rate error");
static_assert(bxcan_sample_point_permille(kBxcan500kAt42MHz) == 857, "sample point 85.7 %");
static_assert(bxcan_btr(kBxcan500kAt42MHz) == 0x001A0005U, "BTR: SJW-1=0 TS2=1 TS1=10 BRP=5");

// Host tests only: called after every register write the hardware reacts to (INRQ, RFOM0, TXRQ)
// and in every wait poll, so a fake register block can play the peripheral. nullptr on target.
using BxcanHardwareModel = void (*)(void* context);
// Receive time stamp source (microseconds); nullptr: time stamps are 0 (unknown).
using BxcanClock = uint64_t (*)(void* context);

class BxcanPort final : public CanPort {
 public:
  static constexpr int kRxRingDepth = 32;  // frames; a power of two (index masking)
  static_assert((kRxRingDepth & (kRxRingDepth - 1)) == 0, "ring depth must be a power of two");

  explicit BxcanPort(BxcanRegs* regs, BxcanHardwareModel model = nullptr, void* model_context = nullptr);

  // INRQ handshake, MCR options (ABOM auto bus-off recovery, TXFP chronological TX order, RFLM
  // FIFO locked so an overrun drops the newest frame), BTR, accept-all filter, FIFO0 interrupts,
  // leave init. kIoError when INAK does not follow INRQ within the bounded wait; kInvalid for
  // an out-of-range timing.
  CanStatus init(const BxcanTiming& timing = kBxcan500kAt42MHz);

  void set_clock(BxcanClock clock, void* context);

  // Call from CAN1_RX0_IRQHandler: drains FIFO0 into the ring, counts overruns.
  void on_rx_fifo0_irq();

  CanStatus send(const CanFrame& frame) override;
  CanStatus receive(CanFrame* frame) override;
  // 32-bit mask mode, one bank per filter, standard data frames only (IDE and RTR are in the mask
  // and must be 0); no filters: one bank accepting every standard data frame. At most 14 (the
  // banks CAN1 owns with CAN2SB = 14).
  CanStatus set_filters(const CanFilter* filters, int count) override;
  BusState bus_state() const override;
  CanCounters counters() const override;

  uint8_t tx_error_counter() const;  // ESR.TEC
  uint8_t rx_error_counter() const;  // ESR.REC

 private:
  void model() const;
  bool wait_inak(bool set) const;
  void harvest_errors();

  BxcanRegs* regs_;
  BxcanHardwareModel model_;
  void* model_context_;
  BxcanClock clock_ = nullptr;
  void* clock_context_ = nullptr;

  // Single producer (the IRQ) / single consumer (receive): head_ written by the IRQ only, tail_
  // by receive only.
  CanFrame ring_[kRxRingDepth] = {};
  std::atomic<uint32_t> head_{0};
  std::atomic<uint32_t> tail_{0};
  std::atomic<uint32_t> rx_frames_{0};
  std::atomic<uint32_t> rx_overflows_{0};
  std::atomic<uint32_t> rx_filtered_{0};
  uint32_t tx_frames_ = 0;
  uint32_t tx_dropped_ = 0;
  uint32_t bus_errors_ = 0;
};

}  // namespace hlad::hal
