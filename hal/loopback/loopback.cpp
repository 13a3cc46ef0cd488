#include "hal/loopback/loopback.hpp"

namespace hlad::hal {

namespace loopback_detail {

bool frame_valid(const CanFrame& frame) {
  return frame.dlc <= kCanMaxDlc && (frame.id & ~kCanStdIdMask) == 0U;
}

bool filters_accept(const CanFilter* filters, int count, uint32_t id) {
  if (count == 0) return true;  // no filters: accept all (hal/can.hpp)
  for (int i = 0; i < count && i < kCanMaxFilters; ++i) {
    if ((id & filters[i].mask) == (filters[i].id & filters[i].mask)) return true;
  }
  return false;
}

}  // namespace loopback_detail

// Compiled once here so the default bus is checked under the core flags on host and arm.
template class BasicLoopbackBus<8, 64>;

}  // namespace hlad::hal
