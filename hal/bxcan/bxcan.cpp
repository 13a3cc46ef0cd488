#include "hal/bxcan/bxcan.hpp"

namespace hlad::hal {

using namespace bxcan;

namespace {

constexpr uint32_t kRingMask = static_cast<uint32_t>(BxcanPort::kRxRingDepth) - 1U;
constexpr uint32_t kCan1BankMask = (1U << kFilterBanks) - 1U;
static_assert(kFilterBanks <= 28, "bxCAN has 28 banks");

uint32_t pack_bytes(const uint8_t* b) {
  return static_cast<uint32_t>(b[0]) | (static_cast<uint32_t>(b[1]) << 8) |
         (static_cast<uint32_t>(b[2]) << 16) | (static_cast<uint32_t>(b[3]) << 24);
}

void unpack_bytes(uint32_t w, uint8_t* b) {
  for (int i = 0; i < 4; ++i) b[i] = static_cast<uint8_t>(w >> (8 * i));
}

}  // namespace

BxcanPort::BxcanPort(BxcanRegs* regs, BxcanHardwareModel hw_model, void* model_context)
    : regs_(regs), model_(hw_model), model_context_(model_context) {}

void BxcanPort::model() const {
  if (model_ != nullptr) model_(model_context_);
}

bool BxcanPort::wait_inak(bool set) const {
  for (uint32_t i = 0; i < kInitWaitPolls; ++i) {
    model();
    const uint32_t msr = regs_->MSR;
    if (set ? ((msr & kMsrInak) != 0U && (msr & kMsrSlak) == 0U) : (msr & kMsrInak) == 0U) {
      return true;
    }
  }
  return false;
}

CanStatus BxcanPort::init(const BxcanTiming& timing) {
  if (!bxcan_timing_valid(timing)) return CanStatus::kInvalid;
  // RM0090 32.4.1: request initialisation mode, leave sleep, wait for INAK (and SLAK cleared).
  regs_->MCR = (regs_->MCR & ~kMcrSleep) | kMcrInrq;
  if (!wait_inak(true)) return CanStatus::kIoError;
  // Automatic bus-off recovery, automatic retransmission, TX in request order, FIFO locked on
  // overrun (the newest frame is the one lost, as in the software ring).
  regs_->MCR = (regs_->MCR & kMcrDbf) | kMcrInrq | kMcrAbom | kMcrTxfp | kMcrRflm;
  regs_->BTR = bxcan_btr(timing);  // BTR is writable only in initialisation mode
  const CanStatus filters = set_filters(nullptr, 0);
  if (filters != CanStatus::kOk) return filters;
  regs_->IER = kIerFmpie0 | kIerFovie0;  // both raise CAN1_RX0
  regs_->MCR = regs_->MCR & ~kMcrInrq;   // normal mode once 11 recessive bits are seen
  if (!wait_inak(false)) return CanStatus::kIoError;
  return CanStatus::kOk;
}

void BxcanPort::set_clock(BxcanClock clock, void* context) {
  clock_ = clock;
  clock_context_ = context;
}

CanStatus BxcanPort::set_filters(const CanFilter* filters, int count) {
  if (count < 0 || count > kFilterBanks || count > kCanMaxFilters || (count > 0 && filters == nullptr)) {
    return CanStatus::kInvalid;
  }
  for (int i = 0; i < count; ++i) {
    if ((filters[i].id & ~kCanStdIdMask) != 0U || (filters[i].mask & ~kCanStdIdMask) != 0U) {
      return CanStatus::kInvalid;
    }
  }
  const int banks = count == 0 ? 1 : count;
  regs_->FMR = regs_->FMR | kFmrFinit;  // filter init mode; CAN2SB (bits 8..13) kept
  regs_->FA1R = regs_->FA1R & ~kCan1BankMask;
  regs_->FM1R = regs_->FM1R & ~kCan1BankMask;    // mask mode
  regs_->FS1R = regs_->FS1R | kCan1BankMask;     // 32-bit scale
  regs_->FFA1R = regs_->FFA1R & ~kCan1BankMask;  // all to FIFO0
  uint32_t active = 0;
  for (int i = 0; i < banks; ++i) {
    const uint32_t id = count == 0 ? 0U : filters[i].id;
    const uint32_t mask = count == 0 ? 0U : filters[i].mask;
    // FR1/FR2 use the RIR layout (STID at 31:21); IDE and RTR in the mask, 0 in the id: only
    // standard data frames pass.
    regs_->bank[i].FR1 = id << kIrStidShift;
    regs_->bank[i].FR2 = (mask << kIrStidShift) | kIrIde | kIrRtr;
    active |= 1U << static_cast<uint32_t>(i);
  }
  regs_->FA1R = (regs_->FA1R & ~kCan1BankMask) | active;
  regs_->FMR = regs_->FMR & ~kFmrFinit;
  return CanStatus::kOk;
}

void BxcanPort::harvest_errors() {
  // LEC holds the last error code; software writes 7 ("set by software") to see the next one.
  const uint32_t lec = (regs_->ESR & kEsrLecMask) >> kEsrLecShift;
  if (lec != 0U && lec != 7U) {
    ++bus_errors_;
    regs_->ESR = 7U << kEsrLecShift;
  }
}

CanStatus BxcanPort::send(const CanFrame& frame) {
  if (frame.dlc > kCanMaxDlc || (frame.id & ~kCanStdIdMask) != 0U) return CanStatus::kInvalid;
  harvest_errors();
  if ((regs_->ESR & kEsrBoff) != 0U) {
    ++tx_dropped_;
    return CanStatus::kBusOff;
  }
  const uint32_t tsr = regs_->TSR;
  for (int m = 0; m < kTxMailboxes; ++m) {
    if ((tsr & (kTsrTme0 << static_cast<uint32_t>(m))) == 0U) continue;
    BxcanTxMailbox& mb = regs_->tx[m];
    mb.TDTR = frame.dlc;
    mb.TDLR = pack_bytes(&frame.data[0]);
    mb.TDHR = pack_bytes(&frame.data[4]);
    mb.TIR = (frame.id << kIrStidShift) | kIrTxrq;  // standard data frame; TXRQ last
    model();
    ++tx_frames_;
    return CanStatus::kOk;
  }
  ++tx_dropped_;
  return CanStatus::kFull;
}

void BxcanPort::on_rx_fifo0_irq() {
  if ((regs_->RF0R & kRfFovr) != 0U) {  // a frame arrived while the FIFO was full: lost
    rx_overflows_.fetch_add(1U, std::memory_order_relaxed);
    regs_->RF0R = kRfFovr;  // rc_w1
    model();
  }
  for (int n = 0; n < kFifoDepth; ++n) {
    if ((regs_->RF0R & kRfFmpMask) == 0U) break;
    const BxcanRxMailbox& mb = regs_->rx[0];
    const uint32_t rir = mb.RIR;
    const uint32_t rdtr = mb.RDTR;
    const uint32_t rdlr = mb.RDLR;
    const uint32_t rdhr = mb.RDHR;
    regs_->RF0R = kRfRfom;  // release the output mailbox (FULL0/FOVR0 are rc_w1: 0 is a no-op)
    model();
    if ((rir & (kIrIde | kIrRtr)) != 0U) {  // the filters admit none; be safe anyway
      rx_filtered_.fetch_add(1U, std::memory_order_relaxed);
      continue;
    }
    const uint32_t head = head_.load(std::memory_order_relaxed);
    const uint32_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= static_cast<uint32_t>(kRxRingDepth)) {
      rx_overflows_.fetch_add(1U, std::memory_order_relaxed);
      continue;
    }
    CanFrame& f = ring_[head & kRingMask];
    f.id = rir >> kIrStidShift;
    const uint32_t dlc = rdtr & 0xFU;
    f.dlc = static_cast<uint8_t>(dlc > kCanMaxDlc ? kCanMaxDlc : dlc);  // DLC 9..15 = 8 bytes
    unpack_bytes(rdlr, &f.data[0]);
    unpack_bytes(rdhr, &f.data[4]);
    f.timestamp_us = clock_ != nullptr ? clock_(clock_context_) : 0U;
    head_.store(head + 1U, std::memory_order_release);
    rx_frames_.fetch_add(1U, std::memory_order_relaxed);
  }
}

