// The generated codec of can_dbc/hlad.dbc against oracles that do not come from the generator:
// frames packed by hand from the DBC text, published CRC-8/SAE-J1850 check values (and a
// bit-serial CRC), a bit-walking extractor and double-precision scaling for the round trip.
#include <cstring>

#include "hlad/can_codec.hpp"
#include "hlad/can_codec_ops.hpp"
#include "tests/can_dbc/can_oracle.hpp"
#include "tests/cmocka_cxx.hpp"

namespace {

using namespace hlad::can;
using can_oracle::crc8_bitwise;
using can_oracle::e2e_oracle;

hlad::Q16 q(double v) {
  return hlad::Q16::from_double(v);
}

void expect_bytes(const uint8_t (&got)[8], const uint8_t (&want)[8], const char* what) {
  bool same = true;
  for (int i = 0; i < 8; ++i) same = same && got[i] == want[i];
  if (!same) {
    print_error(
        "%s:\n  got  %02X %02X %02X %02X %02X %02X %02X %02X\n  want %02X %02X %02X %02X %02X %02X %02X "
        "%02X\n",
        what, got[0], got[1], got[2], got[3], got[4], got[5], got[6], got[7], want[0], want[1], want[2],
        want[3], want[4], want[5], want[6], want[7]);
    fail();
  }
}

// --- CRC ---------------------------------------------------------------------------------

struct CrcVector {
  uint8_t data[9];
  size_t n;
  uint8_t check;
};

// Check values of CRC-8/SAE-J1850 from the AUTOSAR CRC library specification (SWS_Crc,
// 8-bit SAE J1850 table) and the catalogue check value for "123456789".
constexpr CrcVector kCrcVectors[] = {
    {{0x00, 0x00, 0x00, 0x00}, 4, 0x59},
    {{0xF2, 0x01, 0x83}, 3, 0x37},
    {{0x0F, 0xAA, 0x00, 0x55}, 4, 0x79},
    {{0x00, 0xFF, 0x55, 0x11}, 4, 0xB8},
    {{0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}, 9, 0xCB},
    {{0x92, 0x6B, 0x55}, 3, 0x8C},
    {{0xFF, 0xFF, 0xFF, 0xFF}, 4, 0x74},
};

void test_crc8_matches_the_published_check_value_of_123456789(void**) {
  const uint8_t msg[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  assert_int_equal(crc8_sae_j1850(msg, sizeof msg), 0x4B);
  assert_int_equal(crc8_bitwise(msg, sizeof msg), 0x4B);
}

void test_crc8_matches_the_autosar_vectors_and_a_bitwise_crc(void**) {
  for (const auto& v : kCrcVectors) {
    assert_int_equal(crc8_bitwise(v.data, v.n), v.check);
    assert_int_equal(crc8_sae_j1850(v.data, v.n), v.check);
  }
  // Every single byte and a run of pseudo-random buffers: table codec == bit-serial oracle.
  uint64_t seed = 1;
  for (int len = 0; len <= 9; ++len) {
    for (int rep = 0; rep < 200; ++rep) {
      uint8_t buf[9];
      for (int i = 0; i < len; ++i) buf[i] = static_cast<uint8_t>(can_oracle::xorshift(&seed));
      assert_int_equal(crc8_sae_j1850(buf, static_cast<size_t>(len)),
                       crc8_bitwise(buf, static_cast<size_t>(len)));
    }
  }
  assert_int_equal(crc8_sae_j1850(nullptr, 0), 0x00);  // init 0xFF xor 0xFF
}

// --- frames packed by hand from the DBC text ---------------------------------------------

// ECU_SteeringCmd 0x100: STEER_ANGLE_REQ 0|16@1- (0.0001) -> 0.1234 rad = 1234 = 0x04D2 in
// bytes 0..1 little-endian; STEER_REQ_ACTIVE 16|1 -> byte 2 = 0x01; COUNTER 52|4 = 9 -> byte 6
// high nibble 0x90; CHECKSUM byte 7 = CRC(01 00 D2 04 01 00 00 00 90).
void test_steering_cmd_frame_matches_the_hand_packed_layout(void**) {
  EcuSteeringCmd m;
  m.steer_angle_req = q(0.1234);
  m.steer_req_active = true;
  m.counter = 9;
  uint8_t data[8];
  pack(m, data);
  uint8_t want[8] = {0xD2, 0x04, 0x01, 0x00, 0x00, 0x00, 0x90, 0x00};
  expect_bytes(data, want, "ECU_SteeringCmd before e2e_seal");
  e2e_seal(EcuSteeringCmd::kId, data, 8);
  const uint8_t hand_crc_input[] = {0x01, 0x00, 0xD2, 0x04, 0x01, 0x00, 0x00, 0x00, 0x90};
  want[7] = crc8_bitwise(hand_crc_input, sizeof hand_crc_input);
  expect_bytes(data, want, "ECU_SteeringCmd sealed");
  // -0.25 rad = -2500 = 0xF63C.
  m.steer_angle_req = q(-0.25);
  m.steer_req_active = false;
  m.counter = 0;
  pack(m, data);
  const uint8_t want_neg[8] = {0x3C, 0xF6, 0, 0, 0, 0, 0, 0};
  expect_bytes(data, want_neg, "ECU_SteeringCmd -0.25 rad");

  EcuSteeringCmd back;
  assert_int_equal(unpack(want, 8, &back), DecodeStatus::kOk);
  assert_int_equal(back.steer_angle_req.raw(), q(0.1234).raw());
  assert_true(back.steer_req_active);
  assert_int_equal(back.counter, 9);
  assert_int_equal(back.checksum, want[7]);
  assert_true(e2e_checksum_ok(EcuSteeringCmd::kId, want, 8));
}

// VEH_EgoMotion 0x110: VX 0|16@1+ (0.01) 25.0 = 2500 = 0x09C4; YAW_RATE 16|16@1- (0.0001)
// -0.05 = -500 = 0xFE0C; YAW 32|16@1- (0.0001) 0.7854 = 7854 = 0x1EAE; COUNTER 3 -> 0x30.
void test_ego_motion_frame_matches_the_hand_packed_layout(void**) {
  uint8_t want[8] = {0xC4, 0x09, 0x0C, 0xFE, 0xAE, 0x1E, 0x30, 0x00};
  want[7] = e2e_oracle(0x110, want, 8);
  VehEgoMotion m;
  m.vx = q(25.0);
  m.yaw_rate = q(-0.05);
  m.yaw = q(0.7854);
  m.counter = 3;
  uint8_t data[8];
  pack(m, data);
  e2e_seal(VehEgoMotion::kId, data, VehEgoMotion::kLength);
  expect_bytes(data, want, "VEH_EgoMotion");
  VehEgoMotion back;
  assert_int_equal(unpack(want, 8, &back), DecodeStatus::kOk);
  HLAD_ASSERT_NEAR(back.vx.to_double(), 25.0, 1.0 / 65536);
  HLAD_ASSERT_NEAR(back.yaw_rate.to_double(), -0.05, 1.0 / 65536);
  HLAD_ASSERT_NEAR(back.yaw.to_double(), 0.7854, 1.0 / 65536);
  assert_int_equal(back.counter, 3);
}

// VEH_ObjMotion_1 0x202: DX 0|16@1- (0.01) -12.34 = -1234 = 0xFB2E; DY 16|13@1- (0.01) -3.5 =
// -350 = 0x1EA2 (13 bit) -> byte 2 = 0xA2, byte 3 bits 0..4 = 0x1E; VX 29|12@1+ (0.01) 22.22 =
// 2222 = 0x8AE = 0b1000_1010_1110: its low 3 bits 110 -> byte 3 bits 5..7 (byte 3 = 0xDE), the
// next 8 (0x15) -> byte 4, the top bit -> byte 5 bit 0; TRACK_ID 41|6 = 42 -> byte 5 bits 1..6
// (0x54) and VALID 47|1 -> bit 7: byte 5 = 0xD5; COUNTER 15 -> byte 6 = 0xF0.
void test_object_motion_frame_matches_the_hand_packed_layout(void**) {
  uint8_t want[8] = {0x2E, 0xFB, 0xA2, 0xDE, 0x15, 0xD5, 0xF0, 0x00};
  want[7] = e2e_oracle(0x202, want, 8);
  VehObjMotion1 m;
  m.dx = q(-12.34);
  m.dy = q(-3.5);
  m.vx = q(22.22);
  m.track_id = 42;
  m.valid = true;
  m.counter = 15;
  uint8_t data[8];
  pack(m, data);
  e2e_seal(VehObjMotion1::kId, data, 8);
  expect_bytes(data, want, "VEH_ObjMotion_1");
  assert_int_equal(VehObjMotion1::kId, 0x202);
  VehObjMotion1 back;
  assert_int_equal(unpack(want, 8, &back), DecodeStatus::kOk);
  HLAD_ASSERT_NEAR(back.dx.to_double(), -12.34, 1.0 / 65536);
  HLAD_ASSERT_NEAR(back.dy.to_double(), -3.5, 1.0 / 65536);
  HLAD_ASSERT_NEAR(back.vx.to_double(), 22.22, 1.0 / 65536);
  assert_int_equal(back.track_id, 42);
  assert_true(back.valid);
}

// SIM_Sync 0x010: CYCLE 7|32@0+ is Motorola: MSB at byte 0 bit 7, big-endian bytes 0..3, so
// 0x12345678 -> 12 34 56 78; MODE_REQ 32|8@1+ = 1 -> byte 4.
void test_sim_sync_motorola_cycle_is_big_endian_in_bytes_0_to_3(void**) {
  SimSync m;
  m.cycle = 0x12345678u;
  m.mode_req = SimSync::kModeReqReset;
  uint8_t data[8];
  pack(m, data);
  const uint8_t want[8] = {0x12, 0x34, 0x56, 0x78, 0x01, 0x00, 0x00, 0x00};
  expect_bytes(data, want, "SIM_Sync");
  const uint8_t frame[8] = {0xFF, 0xFF, 0xFF, 0xFE, 0x00, 0, 0, 0};
  SimSync back;
  assert_int_equal(unpack(frame, 8, &back), DecodeStatus::kOk);
  assert_int_equal(back.cycle, 0xFFFFFFFEu);
  assert_int_equal(back.mode_req, SimSync::kModeReqRun);
  assert_false(SimSync::kHasE2E);
}

// ECU_Status 0x300: MODE 0|3 = 2 (010), DECISION 3|2@1- = -1 (11), LC_STATE 5|2 = 1 (01) ->
// byte 0 = 0b0_01_11_010 = 0x3A; KAPPA_EGO 8|8 (1/250) 0.5 = 125 = 0x7D; FAULT_BITS 16|16 =
// 0x0102 -> 02 01; CYCLE_LOAD 32|8 = 37 = 0x25; TARGET_Y 40|12@1- (0.02) 3.76 = 188 = 0x0BC ->
// byte 5 = 0xBC, byte 6 low nibble 0; COUNTER 6 -> byte 6 = 0x60.
void test_ecu_status_frame_matches_the_hand_packed_layout(void**) {
  uint8_t want[8] = {0x3A, 0x7D, 0x02, 0x01, 0x25, 0xBC, 0x60, 0x00};
  want[7] = e2e_oracle(0x300, want, 8);
  EcuStatus m;
  m.mode = EcuStatus::kModeDegraded;
  m.decision = EcuStatus::kDecisionLeft;
  m.lc_state = EcuStatus::kLcStateChanging;
  m.kappa_ego = q(0.5);
  m.fault_bits = 0x0102;
  m.cycle_load = 37;
  m.target_y = q(3.76);
  m.counter = 6;
  uint8_t data[8];
  pack(m, data);
  e2e_seal(EcuStatus::kId, data, 8);
  expect_bytes(data, want, "ECU_Status");
  EcuStatus back;
  assert_int_equal(unpack(want, 8, &back), DecodeStatus::kOk);
  assert_int_equal(back.decision, -1);
  assert_int_equal(back.mode, 2);
  assert_int_equal(back.lc_state, 1);
}

// --- scaling, rounding, clamping, statuses -----------------------------------------------

void test_pack_rounds_physical_values_to_the_nearest_raw_step(void**) {
  // 9/65536 rad = 1.37 raw steps of 1e-4 -> 1; 10/65536 rad = 1.53 steps -> 2 (truncation
  // would give 1); symmetric for negative values.
  const int32_t qs[] = {9, 10, -9, -10, 3, 4};
  const int16_t raw[] = {1, 2, -1, -2, 0, 1};  // 3/65536 = 0.458 steps, 4/65536 = 0.61 steps
  for (int i = 0; i < 6; ++i) {
    EcuSteeringCmd m;
    m.steer_angle_req = hlad::Q16::from_raw(qs[i]);
    uint8_t data[8];
    pack(m, data);
    const int16_t got = static_cast<int16_t>(data[0] | (data[1] << 8));
    assert_int_equal(got, raw[i]);
  }
  // Offset-free unsigned 0.05 m steps: 3.024 m = 60.48 steps -> 60 (3.00 m); 3.026 m -> 61.
  VehLaneInfo lane;
  lane.lane_width = q(3.024);
  uint8_t data[8];
  pack(lane, data);
  assert_int_equal(data[2], 60);
  lane.lane_width = q(3.026);
  pack(lane, data);
  assert_int_equal(data[2], 61);
}

void test_pack_clamps_to_the_dbc_range(void**) {
  EcuSteeringCmd s;
  s.steer_angle_req = q(1.0);  // [-0.5|0.5] rad -> 5000
  uint8_t data[8];
  pack(s, data);
  assert_int_equal(data[0] | (data[1] << 8), 5000);
  s.steer_angle_req = q(-2.0);  // -> -5000 = 0xEC78
  pack(s, data);
  assert_int_equal(data[0], 0x78);
  assert_int_equal(data[1], 0xEC);
  VehEgoMotion e;
  e.vx = q(-3.0);  // [0|100] m/s
  pack(e, data);
  assert_int_equal(data[0] | (data[1] << 8), 0);
  e.vx = q(30000.0);
  pack(e, data);
  assert_int_equal(data[0] | (data[1] << 8), 10000);
  EcuStatus st;
  st.decision = 5;  // [-1|1]
  st.counter = 20;  // [0|15]: the sender wraps mod 16, the codec only clamps
  pack(st, data);
  assert_int_equal((data[0] >> 3) & 3, 1);
  assert_int_equal(data[6] >> 4, 15);
}

void test_unpack_reports_out_of_range_and_clamps(void**) {
  uint8_t f[8] = {0xFF, 0xFF, 0, 0, 0, 0, 0, 0};  // VX raw 65535 = 655.35 m/s > 100
  VehEgoMotion e;
  assert_int_equal(unpack(f, 8, &e), DecodeStatus::kOutOfRange);
  assert_int_equal(e.vx.raw(), q(100.0).raw());
  f[0] = 0x10;  // raw 10000 + ... = 0x2710 is exactly 100 m/s: in range
  f[1] = 0x27;
  assert_int_equal(unpack(f, 8, &e), DecodeStatus::kOk);
  f[0] = 0x11;  // 10001
  assert_int_equal(unpack(f, 8, &e), DecodeStatus::kOutOfRange);

  uint8_t s[8] = {0x70, 0x17, 0, 0, 0, 0, 0, 0};  // STEER_ANGLE_REQ raw 6000 = 0.6 rad > 0.5
  EcuSteeringCmd c;
  assert_int_equal(unpack(s, 8, &c), DecodeStatus::kOutOfRange);
  assert_int_equal(c.steer_angle_req.raw(), q(0.5).raw());

  uint8_t st[8] = {0x10, 0, 0, 0, 0, 0, 0, 0};  // DECISION bits 10 = -2 < -1
  EcuStatus status;
  assert_int_equal(unpack(st, 8, &status), DecodeStatus::kOutOfRange);
  assert_int_equal(status.decision, -1);
  st[0] = 0x04;  // MODE 4 > 3
  assert_int_equal(unpack(st, 8, &status), DecodeStatus::kOutOfRange);
  assert_int_equal(status.mode, 3);
  st[0] = 0x60;  // LC_STATE 3 > 2
  assert_int_equal(unpack(st, 8, &status), DecodeStatus::kOutOfRange);
  assert_int_equal(status.lc_state, 2);

  uint8_t lane[8] = {0, 0, 0, 0x4F, 0, 0, 0, 0};  // LANE_INDEX 7 (in range), LANE_COUNT 9 > 8
  VehLaneInfo li;
  assert_int_equal(unpack(lane, 8, &li), DecodeStatus::kOutOfRange);
  assert_int_equal(li.lane_index, 7);
  assert_int_equal(li.lane_count, 8);
}

void test_unpack_rejects_a_wrong_length_for_every_message(void**) {
  const uint8_t data[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  int64_t values[64];
  for (const auto& op : kMessageOps) {
    for (uint8_t dlc : {uint8_t{0}, uint8_t{1}, uint8_t{7}, uint8_t{9}, uint8_t{15}}) {
      if (dlc == op.length) continue;
      assert_int_equal(op.unpack(data, dlc, values), DecodeStatus::kBadLength);
    }
  }
}

// --- E2E -----------------------------------------------------------------------------------

void test_e2e_seal_writes_the_crc_of_id_and_payload_and_check_detects_corruption(void**) {
  VehEgoPose m;
  m.pos_x = q(1234.567);
  m.pos_y = q(-3.5);
  m.counter = 11;
  uint8_t data[8];
  pack(m, data);
  assert_false(
      e2e_checksum_ok(VehEgoPose::kId, data, 8));  // CHECKSUM 0 from pack (this frame's CRC is not 0)
  e2e_seal(VehEgoPose::kId, data, 8);
  assert_int_equal(data[7], e2e_oracle(VehEgoPose::kId, data, 8));
  assert_int_equal(e2e_checksum(VehEgoPose::kId, data, 8), data[7]);
  assert_true(e2e_checksum_ok(VehEgoPose::kId, data, 8));
  // Every single-bit error in the frame, and in the 11 bits of the id, is detected.
  int detected = 0;
  for (unsigned bit = 0; bit < 64; ++bit) {
    uint8_t bad[8];
    std::memcpy(bad, data, 8);
    bad[bit / 8] = static_cast<uint8_t>(bad[bit / 8] ^ (1u << (bit % 8)));
    if (!e2e_checksum_ok(VehEgoPose::kId, bad, 8)) ++detected;
  }
  for (unsigned bit = 0; bit < 11; ++bit) {
    if (!e2e_checksum_ok(VehEgoPose::kId ^ (1u << bit), data, 8)) ++detected;
  }
  assert_int_equal(detected, 64 + 11);
  assert_false(e2e_checksum_ok(VehEgoPose::kId, data, 0));
  assert_false(e2e_checksum_ok(VehEgoPose::kId, data, 9));
  // A shorter dlc protects a shorter payload: CHECKSUM is always the last byte.
  uint8_t short_frame[4] = {0x11, 0x22, 0x33, 0};
  e2e_seal(0x7FF, short_frame, 4);
  assert_int_equal(short_frame[3], e2e_oracle(0x7FF, short_frame, 4));
}

void test_every_e2e_message_has_counter_and_checksum_in_byte_7(void**) {
  int e2e = 0;
  for (const auto& mi : kMessages) {
    bool counter = false, checksum = false;
    for (const auto& s : kSignals) {
      if (s.message_id != mi.id) continue;
      if (std::strcmp(s.name, "COUNTER") == 0) counter = s.length == 4 && !s.motorola;
      if (std::strcmp(s.name, "CHECKSUM") == 0) checksum = s.start_bit == 56 && s.length == 8 && !s.motorola;
    }
    assert_int_equal(counter && checksum, mi.e2e);
    if (mi.e2e) ++e2e;
  }
  assert_int_equal(e2e, kMessageCount - 1);  // all but SIM_Sync
  assert_false(SimSync::kHasE2E);
  assert_true(EcuStatus::kHasE2E);
}

// --- round trip of every signal --------------------------------------------------------------

void test_every_signal_round_trips_at_min_max_and_random_values(void**) {
  const auto r = can_oracle::round_trip_all(kSignals, kMessageOps, 500);
  std::printf("round trip: %d messages, %d signals, %d signal checks, %d failures\n", kMessageCount,
              kSignalCount, r.signal_checks, r.failures);
  assert_int_equal(r.failures, 0);
  assert_int_equal(r.signal_checks, kSignalCount * 502);
}

// --- every raw value of every scaled signal -----------------------------------------------

// The Q16 of a raw value from the DBC's rationals in 128-bit words, half away from zero, saturated
// to 32 bits: the decoders run in 32-bit words where a bound allows (can_dbc/README.md).
static int64_t q16_of_raw_exact(const SignalInfo& s, int64_t raw) {
  const __int128 num = (static_cast<__int128>(raw) * s.factor_num * s.offset_den +
                        static_cast<__int128>(s.offset_num) * s.factor_den) *
                       65536;
  const __int128 den = static_cast<__int128>(s.factor_den) * s.offset_den;
  const __int128 mag = ((num < 0 ? -num : num) * 2 + den) / (2 * den);
  const __int128 q = num < 0 ? -mag : mag;
  return static_cast<int64_t>(q > INT32_MAX ? INT32_MAX : (q < INT32_MIN ? INT32_MIN : q));
}

void test_every_raw_value_of_every_scaled_signal_decodes_exactly(void**) {
  int64_t checks = 0, expected = 0;
  int failures = 0;
  for (const auto& op : kMessageOps) {
    for (int k = 0; k < op.signal_count; ++k) {
      const SignalInfo& s = kSignals[op.first_signal + k];
      if (s.kind != FieldKind::kQ16) continue;
      assert_true(s.factor_den > 0 && s.offset_den > 0);
      expected += s.raw_max - s.raw_min + 1;
      for (int64_t raw = s.raw_min; raw <= s.raw_max; ++raw) {
        uint8_t data[8] = {};
        can_oracle::set_raw(data, s.start_bit, s.length, s.motorola, static_cast<uint64_t>(raw));
        int64_t back[64];
        (void)op.unpack(data, op.length, back);  // the other signals' zero bits may be out of range
        ++checks;
        if (back[k] != q16_of_raw_exact(s, raw) && ++failures <= 10) {
          std::printf("%s.%s: raw %lld decoded %lld, exact %lld\n", op.name, s.name,
                      static_cast<long long>(raw), static_cast<long long>(back[k]),
                      static_cast<long long>(q16_of_raw_exact(s, raw)));
        }
      }
    }
  }
  std::printf("every raw value: %lld decodes of the scaled signals, %d differ from the exact rational\n",
              static_cast<long long>(checks), failures);
  assert_true(checks == expected && checks > 0);
  assert_int_equal(failures, 0);
}

// --- the contract's table ----------------------------------------------------------------

void test_message_table_matches_the_can_contract(void**) {
  struct Row {
    uint32_t id;
    uint32_t period, timeout;
  };
  const Row rows[] = {{0x010, 10, 0},   {0x100, 10, 50},  {0x101, 10, 50},   {0x102, 100, 0},
                      {0x110, 10, 50},  {0x111, 10, 50},  {0x120, 100, 500}, {0x121, 20, 100},
                      {0x130, 10, 50},  {0x131, 10, 50},  {0x132, 100, 0},   {0x200, 20, 100},
                      {0x201, 20, 100}, {0x202, 20, 100}, {0x203, 20, 100},  {0x204, 20, 100},
                      {0x205, 20, 100}, {0x206, 20, 100}, {0x207, 20, 100},  {0x300, 10, 0}};
  assert_int_equal(kMessageCount, 20);
  // Secured (SecOC profile 1): the two commands and the actuator status, data id = CAN id.
  for (int i = 0; i < kMessageCount; ++i) {
    const uint32_t id = kMessages[i].id;
    const bool secured = id == 0x100 || id == 0x101 || id == 0x130 || id == 0x131;
    assert_int_equal(kMessages[i].secured, secured);
    assert_int_equal(kMessages[i].data_id, secured ? id : 0U);
  }
  for (int i = 0; i < kMessageCount; ++i) {
    assert_int_equal(kMessages[i].id, rows[i].id);
    assert_int_equal(kMessages[i].length, 8);
    assert_int_equal(kMessages[i].period_ms, rows[i].period);
    assert_int_equal(kMessages[i].timeout_ms, rows[i].timeout);
  }
  static_assert(EcuSteeringCmd::kId == 0x100 && EcuSteeringCmd::kLength == 8 &&
                    EcuSteeringCmd::kPeriodMs == 10 && EcuSteeringCmd::kTimeoutMs == 50 &&
                    EcuSteeringCmd::kHasE2E,
                "ECU_SteeringCmd per the contract");
  static_assert(VehObjInfo3::kId == 0x207, "VEH_ObjInfo_3 per the contract");
  assert_int_equal(kBitrate, 500000);
}

// Bus load at the DBC's cycle times, worst-case bit stuffing of a standard data frame:
// 47 + 8*dlc + floor((34 + 8*dlc - 1)/4) bits. By hand: dlc 8 -> 135 bits; 8 messages at
// 10 ms (800 frames/s), 9 at 20 ms (the objects and the lane model, 450/s), 3 at 100 ms (lane info
// and the two freshness syncs, 30/s): 1280 frames/s * 135 = 172800 bit/s = 34.56 % of 500 kbit/s.
void test_bus_load_at_the_dbc_cycle_times(void**) {
  long bits_per_s = 0;
  for (const auto& m : kMessages) {
    const long bits = 47 + 8 * long{m.length} + (34 + 8 * long{m.length} - 1) / 4;
    if (m.period_ms > 0) bits_per_s += bits * 1000 / static_cast<long>(m.period_ms);
  }
  std::printf("bus load: %ld bit/s of %u bit/s = %.2f %% (worst-case stuffing, %d messages)\n", bits_per_s,
              kBitrate, 100.0 * static_cast<double>(bits_per_s) / kBitrate, kMessageCount);
  assert_int_equal(bits_per_s, 172800);
}

}  // namespace

// --- the object slots ---------------------------------------------------------------------

// The ECU decodes every object slot's frames with slot 0's decoders (firmware/cycle/ecu.cpp): the
// four VEH_ObjMotion_k (VEH_ObjInfo_k) must decode any payload to the same signals and status.
template <typename M>
bool same_motion(const uint8_t (&d)[8], uint8_t dlc, const VehObjMotion0& ref, DecodeStatus ref_st) {
  M m{};
  const DecodeStatus st = unpack(d, dlc, &m);
  return st == ref_st && m.dx == ref.dx && m.dy == ref.dy && m.vx == ref.vx && m.track_id == ref.track_id &&
         m.valid == ref.valid && m.counter == ref.counter && m.checksum == ref.checksum;
}
template <typename M>
bool same_info(const uint8_t (&d)[8], uint8_t dlc, const VehObjInfo0& ref, DecodeStatus ref_st) {
  M m{};
  const DecodeStatus st = unpack(d, dlc, &m);
  return st == ref_st && m.yaw_rate == ref.yaw_rate && m.length == ref.length && m.width == ref.width &&
         m.track_id == ref.track_id && m.counter == ref.counter && m.checksum == ref.checksum;
}

static void test_object_slots_decode_alike(void** /*state*/) {
  uint32_t x = 12345U;  // LCG payloads, plus all-zero and all-ones frames and every length
  int differ = 0;
  for (int n = 0; n < 20000; ++n) {
    uint8_t d[8];
    for (auto& b : d) {
      x = x * 1664525U + 1013904223U;
      b = n == 0 ? 0x00U : (n == 1 ? 0xFFU : static_cast<uint8_t>(x >> 24));
    }
    const uint8_t dlc = static_cast<uint8_t>(n < 9 ? n : 8);
    VehObjMotion0 m0{};
    const DecodeStatus sm = unpack(d, dlc, &m0);
    differ += same_motion<VehObjMotion1>(d, dlc, m0, sm) && same_motion<VehObjMotion2>(d, dlc, m0, sm) &&
                      same_motion<VehObjMotion3>(d, dlc, m0, sm)
                  ? 0
                  : 1;
    VehObjInfo0 i0{};
    const DecodeStatus si = unpack(d, dlc, &i0);
    differ += same_info<VehObjInfo1>(d, dlc, i0, si) && same_info<VehObjInfo2>(d, dlc, i0, si) &&
                      same_info<VehObjInfo3>(d, dlc, i0, si)
                  ? 0
                  : 1;
  }
  assert_int_equal(differ, 0);
  static_assert(VehObjMotion1::kId != VehObjMotion0::kId && VehObjInfo3::kId != VehObjInfo0::kId,
                "the slots differ in their ids");
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_crc8_matches_the_published_check_value_of_123456789),
      cmocka_unit_test(test_crc8_matches_the_autosar_vectors_and_a_bitwise_crc),
      cmocka_unit_test(test_steering_cmd_frame_matches_the_hand_packed_layout),
      cmocka_unit_test(test_ego_motion_frame_matches_the_hand_packed_layout),
      cmocka_unit_test(test_object_motion_frame_matches_the_hand_packed_layout),
      cmocka_unit_test(test_sim_sync_motorola_cycle_is_big_endian_in_bytes_0_to_3),
      cmocka_unit_test(test_ecu_status_frame_matches_the_hand_packed_layout),
      cmocka_unit_test(test_pack_rounds_physical_values_to_the_nearest_raw_step),
      cmocka_unit_test(test_pack_clamps_to_the_dbc_range),
      cmocka_unit_test(test_unpack_reports_out_of_range_and_clamps),
      cmocka_unit_test(test_unpack_rejects_a_wrong_length_for_every_message),
      cmocka_unit_test(test_e2e_seal_writes_the_crc_of_id_and_payload_and_check_detects_corruption),
      cmocka_unit_test(test_every_e2e_message_has_counter_and_checksum_in_byte_7),
      cmocka_unit_test(test_every_signal_round_trips_at_min_max_and_random_values),
      cmocka_unit_test(test_every_raw_value_of_every_scaled_signal_decodes_exactly),
      cmocka_unit_test(test_message_table_matches_the_can_contract),
      cmocka_unit_test(test_bus_load_at_the_dbc_cycle_times),
      cmocka_unit_test(test_object_slots_decode_alike),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
