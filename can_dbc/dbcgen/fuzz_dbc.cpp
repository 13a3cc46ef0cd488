// libFuzzer entry for the DBC parser and checker: any bytes must give a clean accept/reject,
// never a crash, a hang or undefined behaviour. Build: cmake -DHLAD_FUZZ=ON with clang
// (target hlad-fuzz-dbc), run: build/bin/hlad-fuzz-dbc -max_total_time=60 can_dbc/ tests/can_dbc/bad/
#include <cstddef>
#include <cstdint>
#include <string>

#include "can_dbc/dbcgen/dbc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  hlad::dbc::Database db;
  hlad::dbc::Error err;
  if (hlad::dbc::parse_dbc(text, "fuzz.dbc", &db, &err)) hlad::dbc::check_dbc(&db, &err);
  return 0;
}