CanStatus BxcanPort::receive(CanFrame* frame) {
  if (frame == nullptr) return CanStatus::kInvalid;
  harvest_errors();
  const uint32_t tail = tail_.load(std::memory_order_relaxed);
  if (head_.load(std::memory_order_acquire) == tail) return CanStatus::kEmpty;
  *frame = ring_[tail & kRingMask];
  tail_.store(tail + 1U, std::memory_order_release);
  return CanStatus::kOk;
}

BusState BxcanPort::bus_state() const {
  const uint32_t esr = regs_->ESR;
  if ((esr & kEsrBoff) != 0U) return BusState::kBusOff;
  if ((esr & kEsrEpvf) != 0U) return BusState::kErrorPassive;
  return BusState::kErrorActive;
}

CanCounters BxcanPort::counters() const {
  CanCounters c;
  c.tx_frames = tx_frames_;
  c.rx_frames = rx_frames_.load(std::memory_order_relaxed);
  c.tx_dropped = tx_dropped_;
  c.rx_overflows = rx_overflows_.load(std::memory_order_relaxed);
  c.rx_filtered = rx_filtered_.load(std::memory_order_relaxed);
  c.bus_errors = bus_errors_;
  return c;
}

uint8_t BxcanPort::tx_error_counter() const {
  return static_cast<uint8_t>(regs_->ESR >> kEsrTecShift);
}
uint8_t BxcanPort::rx_error_counter() const {
  return static_cast<uint8_t>(regs_->ESR >> kEsrRecShift);
}

}  // namespace hlad::hal
