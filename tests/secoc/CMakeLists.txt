# firmware/secoc: AES-128 and CMAC against the FIPS-197, RFC 4493 / SP 800-38B vectors and against
# OpenSSL (libssl-dev, host only) over random keys and messages; the frame layout; the freshness
# window, replay, forgery and resynchronisation; the key slot.
find_package(OpenSSL REQUIRED)
hlad_add_test(test_aes_cmac SOURCES test_aes_cmac.cpp LIBS hlad_firmware OpenSSL::Crypto LABELS secoc)
hlad_add_test(test_secoc SOURCES test_secoc.cpp LIBS hlad_firmware LABELS secoc)
