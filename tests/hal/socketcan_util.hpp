// Helpers shared by the SocketCAN tests: wait for a frame with poll(), a raw socket for injection.
#pragma once

#include <poll.h>

#include "hal/socketcan/socketcan.hpp"

namespace hlad::test {

// receive() with a bounded wait: kEmpty after timeout_ms without a frame.
inline hal::CanStatus receive_wait(hal::SocketCanPort& port, hal::CanFrame* frame, int timeout_ms) {
  for (int i = 0; i < 1000; ++i) {
    const hal::CanStatus st = port.receive(frame);
    if (st != hal::CanStatus::kEmpty) return st;
    pollfd p{port.fd(), POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return port.receive(frame);
  }
  return hal::CanStatus::kEmpty;
}

}  // namespace hlad::test
