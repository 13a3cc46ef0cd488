// The CAN interface the core knows: classic CAN frames, non-blocking send and receive that
// return a status value, acceptance filters, bus state and counters. Backends: hal/loopback
// (in-process bus), hal/socketcan (Linux), hal/bxcan (STM32F4-class MCU peripheral).
#pragma once

#include <cstdint>

namespace hlad::hal {

inline constexpr uint8_t kCanMaxDlc = 8;
inline constexpr uint32_t kCanStdIdMask = 0x7FFU;

struct CanFrame {
  uint32_t id = 0;  // 11-bit standard identifier
  uint8_t dlc = 0;  // 0..8
  uint8_t data[kCanMaxDlc] = {};
  uint64_t timestamp_us = 0;  // receive time stamp (backend's clock), 0 when unknown
};

enum class CanStatus : int8_t {
  kOk = 0,
  kEmpty = 1,     // receive: no frame pending
  kFull = 2,      // send: no free mailbox / queue slot (frame dropped, counted)
  kBusOff = -1,   // controller is bus-off
  kInvalid = -2,  // bad argument (dlc > 8, id > 11 bits, too many filters)
  kIoError = -3,  // backend failure (socket error, interface down)
};

enum class BusState : uint8_t { kErrorActive, kErrorPassive, kBusOff };

// A frame is accepted when (frame.id & mask) == (id & mask) for any filter; no filters: accept all.
struct CanFilter {
  uint32_t id;
  uint32_t mask;
};
inline constexpr int kCanMaxFilters = 16;

struct CanCounters {
  uint32_t tx_frames = 0;
  uint32_t rx_frames = 0;
  uint32_t tx_dropped = 0;    // send refused: queue or mailboxes full
  uint32_t rx_overflows = 0;  // received but lost: RX ring full
  uint32_t rx_filtered = 0;   // rejected by the acceptance filters (software backends)
  uint32_t bus_errors = 0;    // error frames / error interrupts seen
};

// Implemented by each backend. No virtual destructor on purpose: it would pull operator delete
// (and the heap) into the ECU image; ports are never deleted through this interface.
class CanPort {
 public:
  virtual CanStatus send(const CanFrame& frame) = 0;
  virtual CanStatus receive(CanFrame* frame) = 0;
  virtual CanStatus set_filters(const CanFilter* filters, int count) = 0;
  virtual BusState bus_state() const = 0;
  virtual CanCounters counters() const = 0;

 protected:
  CanPort() = default;
  CanPort(const CanPort&) = default;
  CanPort& operator=(const CanPort&) = default;
  ~CanPort() = default;
};

}  // namespace hlad::hal
