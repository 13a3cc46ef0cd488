// AES-128 and AES-128-CMAC of firmware/secoc: the published vectors (FIPS-197 appendix C.1,
// RFC 4493 section 4 = SP 800-38B appendix D.1), then OpenSSL as the independent implementation
// over random keys, blocks and messages (both AES lanes, every message length 0..80 bytes, the
// 24-bit frame path).
#include "tests/cmocka_cxx.hpp"

#include <openssl/evp.h>
#include <openssl/params.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "firmware/secoc/cmac.hpp"

using hlad::secoc::Aes128;
using hlad::secoc::Block;
using hlad::secoc::Cmac;
using hlad::secoc::Key;

namespace {

std::vector<uint8_t> hex(const std::string& s) {
  std::vector<uint8_t> v;
  for (size_t i = 0; i + 1 < s.size(); i += 2)
    v.push_back(static_cast<uint8_t>(std::stoul(s.substr(i, 2), nullptr, 16)));
  return v;
}
Key key_of(const std::string& s) {
  Key k{};
  const std::vector<uint8_t> v = hex(s);
  std::memcpy(k.b, v.data(), 16);
  return k;
}
void assert_bytes(const uint8_t* got, const std::vector<uint8_t>& want) {
  for (size_t i = 0; i < want.size(); ++i) {
    if (got[i] != want[i]) print_error("byte %zu: 0x%02x, expected 0x%02x\n", i, got[i], want[i]);
    assert_int_equal(got[i], want[i]);
  }
}

void test_aes_fips197_c1(void**) {
  Aes128 aes;
  aes.configure(key_of("000102030405060708090a0b0c0d0e0f"));
  Block in{};
  std::memcpy(in.b, hex("00112233445566778899aabbccddeeff").data(), 16);
  Block out0, out1;
  aes.encrypt2(in, in, &out0, &out1);
  assert_bytes(out0.b, hex("69c4e0d86a7b0430d8cdb78070b4c55a"));
  assert_bytes(out1.b, hex("69c4e0d86a7b0430d8cdb78070b4c55a"));  // the second lane too
}

// RFC 4493 4 / SP 800-38B D.1: key 2b7e1516..., messages of 0, 16, 40 and 64 bytes.
void test_cmac_rfc4493_vectors(void**) {
  Cmac cmac;
  cmac.configure(key_of("2b7e151628aed2a6abf7158809cf4f3c"));
  const std::vector<uint8_t> m =
      hex("6bc1bee22e409f96e93d7e117393172aae2d8a571e03ac9c9eb76fac45af8e51"
          "30c81c46a35ce411e5fbc1191a0a52eff69f2445df4f9b17ad2b417be66c3710");
  const struct {
    size_t len;
    const char* tag;
  } cases[] = {{0, "bb1d6929e95937287fa37d129b756746"},
               {16, "070a16b46b4d4144f79bdd9dd04a287c"},
               {40, "dfa66747de9ae63030ca32611497c827"},
               {64, "51f0bebf7e3b9d92fc49741779363cfe"}};
  for (const auto& c : cases) {
    Block t;
    cmac.tag(m.data(), c.len, &t);
    printf("CMAC, %zu bytes: ", c.len);
    for (uint8_t b : t.b) printf("%02x", b);
    printf("\n");
    assert_bytes(t.b, hex(c.tag));
  }
  // The one-block path gives the same tags (0 and 16 bytes: the K2 and the K1 case).
  Block t0, t1;
  cmac.tag2_short(m.data(), 0, m.data(), 16, &t0, &t1);
  assert_bytes(t0.b, hex(cases[0].tag));
  assert_bytes(t1.b, hex(cases[1].tag));
}

// OpenSSL's AES-128-ECB and CMAC (EVP_MAC "CMAC" with AES-128-CBC).
struct OpenSsl {
  OpenSsl() : mac(EVP_MAC_fetch(nullptr, "CMAC", nullptr)) { assert_non_null(mac); }
  ~OpenSsl() { EVP_MAC_free(mac); }
  void aes(const Key& k, const uint8_t* in, uint8_t* out) const {
    EVP_CIPHER_CTX* c = EVP_CIPHER_CTX_new();
    int len = 0;
    assert_int_equal(EVP_EncryptInit_ex(c, EVP_aes_128_ecb(), nullptr, k.b, nullptr), 1);
    EVP_CIPHER_CTX_set_padding(c, 0);
    assert_int_equal(EVP_EncryptUpdate(c, out, &len, in, 16), 1);
    assert_int_equal(len, 16);
    EVP_CIPHER_CTX_free(c);
  }
  void cmac(const Key& k, const uint8_t* msg, size_t n, uint8_t* out) const {
    EVP_MAC_CTX* c = EVP_MAC_CTX_new(mac);
    char cipher[] = "AES-128-CBC";
    OSSL_PARAM params[] = {OSSL_PARAM_construct_utf8_string("cipher", cipher, 0), OSSL_PARAM_construct_end()};
    assert_int_equal(EVP_MAC_init(c, k.b, 16, params), 1);
    assert_int_equal(EVP_MAC_update(c, msg, n), 1);
    size_t len = 0;
    assert_int_equal(EVP_MAC_final(c, out, &len, 16), 1);
    assert_int_equal(len, 16);
    EVP_MAC_CTX_free(c);
  }
  EVP_MAC* mac;
};

constexpr int kRandomCases = 10000;

void test_aes_matches_openssl_over_random_keys_and_blocks(void**) {
  const OpenSsl ossl;
  std::mt19937_64 rng(20);
  int mismatches = 0;
  for (int n = 0; n < kRandomCases; ++n) {
    Key k;
    Block in0, in1, out0, out1;
    for (uint8_t& b : k.b) b = static_cast<uint8_t>(rng());
    for (uint8_t& b : in0.b) b = static_cast<uint8_t>(rng());
    for (uint8_t& b : in1.b) b = static_cast<uint8_t>(rng());
    Aes128 aes;
    aes.configure(k);
    aes.encrypt2(in0, in1, &out0, &out1);
    uint8_t ref0[16], ref1[16];
    ossl.aes(k, in0.b, ref0);
    ossl.aes(k, in1.b, ref1);
    mismatches += std::memcmp(out0.b, ref0, 16) != 0 || std::memcmp(out1.b, ref1, 16) != 0;
  }
  printf("AES-128: %d random keys x 2 blocks, %d mismatches with OpenSSL\n", kRandomCases, mismatches);
  assert_int_equal(mismatches, 0);
}

void test_cmac_matches_openssl_over_random_keys_and_messages(void**) {
  const OpenSsl ossl;
  std::mt19937_64 rng(21);
  int mismatches = 0, short_mismatches = 0;
  for (int n = 0; n < kRandomCases; ++n) {
    Key k;
    for (uint8_t& b : k.b) b = static_cast<uint8_t>(rng());
    const size_t len = static_cast<size_t>(n % 81);  // 0..80 bytes: empty, partial, whole, 5 blocks
    std::vector<uint8_t> msg(len + 1);
    for (uint8_t& b : msg) b = static_cast<uint8_t>(rng());
    Cmac cmac;
    cmac.configure(k);
    Block t;
    cmac.tag(msg.data(), len, &t);
    uint8_t ref[16];
    ossl.cmac(k, msg.data(), len, ref);
    mismatches += std::memcmp(t.b, ref, 16) != 0;
    if (len <= 16) {  // the per-frame path, in both lanes
      Block a, b;
      cmac.tag2_short(msg.data(), len, msg.data(), len, &a, &b);
      short_mismatches += std::memcmp(a.b, ref, 16) != 0 || std::memcmp(b.b, ref, 16) != 0;
    }
  }
  printf(
      "AES-128-CMAC: %d random keys and messages (0..80 bytes), %d mismatches with OpenSSL, %d on the "
      "one-block path\n",
      kRandomCases, mismatches, short_mismatches);
  assert_int_equal(mismatches, 0);
  assert_int_equal(short_mismatches, 0);
}

// The frame path: the first 24 bits of the CMAC of two 13-byte SecOC inputs in one AES call.
void test_the_frame_path_matches_openssl_over_random_keys_and_inputs(void**) {
  const OpenSsl ossl;
  std::mt19937_64 rng(22);
  int mismatches = 0;
  for (int n = 0; n < kRandomCases; ++n) {
    Key k;
    for (uint8_t& b : k.b) b = static_cast<uint8_t>(rng());
    uint8_t m0[13], m1[13];
    for (uint8_t& b : m0) b = static_cast<uint8_t>(rng());
    for (uint8_t& b : m1) b = static_cast<uint8_t>(rng());
    Cmac cmac;
    cmac.configure(k);
    uint32_t t0 = 0, t1 = 0;
    cmac.tag2_13_first24(m0, m1, &t0, &t1);
    uint8_t r0[16], r1[16];
    ossl.cmac(k, m0, 13, r0);
    ossl.cmac(k, m1, 13, r1);
    const uint32_t w0 = (uint32_t{r0[0]} << 16) | (uint32_t{r0[1]} << 8) | r0[2];
    const uint32_t w1 = (uint32_t{r1[0]} << 16) | (uint32_t{r1[1]} << 8) | r1[2];
    mismatches += t0 != w0 || t1 != w1;
  }
  printf("SecOC frame path: %d random keys x 2 inputs of 13 bytes, %d mismatches with OpenSSL (24-bit MAC)\n",
         kRandomCases, mismatches);
  assert_int_equal(mismatches, 0);
}

void test_reset_forgets_the_key(void**) {
  Cmac a, b;
  const Key k = key_of("2b7e151628aed2a6abf7158809cf4f3c");
  a.configure(k);
  a.reset();
  b.configure(Key{});
  b.reset();
  Block ta, tb;
  const uint8_t msg[3] = {1, 2, 3};
  a.tag(msg, 3, &ta);
  b.tag(msg, 3, &tb);
  assert_memory_equal(ta.b, tb.b, 16);  // nothing of k is left
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_aes_fips197_c1),
      cmocka_unit_test(test_cmac_rfc4493_vectors),
      cmocka_unit_test(test_aes_matches_openssl_over_random_keys_and_blocks),
      cmocka_unit_test(test_cmac_matches_openssl_over_random_keys_and_messages),
      cmocka_unit_test(test_the_frame_path_matches_openssl_over_random_keys_and_inputs),
      cmocka_unit_test(test_reset_forgets_the_key),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
