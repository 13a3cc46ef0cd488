// ns per frame of the generated CAN codec: pack + e2e_seal of the commands the ECU sends every
// cycle, and e2e check + unpack of the frames it receives (the 10 ms cycle does ~15 of these).
#include <benchmark/benchmark.h>

#include <cstdint>

#include "hlad/can_codec.hpp"

using namespace hlad::can;

namespace {

void BM_can_pack_seal_steering_cmd(benchmark::State& st) {
  EcuSteeringCmd m;
  m.steer_angle_req = hlad::Q16::from_double(0.1234);
  m.steer_req_active = true;
  uint8_t data[8];
  for (auto _ : st) {
    m.counter = static_cast<uint8_t>((m.counter + 1u) & 15u);
    pack(m, data);
    e2e_seal(EcuSteeringCmd::kId, data, EcuSteeringCmd::kLength);
    benchmark::DoNotOptimize(data);
  }
}

void BM_can_pack_seal_ecu_status(benchmark::State& st) {
  EcuStatus m;
  m.kappa_ego = hlad::Q16::from_double(0.4);
  m.target_y = hlad::Q16::from_double(3.75);
  uint8_t data[8];
  for (auto _ : st) {
    m.counter = static_cast<uint8_t>((m.counter + 1u) & 15u);
    pack(m, data);
    e2e_seal(EcuStatus::kId, data, EcuStatus::kLength);
    benchmark::DoNotOptimize(data);
  }
}

void BM_can_check_unpack_object_motion(benchmark::State& st) {
  VehObjMotion0 m;
  m.dx = hlad::Q16::from_double(-12.34);
  m.dy = hlad::Q16::from_double(3.5);
  m.vx = hlad::Q16::from_double(22.2);
  m.track_id = 7;
  m.valid = true;
  uint8_t data[8];
  pack(m, data);
  e2e_seal(VehObjMotion0::kId, data, 8);
  VehObjMotion0 out;
  for (auto _ : st) {
    benchmark::DoNotOptimize(e2e_checksum_ok(VehObjMotion0::kId, data, 8));
    benchmark::DoNotOptimize(unpack(data, 8, &out));
    benchmark::DoNotOptimize(out);
  }
}

void BM_can_crc8_8_bytes(benchmark::State& st) {
  uint8_t data[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  for (auto _ : st) {
    data[0] = static_cast<uint8_t>(data[0] + 1u);
    benchmark::DoNotOptimize(crc8_sae_j1850(data, 8));
  }
}

}  // namespace

BENCHMARK(BM_can_pack_seal_steering_cmd);
BENCHMARK(BM_can_pack_seal_ecu_status);
BENCHMARK(BM_can_check_unpack_object_motion);
BENCHMARK(BM_can_crc8_8_bytes);
