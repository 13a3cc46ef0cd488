// The generator on tests/can_dbc/layouts.dbc: the layouts hlad.dbc does not use (Motorola signed
// with an offset across bytes, 9-bit Motorola, Intel offset, 7-bit signed, a 4-byte E2E frame),
// checked against frames packed by hand from that DBC text.
#include <cstring>

#include "hlad_test/layouts_codec.hpp"
#include "hlad_test/layouts_codec_ops.hpp"
#include "tests/can_dbc/can_oracle.hpp"
#include "tests/cmocka_cxx.hpp"

namespace {

using namespace hlad::can_layouts;

// TEST_Layouts, by hand:
//  INTEL_U8 0|8@1+ = 0xA5                       -> byte 0 = A5
//  MOTO_S 13|12@0- (0.5,-10): -693 m -> raw (-693 + 10) / 0.5 = -1366 = 0xAAA (12 bit) =
//    1010 1010 1010, MSB first from byte 1 bit 5: byte 1 bits 5..0 = 101010 (0x2A), byte 2
//    bits 7..2 = 101010 (0xA8)
//  INTEL_OFF 24|10@1+ (0.25,-50): 100 m/s -> raw 600 = 0x258: byte 3 = 0x58, byte 4 bits 1..0 = 10
//  INTEL_S 34|7@1- = -3 -> 0x7D (7 bit) = 1111101: byte 4 bits 7..2 = 111101, byte 5 bit 0 = 1
//    -> byte 4 = 0xF4 | 0x02 = 0xF6, byte 5 = 0x01
//  MOTO_U 55|9@0+ (0.1,0): 33.3 s -> raw 333 = 1 0100 1101: byte 6 = 1010 0110 (0xA6), byte 7 bit 7 = 1
//  FLAG 56|1@1+ = 1 -> byte 7 bit 0                  -> byte 7 = 0x81
constexpr uint8_t kLayoutsFrame[8] = {0xA5, 0x2A, 0xA8, 0x58, 0xF6, 0x01, 0xA6, 0x81};

void test_layouts_pack_matches_the_hand_packed_frame(void**) {
  TestLayouts m;
  m.intel_u8 = 0xA5;
  m.moto_s = hlad::Q16::from_double(-693.0);
  m.intel_off = hlad::Q16::from_double(100.0);
  m.intel_s = -3;
  m.moto_u = hlad::Q16::from_double(33.3);
  m.flag = TestLayouts::kFlagOn;
  uint8_t data[8];
  pack(m, data);
  for (int i = 0; i < 8; ++i) {
    if (data[i] != kLayoutsFrame[i]) print_error("byte %d: %02X, want %02X\n", i, data[i], kLayoutsFrame[i]);
    assert_int_equal(data[i], kLayoutsFrame[i]);
  }
}

void test_layouts_unpack_of_the_hand_packed_frame(void**) {
  TestLayouts m;
  assert_int_equal(unpack(kLayoutsFrame, 8, &m), DecodeStatus::kOk);
  assert_int_equal(m.intel_u8, 0xA5);
  HLAD_ASSERT_NEAR(m.moto_s.to_double(), -693.0, 0.0);
  HLAD_ASSERT_NEAR(m.intel_off.to_double(), 100.0, 0.0);
  assert_int_equal(m.intel_s, -3);
  HLAD_ASSERT_NEAR(m.moto_u.to_double(), 33.3, 1.0 / 65536);
  assert_true(m.flag);
  // INTEL_U8 [0|200]: 0xC9 = 201 is out of range, clamped to 200.
  uint8_t f[8];
  std::memcpy(f, kLayoutsFrame, 8);
  f[0] = 0xC9;
  assert_int_equal(unpack(f, 8, &m), DecodeStatus::kOutOfRange);
  assert_int_equal(m.intel_u8, 200);
  // MOTO_S has [0|0] (no range): its full 12-bit range is valid, -2048 -> -10 - 1024 = -1034 m.
  std::memcpy(f, kLayoutsFrame, 8);
  f[1] = 0x20;  // 1000 0000 0000: byte 1 bits 5..0 = 100000, byte 2 bits 7..2 = 000000
  f[2] = 0x00;
  assert_int_equal(unpack(f, 8, &m), DecodeStatus::kOk);
  HLAD_ASSERT_NEAR(m.moto_s.to_double(), -1034.0, 0.0);
}

// TEST_Short (4 bytes): VALUE 7|16@0- (0.01): -1.5 rad = -150 = 0xFF6A big-endian in bytes 0..1;
// COUNTER 16|4 = 5 -> byte 2 = 0x05; CHECKSUM in byte 3 = CRC(00 02 FF 6A 05).
void test_short_e2e_frame_has_its_checksum_in_the_last_byte(void**) {
  TestShort m;
  m.value = hlad::Q16::from_double(-1.5);
  m.counter = 5;
  uint8_t data[8];
  pack(m, data);
  e2e_seal(TestShort::kId, data, TestShort::kLength);
  const uint8_t crc_in[] = {0x00, 0x02, 0xFF, 0x6A, 0x05};
  const uint8_t want[4] = {0xFF, 0x6A, 0x05, can_oracle::crc8_bitwise(crc_in, sizeof crc_in)};
  for (int i = 0; i < 4; ++i) assert_int_equal(data[i], want[i]);
  for (int i = 4; i < 8; ++i) assert_int_equal(data[i], 0);
  assert_true(e2e_checksum_ok(TestShort::kId, data, 4));
  TestShort back;
  assert_int_equal(unpack(data, 8, &back), DecodeStatus::kBadLength);
  assert_int_equal(unpack(data, 4, &back), DecodeStatus::kOk);
  HLAD_ASSERT_NEAR(back.value.to_double(), -1.5, 0.0);
  assert_int_equal(back.checksum, want[3]);
  static_assert(TestShort::kLength == 4 && TestShort::kHasE2E && !TestLayouts::kHasE2E, "layouts.dbc");
  static_assert(TestShort::kPeriodMs == 50 && TestShort::kTimeoutMs == 200, "layouts.dbc attributes");
}

void test_layouts_every_signal_round_trips_at_min_max_and_random_values(void**) {
  const auto r = can_oracle::round_trip_all(kSignals, kMessageOps, 2000);
  std::printf("layouts round trip: %d signals, %d signal checks, %d failures\n", kSignalCount,
              r.signal_checks, r.failures);
  assert_int_equal(r.failures, 0);
  assert_int_equal(r.signal_checks, kSignalCount * 2002);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_layouts_pack_matches_the_hand_packed_frame),
      cmocka_unit_test(test_layouts_unpack_of_the_hand_packed_frame),
      cmocka_unit_test(test_short_e2e_frame_has_its_checksum_in_the_last_byte),
      cmocka_unit_test(test_layouts_every_signal_round_trips_at_min_max_and_random_values),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
