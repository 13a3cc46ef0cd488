// libFuzzer target hlad-fuzz-codec: the generated codec (hlad/can_codec.hpp via the table face
// hlad/can_codec_ops.hpp) on arbitrary frames of every DBC message. Invariants (abort on a break):
//   C1 unpack never reads past dlc bytes nor crashes (ASan/UBSan), whatever the dlc;
//   C2 dlc != 8 gives kBadLength;
//   C3 a decoded frame (kOk, or kOutOfRange with its fields clamped) re-packs to raw values that
//      decode kOk to exactly the same values (CHECKSUM aside: pack leaves it to e2e_seal);
//   C4 e2e_seal then e2e_checksum_ok holds, and every single-bit error of a sealed frame is
//      detected (CRC-8/SAE-J1850 has Hamming distance >= 2 over 8 bytes).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "hlad/can_codec.hpp"
#include "hlad/can_codec_ops.hpp"
#include "tests/fuzz/fuzz_reader.hpp"

using namespace hlad;

namespace {
[[noreturn]] void broken(const char* what, uint32_t id) {
  std::fprintf(stderr, "hlad-fuzz-codec: INVARIANT BROKEN: %s (id 0x%03X)\n", what, id);
  std::abort();
}
constexpr int kOpsCount = static_cast<int>(sizeof(can::kMessageOps) / sizeof(can::kMessageOps[0]));
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Reader r(data, size);
  while (!r.empty()) {
    const can::MessageOps& ops = can::kMessageOps[r.u8() % kOpsCount];
    const uint8_t dlc = static_cast<uint8_t>(r.u8() % 16U);
    // Exactly dlc bytes in a buffer of their own: ASan sees a read past the DLC (C1).
    uint8_t* frame = static_cast<uint8_t*>(std::malloc(dlc == 0 ? 1 : dlc));
    for (int i = 0; i < dlc; ++i) frame[i] = r.u8();
    int64_t v[16] = {};
    const can::DecodeStatus st = ops.unpack(frame, dlc, v);
    if (dlc != 8U && st != can::DecodeStatus::kBadLength) broken("C2 wrong dlc not kBadLength", ops.id);
    if (dlc == 8U) {
      if (st == can::DecodeStatus::kBadLength) broken("C2 dlc 8 reported kBadLength", ops.id);
      uint8_t again[8] = {};
      ops.pack(v, again);
      int64_t w[16] = {};
      if (ops.unpack(again, 8, w) != can::DecodeStatus::kOk) broken("C3 re-packed frame not kOk", ops.id);
      for (int i = 0; i < ops.signal_count; ++i) {
        const bool checksum = std::strcmp(can::kSignals[ops.first_signal + i].name, "CHECKSUM") == 0;
        if (!checksum && v[i] != w[i]) {
          std::fprintf(stderr, "signal %s: %lld -> %lld\n", can::kSignals[ops.first_signal + i].name,
                       static_cast<long long>(v[i]), static_cast<long long>(w[i]));
          broken("C3 round trip changed a signal", ops.id);
        }
      }
      uint8_t sealed[8];
      std::memcpy(sealed, frame, 8);
      can::e2e_seal(ops.id, sealed, 8);
      if (!can::e2e_checksum_ok(ops.id, sealed, 8)) broken("C4 sealed frame fails its check", ops.id);
      const uint8_t bit = r.u8() % 64U;
      sealed[bit / 8] = static_cast<uint8_t>(sealed[bit / 8] ^ (1U << (bit % 8)));
      if (can::e2e_checksum_ok(ops.id, sealed, 8)) broken("C4 single-bit error not detected", ops.id);
    }
    std::free(frame);
  }
  return 0;
}
