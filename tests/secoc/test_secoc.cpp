// The SecOC frame layer of firmware/secoc: the layout of FRESHNESS and MAC (checked against the
// DBC's signals and by hand), the MAC input, and the receiver's rules: each freshness value once
// and increasing, the window, forged frames with the right freshness, replays, the sync frame's
// resynchronisation after a long gap and after a restart, the MAC budget; the key slot.
#include "tests/cmocka_cxx.hpp"

#include <cstring>
#include <vector>

#include "firmware/secoc/secoc.hpp"
#include "firmware/secoc/test_key.hpp"
#include "hlad/can_codec.hpp"

using namespace hlad;
using namespace hlad::secoc;

namespace {

constexpr uint32_t kSteer = can::EcuSteeringCmd::kId;
constexpr uint32_t kAccel = can::EcuAccelCmd::kId;

Cmac test_cmac() {
  Cmac c;
  c.configure(testing::kTestKey);
  return c;
}

const can::SignalInfo& signal(uint32_t id, const char* name) {
  for (const auto& s : can::kSignals) {
    if (s.message_id == id && std::strcmp(s.name, name) == 0) return s;
  }
  fail_msg("no signal %s in 0x%x", name, id);
  return can::kSignals[0];
}

void test_the_layout_is_the_dbcs(void**) {
  for (uint32_t id : {can::EcuSteeringCmd::kId, can::EcuAccelCmd::kId, can::VehSteerStatus::kId,
                      can::VehPowertrainStatus::kId}) {
    assert_int_equal(signal(id, "FRESHNESS").start_bit, 20);
    assert_int_equal(signal(id, "FRESHNESS").length, kTruncatedFreshnessBits);
    assert_int_equal(signal(id, "MAC").start_bit, 28);
    assert_int_equal(signal(id, "MAC").length, kMacBits);
  }
  // write_secured_fields agrees with the codec's unpack, and leaves every other bit alone.
  can::EcuSteeringCmd m{};
  m.steer_angle_req = Q16::from_double(-0.1234);
  m.steer_req_active = true;
  m.counter = 9;
  uint8_t d[8];
  can::pack(m, d);
  uint8_t before[8];
  std::memcpy(before, d, 8);
  write_secured_fields(d, 0xA7, 0xC3B2A1);
  can::EcuSteeringCmd back{};
  assert_true(can::unpack(d, 8, &back) != can::DecodeStatus::kBadLength);
  assert_int_equal(back.freshness, 0xA7);
  assert_int_equal(back.mac, 0xC3B2A1);
  assert_int_equal(back.counter, 9);
  assert_true(back.steer_req_active);
  HLAD_ASSERT_NEAR(back.steer_angle_req.to_double(), -0.1234, 1e-4);
  assert_int_equal(truncated_freshness(d), 0xA7);
  assert_int_equal(mac_field(d), 0xC3B2A1);
  // By hand: bits 20..27 = 0xA7 -> byte 2 high nibble 7, byte 3 low nibble A; MAC 0xC3B2A1 at 28.
  assert_int_equal(d[2] & 0xF0, 0x70);
  assert_int_equal(d[3], 0x1A);  // MAC bits 0..3 (1) above FRESHNESS bits 4..7 (A)
  assert_int_equal(d[4], 0x2A);
  assert_int_equal(d[5], 0x3B);
  assert_int_equal(d[6] & 0x0F, 0x0C);
  assert_int_equal(d[0], before[0]);
  assert_int_equal(d[1], before[1]);
  assert_int_equal(d[2] & 0x0F, before[2] & 0x0F);
  assert_int_equal(d[6] & 0xF0, before[6] & 0xF0);
}

void test_the_mac_input_is_data_id_pdu_and_full_freshness(void**) {
  uint8_t d[8] = {0x11, 0x22, 0xF3, 0xFF, 0xFF, 0xFF, 0x5F, 0x99};  // FV and MAC bits set: ignored
  uint8_t in[kMacInputBytes];
  mac_input(0x0130, d, 0x0000A1B2C3D4E5F6ULL & kFreshnessMask, in);
  const uint8_t want[kMacInputBytes] = {0x01, 0x30, 0x11, 0x22, 0x53,  // payload bits 0..19, COUNTER 5
                                        0x00, 0x00, 0xA1, 0xB2, 0xC3, 0xD4, 0xE5, 0xF6};
  assert_memory_equal(in, want, kMacInputBytes);
  // The MAC is the first 24 bits of the CMAC of exactly these bytes.
  const Cmac c = test_cmac();
  Block t;
  c.tag(in, kMacInputBytes, &t);
  uint32_t m0 = 0, m1 = 0;
  mac2(c, in, in, &m0, &m1);
  assert_int_equal(m0, (t.b[0] << 16) | (t.b[1] << 8) | t.b[2]);
  assert_int_equal(m1, m0);
}

// A sender of the two command channels and a receiver of them, both with the test key.
struct Link {
  Cmac cmac = test_cmac();
  Transmitter tx;
  Receiver rx;
  uint8_t counter = 0;
  explicit Link(uint64_t first = 0) {
    tx.configure(TxParams{&cmac, first, 10});
    RxParams p{};
    p.cmac = &cmac;
    p.channels[0] = Channel{kSteer, can::EcuSteeringCmd::kDataId};
    p.channels[1] = Channel{kAccel, can::EcuAccelCmd::kDataId};
    p.channel_count = 2;
    p.window = 128;
    p.known_freshness = 0;
    rx.configure(p);
  }
  // This cycle's two frames (steering angle a), then the cycle ends.
  void cycle(hal::CanFrame* s, hal::CanFrame* a, double angle = 0.1) {
    can::EcuSteeringCmd m{};
    m.steer_angle_req = Q16::from_double(angle);
    m.steer_req_active = true;
    m.counter = counter;
    can::EcuAccelCmd x{};
    x.accel_req = Q16::from_double(1.0);
    x.counter = counter;
    counter = static_cast<uint8_t>((counter + 1) & 15);
    s->id = kSteer;
    s->dlc = 8;
    a->id = kAccel;
    a->dlc = 8;
    can::pack(m, s->data);
    can::pack(x, a->data);
    tx.protect2(s, can::EcuSteeringCmd::kDataId, a, can::EcuAccelCmd::kDataId);
    tx.end_cycle();
  }
  std::vector<Verdict> verify(const std::vector<hal::CanFrame>& frames, int budget = 8) {
    std::vector<const hal::CanFrame*> p;
    for (const auto& f : frames) p.push_back(&f);
    std::vector<Verdict> v(frames.size());
    rx.verify(p.data(), static_cast<int>(p.size()), v.data(), budget);
    return v;
  }
  Verdict one(const hal::CanFrame& f) { return verify({f})[0]; }
};

void test_a_value_far_from_the_known_one_needs_a_sync_then_every_value_is_taken_once(void**) {
  Link l(1000);
  hal::CanFrame s, a;
  l.cycle(&s, &a);
  assert_true(l.one(s) == Verdict::kMacMismatch);  // the receiver knows 0: 1000 is not near it
  l.rx.on_sync(l.tx.freshness());
  l.cycle(&s, &a);
  assert_true(l.one(s) == Verdict::kAuthentic);
  assert_true(l.one(a) == Verdict::kAuthentic);
  assert_int_equal(l.rx.last_accepted(0), 1001);
  assert_true(l.one(s) == Verdict::kStale);  // the same frame again: a replay
  for (int k = 0; k < 300; ++k) {            // across several wraps of the 8-bit value
    l.cycle(&s, &a);
    assert_true(l.one(s) == Verdict::kAuthentic);
  }
  assert_int_equal(l.rx.last_accepted(0), 1301);
  assert_int_equal(l.rx.stats().authentic, 302);
}

void test_forged_frames_with_the_right_freshness_and_crc_fail(void**) {
  Link l;
  hal::CanFrame s, a;
  l.rx.on_sync(0);
  l.cycle(&s, &a);
  assert_true(l.one(s) == Verdict::kAuthentic);
  int mismatch = 0;
  for (uint32_t guess = 0; guess < 2000; ++guess) {  // the next value, any payload, guessed MACs
    l.cycle(&s, &a);
    hal::CanFrame forged = s;
    forged.data[0] ^= 0x40;  // another angle
    write_secured_fields(forged.data, truncated_freshness(s.data), guess * 8191U);
    can::e2e_seal(forged.id, forged.data, forged.dlc);
    const std::vector<Verdict> v = l.verify({forged, s});  // the forger first, then the ECU
    mismatch += v[0] == Verdict::kMacMismatch;
    assert_true(v[1] == Verdict::kAuthentic);  // the authentic frame still gets through
  }
  assert_int_equal(mismatch, 2000);
  assert_int_equal(l.rx.stats().mac_mismatch, 2000);
}

void test_replays_of_recorded_frames_never_pass(void**) {
  Link l;
  l.rx.on_sync(0);
  std::vector<hal::CanFrame> recorded;
  hal::CanFrame s, a;
  for (int k = 0; k < 600; ++k) {
    l.cycle(&s, &a);
    recorded.push_back(s);
    assert_true(l.one(s) == Verdict::kAuthentic);
  }
  int passed = 0, cheap = 0;
  for (const hal::CanFrame& r : recorded) {  // every recorded frame, 1..600 frames old
    const Verdict v = l.one(r);
    passed += v == Verdict::kAuthentic;
    cheap += v == Verdict::kStale;  // rejected by the window alone
  }
  assert_int_equal(passed, 0);
  printf("replay: %zu recorded frames, none accepted, %d rejected by the window without a MAC\n",
         recorded.size(), cheap);
  // The worst replay: 256 frames old, so COUNTER and the truncated freshness both line up.
  l.cycle(&s, &a);
  const hal::CanFrame old = recorded[recorded.size() - 256];
  assert_int_equal(truncated_freshness(old.data), truncated_freshness(s.data));
  assert_true(l.one(old) == Verdict::kMacMismatch);  // the MAC covers the full 48-bit value
  assert_true(l.one(s) == Verdict::kAuthentic);
}

void test_the_window_bridges_128_lost_frames_then_the_sync_resynchronises(void**) {
  Link l;
  l.rx.on_sync(0);
  hal::CanFrame s, a;
  l.cycle(&s, &a);
  assert_true(l.one(s) == Verdict::kAuthentic);
  for (int k = 0; k < 127; ++k) l.cycle(&s, &a);  // 127 lost
  l.cycle(&s, &a);                                // 128 ahead: inside the window
  assert_true(l.one(s) == Verdict::kAuthentic);
  for (int k = 0; k < 128; ++k) l.cycle(&s, &a);  // 128 lost
  l.cycle(&s, &a);                                // 129 ahead: outside (its 8 bits look 127 behind)
  assert_true(l.one(s) == Verdict::kStale);
  l.rx.on_sync(l.tx.freshness());  // the sender's next sync frame
  l.cycle(&s, &a);
  assert_true(l.one(s) == Verdict::kAuthentic);
  assert_int_equal(l.rx.stats().resynced, 1);
}

void test_a_restarted_sender_with_a_new_epoch_is_taken_after_its_sync(void**) {
  Link l;
  l.rx.on_sync(0);
  hal::CanFrame s, a;
  for (int k = 0; k < 50; ++k) {
    l.cycle(&s, &a);
    assert_true(l.one(s) == Verdict::kAuthentic);
  }
  // A restart: the sender begins at the next epoch; its first frames do not verify.
  l.tx.configure(TxParams{&l.cmac, uint64_t{1} << 32, 10});
  l.cycle(&s, &a);
  assert_false(l.one(s) == Verdict::kAuthentic);
  l.rx.on_sync(l.tx.freshness());
  l.cycle(&s, &a);
  assert_true(l.one(s) == Verdict::kAuthentic);
  assert_int_equal(l.rx.last_accepted(0), (uint64_t{1} << 32) + 1);
  // A restart without a new epoch (values already used) is never taken, sync or not.
  l.tx.configure(TxParams{&l.cmac, uint64_t{1} << 32, 10});
  l.rx.on_sync(l.tx.freshness());
  l.cycle(&s, &a);
  assert_false(l.one(s) == Verdict::kAuthentic);
}

void test_a_forged_sync_does_not_stop_authentic_frames(void**) {
  Link l;
  l.rx.on_sync(0);
  hal::CanFrame s, a;
  l.cycle(&s, &a);
  assert_true(l.one(s) == Verdict::kAuthentic);
  for (int k = 0; k < 20; ++k) {
    l.rx.on_sync(0x123456789ULL + static_cast<uint64_t>(k) * 977U);  // an attacker's proposals
    l.cycle(&s, &a);
    assert_true(l.one(s) == Verdict::kAuthentic);
  }
}

void test_the_budget_bounds_the_macs_of_a_batch(void**) {
  Link l;
  l.rx.on_sync(0);
  hal::CanFrame s, a;
  l.cycle(&s, &a);
  std::vector<hal::CanFrame> batch;
  for (int k = 0; k < 6; ++k) {  // six forged frames with the right freshness before the real ones
    hal::CanFrame f = s;
    write_secured_fields(f.data, truncated_freshness(s.data), static_cast<uint32_t>(k));
    batch.push_back(f);
  }
  batch.push_back(s);
  batch.push_back(a);
  const std::vector<Verdict> v = l.verify(batch, 2);  // two AES calls: four frames verified
  for (int k = 0; k < 4; ++k) assert_true(v[k] == Verdict::kMacMismatch);
  for (int k = 4; k < 8; ++k) assert_true(v[k] == Verdict::kOverBudget);
  // Frames of another id or length are not the receiver's.
  hal::CanFrame other = s;
  other.id = 0x300;
  assert_true(l.one(other) == Verdict::kNotSecured);
  other = s;
  other.dlc = 7;
  assert_true(l.one(other) == Verdict::kNotSecured);
}

void test_the_key_slot(void**) {
  assert_true(check_slot(testing::kTestSlot) == SlotCheck::kOk);
  assert_memory_equal(slot_key(testing::kTestSlot).b, testing::kTestKey.b, 16);
  assert_memory_equal(testing::kTestKey.b, "hlad TEST KEY 00", 16);
  KeySlot blank;
  std::memset(&blank, 0xFF, sizeof blank);
  assert_true(check_slot(blank) == SlotCheck::kBlank);
  for (size_t byte = 0; byte < sizeof(KeySlot); ++byte) {  // any flipped bit is found
    KeySlot s = testing::kTestSlot;
    reinterpret_cast<uint8_t*>(&s)[byte] ^= 0x10U;
    assert_false(check_slot(s) == SlotCheck::kOk);
  }
  KeySlot s = testing::kTestSlot;
  s.magic = 0;
  assert_true(check_slot(s) == SlotCheck::kBadMagic);
  s = make_slot(testing::kTestKey, 7);
  s.version = 2;
  s.crc = slot_crc(s);
  assert_true(check_slot(s) == SlotCheck::kBadVersion);
  // CRC-32 check value of the IEEE polynomial, through a slot-sized view: "123456789" -> 0xCBF43926
  // is the standard's; here the slot CRC is recomputed independently, bit by bit.
  const KeySlot t = make_slot(testing::kTestKey, 3);
  const uint8_t* p = reinterpret_cast<const uint8_t*>(&t);
  uint32_t crc = 0xFFFFFFFFU;
  for (int i = 0; i < 28; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k) crc = (crc & 1U) ? (crc >> 1) ^ 0xEDB88320U : crc >> 1;
  }
  assert_int_equal(~crc, t.crc);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_the_layout_is_the_dbcs),
      cmocka_unit_test(test_the_mac_input_is_data_id_pdu_and_full_freshness),
      cmocka_unit_test(test_a_value_far_from_the_known_one_needs_a_sync_then_every_value_is_taken_once),
      cmocka_unit_test(test_forged_frames_with_the_right_freshness_and_crc_fail),
      cmocka_unit_test(test_replays_of_recorded_frames_never_pass),
      cmocka_unit_test(test_the_window_bridges_128_lost_frames_then_the_sync_resynchronises),
      cmocka_unit_test(test_a_restarted_sender_with_a_new_epoch_is_taken_after_its_sync),
      cmocka_unit_test(test_a_forged_sync_does_not_stop_authentic_frames),
      cmocka_unit_test(test_the_budget_bounds_the_macs_of_a_batch),
      cmocka_unit_test(test_the_key_slot),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
