// Linux SocketCAN backend (host only): one CAN_RAW socket, non-blocking, kernel acceptance
// filters (CAN_RAW_FILTER), error frames (CAN_RAW_ERR_FILTER) folded into bus_state() and the
// counters, kernel receive time stamps (SO_TIMESTAMP, CLOCK_REALTIME microseconds) and the
// kernel's drop count (SO_RXQ_OVFL) as rx_overflows (the kernel reports it with the next frame
// queued after the drops). rx_filtered counts only what slips past the kernel filter (none).
// No heap; the socket is the only resource.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hal/can.hpp"

namespace hlad::hal {

class SocketCanPort final : public CanPort {
 public:
  SocketCanPort() = default;
  ~SocketCanPort();
  SocketCanPort(const SocketCanPort&) = delete;
  SocketCanPort& operator=(const SocketCanPort&) = delete;

  // Opens and binds ifname. On failure returns kInvalid (bad name) or kIoError and writes a
  // message for a person into err (n bytes, may be nullptr), e.g.
  //   "vcan0: no such CAN interface (ip link add dev vcan0 type vcan)"
  //   "vcan0: CAN interface is down (ip link set up vcan0)"
  //   "this kernel has no CAN support (socket(AF_CAN) failed: Address family not supported ...)"
  CanStatus open(const char* ifname, char* err, size_t n);
  void close();
  bool is_open() const { return fd_ >= 0; }
  int fd() const { return fd_; }  // for poll()/select() in a real-time loop

  CanStatus send(const CanFrame& frame) override;
  // Error frames are consumed here (they update bus_state and bus_errors) and never returned.
  CanStatus receive(CanFrame* frame) override;
  // Standard data frames only: IDE and RTR are always in the kernel mask.
  CanStatus set_filters(const CanFilter* filters, int count) override;
  BusState bus_state() const override { return state_; }
  CanCounters counters() const override { return counters_; }

 private:
  void on_error_frame(uint32_t can_id, const uint8_t* data);

  int fd_ = -1;
  char ifname_[16] = {};
  BusState state_ = BusState::kErrorActive;
  CanCounters counters_ = {};
};

}  // namespace hlad::hal
