// THE TEST KEY. Public (it is in this repository), so it authenticates nothing: the simulator,
// the tests, hlad-ecu's default and the QEMU image use it. Never provision it in a vehicle; the
// production image's key slot is blank (erased flash) and `make image` checks that these bytes
// are not in it. Its bytes spell "hlad TEST KEY 00" so that a dump shows what it is.
#pragma once

#include "firmware/secoc/key_slot.hpp"

namespace hlad::secoc::testing {

inline constexpr Key kTestKey = {
    {'h', 'l', 'a', 'd', ' ', 'T', 'E', 'S', 'T', ' ', 'K', 'E', 'Y', ' ', '0', '0'}};
inline constexpr KeySlot kTestSlot = make_slot(kTestKey, 0U);

}  // namespace hlad::secoc::testing
