// The bxCAN driver against a fake register block in RAM. FakeBxcan plays the peripheral the way
// RM0090 describes it (INAK follows INRQ, TXRQ empties the mailbox, RFOM0 pops the FIFO, a fourth
// frame into a full FIFO sets FOVR0); the expected register values are worked out by hand from
// RM0090's bit tables, not taken from the driver.
#include "tests/cmocka_cxx.hpp"

#include <cstring>

#include "hal/bxcan/bxcan.hpp"

using namespace hlad::hal;

namespace {

constexpr uint32_t kMarker = 1U << 31;  // RF0R bit 31 is reserved: marks "model wrote last"

struct HwFrame {
  uint32_t rir, rdtr, rdlr, rdhr;
};

struct FakeBxcan {
  BxcanRegs regs;
  bool respond = true;
  long model_calls = 0;
  int init_entries = 0;      // INAK rising edges
  uint32_t btr_in_init = 0;  // BTR when the driver left init mode
  uint32_t mcr_in_init = 0;
  int releases = 0;  // RFOM0 writes seen
  HwFrame fifo[3] = {};
  int fmp = 0;
  bool fovr = false;
  uint64_t now_us = 0;

  FakeBxcan() {
    std::memset(static_cast<void*>(&regs), 0, sizeof regs);
    regs.MCR = 0x00010002U;  // reset values (RM0090 32.9.2)
    regs.MSR = 0x00000C02U;  // SLAK set
    regs.TSR = 0x1C000000U;  // three empty mailboxes
    regs.FMR = 0x2A1C0E01U;  // FINIT, CAN2SB = 14
    regs.FS1R = 0;
    sync_rf0r();
  }

  void sync_rf0r() {
    regs.RF0R = static_cast<uint32_t>(fmp) | (fmp == 3 ? bxcan::kRfFull : 0U) | (fovr ? bxcan::kRfFovr : 0U) |
                kMarker;
    regs.rx[0].RIR = fifo[0].rir;
    regs.rx[0].RDTR = fifo[0].rdtr;
    regs.rx[0].RDLR = fifo[0].rdlr;
    regs.rx[0].RDHR = fifo[0].rdhr;
  }

  // A frame from the bus passed the filters into FIFO0.
  void arrive(uint32_t std_id, uint8_t dlc, uint32_t lo, uint32_t hi) {
    if (fmp == 3) {
      fovr = true;  // RFLM = 1: the new frame is discarded
    } else {
      fifo[fmp++] = HwFrame{std_id << 21, dlc, lo, hi};
    }
    sync_rf0r();
  }

  void step() {
    ++model_calls;
    if (respond) {
      const bool inrq = (regs.MCR & bxcan::kMcrInrq) != 0U;
      const bool inak = (regs.MSR & bxcan::kMsrInak) != 0U;
      if (inrq && !inak && (regs.MCR & bxcan::kMcrSleep) == 0U) {
        regs.MSR = (regs.MSR | bxcan::kMsrInak) & ~bxcan::kMsrSlak;
        ++init_entries;
      } else if (!inrq && inak) {
        btr_in_init = regs.BTR;
        mcr_in_init = regs.MCR;
        regs.MSR = regs.MSR & ~bxcan::kMsrInak;
      }
    }
    for (int m = 0; m < 3; ++m) {  // TXRQ: the mailbox is no longer empty
      if ((regs.tx[m].TIR & bxcan::kIrTxrq) != 0U) regs.TSR = regs.TSR & ~(bxcan::kTsrTme0 << m);
    }
    const uint32_t rf = regs.RF0R;
    if ((rf & kMarker) == 0U) {  // the driver wrote RF0R
      if ((rf & bxcan::kRfFovr) != 0U) fovr = false;
      if ((rf & bxcan::kRfRfom) != 0U && fmp > 0) {
        ++releases;
        fifo[0] = fifo[1];
        fifo[1] = fifo[2];
        fifo[2] = HwFrame{};
        --fmp;
      }
      sync_rf0r();
    }
  }

  static void model(void* self) { static_cast<FakeBxcan*>(self)->step(); }
  static uint64_t clock(void* self) { return static_cast<FakeBxcan*>(self)->now_us; }
};

#define ASSERT_STATUS(expr, st) assert_int_equal(static_cast<int>(expr), static_cast<int>(CanStatus::st))

void test_bxcan_init_handshakes_and_programs_500k_bit_timing(void**) {
  static FakeBxcan hw;
  static BxcanPort port(&hw.regs, &FakeBxcan::model, &hw);
  ASSERT_STATUS(port.init(), kOk);
  // 500 kbit/s at 42 MHz: BRP-1 = 5, TS1-1 = 10 (bits 19:16), TS2-1 = 1 (22:20), SJW-1 = 0.
  const uint32_t expected_btr = 5U | (10U << 16) | (1U << 20) | (0U << 24);
  assert_int_equal(expected_btr, 0x001A0005U);
  assert_int_equal(hw.regs.BTR, expected_btr);
  assert_int_equal(hw.btr_in_init, expected_btr);  // written while INAK = 1
  assert_int_equal(hw.init_entries, 1);
  // MCR when init was left: TXFP (bit 2) | RFLM (bit 3) | ABOM (bit 6) | DBF (bit 16, kept);
  // SLEEP (bit 1, set at reset) cleared, INRQ (bit 0) just cleared.
  assert_int_equal(hw.mcr_in_init, 0x0001004CU);
  assert_int_equal(hw.regs.MCR, 0x0001004CU);  // left init mode
  assert_int_equal(hw.regs.MSR & bxcan::kMsrInak, 0U);
  assert_int_equal(hw.regs.IER, (1U << 1) | (1U << 3));  // FMPIE0 | FOVIE0
  // Default filter: bank 0, 32-bit mask, id 0, mask only IDE|RTR: every standard data frame.
  assert_int_equal(hw.regs.FA1R, 1U);
  assert_int_equal(hw.regs.bank[0].FR1, 0U);
  assert_int_equal(hw.regs.bank[0].FR2, 0x6U);
  assert_int_equal(hw.regs.FMR, 0x2A1C0E00U);  // FINIT cleared, CAN2SB = 14 kept
  printf("bxcan: BTR = 0x%08X (14 tq, %u bit/s, sample point %u permille)\n",
         static_cast<unsigned>(hw.regs.BTR), static_cast<unsigned>(bxcan_bitrate(kBxcan500kAt42MHz)),
         static_cast<unsigned>(bxcan_sample_point_permille(kBxcan500kAt42MHz)));
}

void test_bxcan_init_times_out_when_inak_never_comes(void**) {
  static FakeBxcan hw;
  hw.respond = false;
  static BxcanPort port(&hw.regs, &FakeBxcan::model, &hw);
  ASSERT_STATUS(port.init(), kIoError);
  assert_int_equal(hw.model_calls, static_cast<long>(bxcan::kInitWaitPolls));
  BxcanTiming bad = kBxcan500kAt42MHz;
  bad.bs2 = 9;
  ASSERT_STATUS(port.init(bad), kInvalid);
}

void test_bxcan_filters_programmed_in_32bit_mask_mode_for_standard_ids(void**) {
  static FakeBxcan hw;
  static BxcanPort port(&hw.regs, &FakeBxcan::model, &hw);
  ASSERT_STATUS(port.init(), kOk);
  hw.regs.FA1R = hw.regs.FA1R | (1U << 20);  // a CAN2 bank: must stay untouched
  hw.regs.FM1R = 1U << 21;
  const CanFilter f[] = {{0x123, 0x7FF}, {0x200, 0x700}, {0x7FF, 0x000}};
  ASSERT_STATUS(port.set_filters(f, 3), kOk);
  assert_int_equal(hw.regs.bank[0].FR1, 0x24600000U);  // 0x123 << 21
  assert_int_equal(hw.regs.bank[0].FR2, 0xFFE00006U);  // 0x7FF << 21 | IDE | RTR
  assert_int_equal(hw.regs.bank[1].FR1, 0x40000000U);  // 0x200 << 21
  assert_int_equal(hw.regs.bank[1].FR2, 0xE0000006U);  // 0x700 << 21 | IDE | RTR
  assert_int_equal(hw.regs.bank[2].FR1, 0xFFE00000U);
  assert_int_equal(hw.regs.bank[2].FR2, 0x00000006U);
  assert_int_equal(hw.regs.FA1R, 0x7U | (1U << 20));
  assert_int_equal(hw.regs.FM1R, 1U << 21);           // banks 0..13 in mask mode
  assert_int_equal(hw.regs.FS1R & 0x3FFFU, 0x3FFFU);  // 32-bit scale
  assert_int_equal(hw.regs.FFA1R & 0x3FFFU, 0U);      // FIFO0
  assert_int_equal(hw.regs.FMR & bxcan::kFmrFinit, 0U);
  CanFilter many[15] = {};
  ASSERT_STATUS(port.set_filters(many, 15), kInvalid);  // CAN1 owns 14 banks
  ASSERT_STATUS(port.set_filters(many, 14), kOk);
  const CanFilter ext[] = {{0x800, 0x7FF}};
  ASSERT_STATUS(port.set_filters(ext, 1), kInvalid);
}

void test_bxcan_send_picks_the_lowest_free_mailbox_and_reports_full(void**) {
  static FakeBxcan hw;
  static BxcanPort port(&hw.regs, &FakeBxcan::model, &hw);
  ASSERT_STATUS(port.init(), kOk);
  CanFrame f;
  f.id = 0x123;
  f.dlc = 8;
  const uint8_t bytes[8] = {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88};
  std::memcpy(f.data, bytes, 8);
  ASSERT_STATUS(port.send(f), kOk);
  assert_int_equal(hw.regs.tx[0].TIR, 0x24600001U);  // STID 0x123 << 21 | TXRQ
  assert_int_equal(hw.regs.tx[0].TDTR, 8U);
  assert_int_equal(hw.regs.tx[0].TDLR, 0x44332211U);
  assert_int_equal(hw.regs.tx[0].TDHR, 0x88776655U);
  f.id = 0x001;
  f.dlc = 2;
  ASSERT_STATUS(port.send(f), kOk);
  assert_int_equal(hw.regs.tx[1].TIR, 0x00200001U);
  assert_int_equal(hw.regs.tx[1].TDTR, 2U);
  ASSERT_STATUS(port.send(f), kOk);
  assert_int_equal(hw.regs.tx[2].TIR, 0x00200001U);
  ASSERT_STATUS(port.send(f), kFull);  // TME0..2 all clear
  assert_int_equal(port.counters().tx_dropped, 1);
  assert_int_equal(port.counters().tx_frames, 3);
  // The hardware completes mailbox 1: the next frame goes there.
  hw.regs.tx[1].TIR = 0;
  hw.regs.TSR = hw.regs.TSR | (bxcan::kTsrTme0 << 1);
  f.id = 0x7FF;
  ASSERT_STATUS(port.send(f), kOk);
  assert_int_equal(hw.regs.tx[1].TIR, 0xFFE00001U);
  f.dlc = 9;
  ASSERT_STATUS(port.send(f), kInvalid);
}

void test_bxcan_rx_irq_drains_fifo0_and_releases_each_mailbox(void**) {
  static FakeBxcan hw;
  static BxcanPort port(&hw.regs, &FakeBxcan::model, &hw);
  ASSERT_STATUS(port.init(), kOk);
  port.set_clock(&FakeBxcan::clock, &hw);
  hw.now_us = 1234;
  hw.arrive(0x100, 8, 0x04030201U, 0x08070605U);
  hw.arrive(0x101, 3, 0x00CCBBAAU, 0);
  hw.arrive(0x7FF, 0, 0, 0);
  assert_int_equal(hw.regs.RF0R & 0x3U, 3U);
  port.on_rx_fifo0_irq();
  assert_int_equal(hw.releases, 3);
  assert_int_equal(hw.regs.RF0R & 0x3U, 0U);
  CanFrame f;
  ASSERT_STATUS(port.receive(&f), kOk);
  assert_int_equal(f.id, 0x100);
  assert_int_equal(f.dlc, 8);
  const uint8_t d0[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  assert_memory_equal(f.data, d0, 8);
  assert_int_equal(f.timestamp_us, 1234);
  ASSERT_STATUS(port.receive(&f), kOk);
  assert_int_equal(f.id, 0x101);
  assert_int_equal(f.dlc, 3);
  assert_int_equal(f.data[0], 0xAA);
  assert_int_equal(f.data[2], 0xCC);
  ASSERT_STATUS(port.receive(&f), kOk);
  assert_int_equal(f.id, 0x7FF);
  assert_int_equal(f.dlc, 0);
  ASSERT_STATUS(port.receive(&f), kEmpty);
  assert_int_equal(port.counters().rx_frames, 3);
  // A fourth frame while the FIFO is full is lost in hardware (FOVR0): counted and cleared.
  for (uint32_t i = 0; i < 4; ++i) hw.arrive(0x200 + i, 1, i, 0);
  assert_true((hw.regs.RF0R & bxcan::kRfFovr) != 0U);
  port.on_rx_fifo0_irq();
  assert_false(hw.fovr);
  assert_int_equal(port.counters().rx_overflows, 1);
  for (uint32_t i = 0; i < 3; ++i) {
    ASSERT_STATUS(port.receive(&f), kOk);
    assert_int_equal(f.id, 0x200 + i);
  }
  ASSERT_STATUS(port.receive(&f), kEmpty);
  // An IRQ with an empty FIFO touches nothing.
  const int releases = hw.releases;
  port.on_rx_fifo0_irq();
  assert_int_equal(hw.releases, releases);
}

void test_bxcan_ring_overflow_drops_newest_and_counts(void**) {
  static FakeBxcan hw;
  static BxcanPort port(&hw.regs, &FakeBxcan::model, &hw);
  ASSERT_STATUS(port.init(), kOk);
  const uint32_t n = static_cast<uint32_t>(BxcanPort::kRxRingDepth) + 4U;  // 36 frames
  for (uint32_t i = 0; i < n; i += 3) {
    for (uint32_t k = i; k < i + 3 && k < n; ++k) hw.arrive(k, 1, k, 0);
    port.on_rx_fifo0_irq();
  }
  assert_int_equal(port.counters().rx_frames, BxcanPort::kRxRingDepth);
  assert_int_equal(port.counters().rx_overflows, 4);
  assert_int_equal(hw.releases, static_cast<int>(n));  // the FIFO is drained even when the ring is full
  CanFrame f;
  for (uint32_t i = 0; i < static_cast<uint32_t>(BxcanPort::kRxRingDepth); ++i) {
    ASSERT_STATUS(port.receive(&f), kOk);
    assert_int_equal(f.id, i);
  }
  ASSERT_STATUS(port.receive(&f), kEmpty);
  printf("bxcan: %u frames into a %d-deep ring without receive -> %u overflows counted\n",
         static_cast<unsigned>(n), BxcanPort::kRxRingDepth,
         static_cast<unsigned>(port.counters().rx_overflows));
}

void test_bxcan_bus_state_and_error_counters_follow_esr(void**) {
  static FakeBxcan hw;
  static BxcanPort port(&hw.regs, &FakeBxcan::model, &hw);
  ASSERT_STATUS(port.init(), kOk);
  assert_int_equal(static_cast<int>(port.bus_state()), static_cast<int>(BusState::kErrorActive));
  hw.regs.ESR = bxcan::kEsrEwgf | bxcan::kEsrEpvf | (130U << 16) | (5U << 24);
  assert_int_equal(static_cast<int>(port.bus_state()), static_cast<int>(BusState::kErrorPassive));
  assert_int_equal(port.tx_error_counter(), 130);
  assert_int_equal(port.rx_error_counter(), 5);
  // Bus-off (TEC > 255): send refuses, counted as dropped.
  hw.regs.ESR = bxcan::kEsrBoff | bxcan::kEsrEpvf | bxcan::kEsrEwgf | (248U << 16);
  assert_int_equal(static_cast<int>(port.bus_state()), static_cast<int>(BusState::kBusOff));
  CanFrame f;
  f.id = 0x10;
  ASSERT_STATUS(port.send(f), kBusOff);
  assert_int_equal(port.counters().tx_dropped, 1);
  // Recovery (ABOM) clears BOFF: sending works again.
  hw.regs.ESR = 0;
  assert_int_equal(static_cast<int>(port.bus_state()), static_cast<int>(BusState::kErrorActive));
  ASSERT_STATUS(port.send(f), kOk);
  // A last-error code (3 = acknowledgment error) is counted once, then LEC is set to 7.
  hw.regs.ESR = 3U << 4;
  ASSERT_STATUS(port.receive(&f), kEmpty);
  assert_int_equal(port.counters().bus_errors, 1);
  assert_int_equal((hw.regs.ESR >> 4) & 7U, 7U);
  ASSERT_STATUS(port.receive(&f), kEmpty);
  assert_int_equal(port.counters().bus_errors, 1);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_bxcan_init_handshakes_and_programs_500k_bit_timing),
      cmocka_unit_test(test_bxcan_init_times_out_when_inak_never_comes),
      cmocka_unit_test(test_bxcan_filters_programmed_in_32bit_mask_mode_for_standard_ids),
      cmocka_unit_test(test_bxcan_send_picks_the_lowest_free_mailbox_and_reports_full),
      cmocka_unit_test(test_bxcan_rx_irq_drains_fifo0_and_releases_each_mailbox),
      cmocka_unit_test(test_bxcan_ring_overflow_drops_newest_and_counts),
      cmocka_unit_test(test_bxcan_bus_state_and_error_counters_follow_esr),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
