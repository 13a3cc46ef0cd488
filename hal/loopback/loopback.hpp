// In-process loopback CAN bus: several endpoints on one simulated bus, used by the tests and by
// the simulator's embedded default. A frame sent by one endpoint is delivered, at once and in
// endpoint order, to every other open endpoint whose acceptance filters take it (the sender does
// not see its own frame, like CAN_RAW's default). Each endpoint has a static RX ring; a full ring
// drops the new frame and counts it. Time stamps are the bus time the owner sets (simulation
// time, microseconds). Capacities are template constants; no heap, every loop bounded.
#pragma once

#include <cstdint>

#include "hal/can.hpp"

namespace hlad::hal {

namespace loopback_detail {
// Shared by every instantiation (hal/loopback/loopback.cpp).
bool frame_valid(const CanFrame& frame);
bool filters_accept(const CanFilter* filters, int count, uint32_t id);
}  // namespace loopback_detail

template <int kEndpoints, int kDepth>
class BasicLoopbackBus {
  static_assert(kEndpoints >= 2 && kEndpoints <= 32, "a bus needs 2..32 endpoints");
  static_assert(kDepth >= 1 && kDepth <= 4096, "RX ring depth 1..4096 frames");

 public:
  static constexpr int kMaxEndpoints = kEndpoints;
  static constexpr int kRxDepth = kDepth;

  class Endpoint final : public CanPort {
   public:
    CanStatus send(const CanFrame& frame) override {
      if (!loopback_detail::frame_valid(frame)) return CanStatus::kInvalid;
      bus_->deliver(index_, frame);
      ++counters_.tx_frames;
      return CanStatus::kOk;
    }

    CanStatus receive(CanFrame* frame) override {
      if (frame == nullptr) return CanStatus::kInvalid;
      if (count_ == 0) return CanStatus::kEmpty;
      *frame = ring_[head_];
      head_ = (head_ + 1) % kDepth;
      --count_;
      return CanStatus::kOk;
    }

    CanStatus set_filters(const CanFilter* filters, int count) override {
      if (count < 0 || count > kCanMaxFilters || (count > 0 && filters == nullptr)) {
        return CanStatus::kInvalid;
      }
      for (int i = 0; i < count; ++i) filters_[i] = filters[i];
      filter_count_ = count;
      return CanStatus::kOk;
    }

    // The loopback bus has no electrical layer: it never leaves error-active.
    BusState bus_state() const override { return BusState::kErrorActive; }
    CanCounters counters() const override { return counters_; }

    int index() const { return index_; }
    int pending() const { return count_; }

   private:
    friend class BasicLoopbackBus;
    Endpoint() = default;

    // Called by the bus for every frame another endpoint sent.
    void offer(const CanFrame& frame, uint64_t time_us) {
      if (!loopback_detail::filters_accept(filters_, filter_count_, frame.id)) {
        ++counters_.rx_filtered;
        return;
      }
      if (count_ == kDepth) {  // drop the newest, keep what is queued (FIFO semantics)
        ++counters_.rx_overflows;
        return;
      }
      CanFrame& slot = ring_[(head_ + count_) % kDepth];
      slot = frame;
      slot.timestamp_us = time_us;
      ++count_;
      ++counters_.rx_frames;
    }

    BasicLoopbackBus* bus_ = nullptr;
    int index_ = -1;
    bool open_ = false;
    CanFrame ring_[static_cast<unsigned>(kDepth)] = {};
    int head_ = 0;
    int count_ = 0;
    CanFilter filters_[kCanMaxFilters] = {};
    int filter_count_ = 0;
    CanCounters counters_ = {};
  };

  BasicLoopbackBus() {
    for (int i = 0; i < kEndpoints; ++i) {
      endpoints_[i].bus_ = this;
      endpoints_[i].index_ = i;
    }
  }
  BasicLoopbackBus(const BasicLoopbackBus&) = delete;
  BasicLoopbackBus& operator=(const BasicLoopbackBus&) = delete;

  // The next free endpoint, or nullptr when all kEndpoints are taken. Delivery order is the
  // order of opening (endpoint index).
  Endpoint* open() {
    for (int i = 0; i < kEndpoints; ++i) {
      if (!endpoints_[i].open_) {
        endpoints_[i].open_ = true;
        return &endpoints_[i];
      }
    }
    return nullptr;
  }

  // Bus time (simulation time) stamped on every frame delivered from now on.
  void set_time_us(uint64_t t_us) { time_us_ = t_us; }
  uint64_t time_us() const { return time_us_; }
  // Frames carried by the bus since construction (one per successful send).
  uint32_t frames_on_bus() const { return frames_on_bus_; }

 private:
  void deliver(int from, const CanFrame& frame) {
    for (int i = 0; i < kEndpoints; ++i) {
      if (i != from && endpoints_[i].open_) endpoints_[i].offer(frame, time_us_);
    }
    ++frames_on_bus_;
  }

  Endpoint endpoints_[static_cast<unsigned>(kEndpoints)];
  uint64_t time_us_ = 0;
  uint32_t frames_on_bus_ = 0;
};

// The default size: 8 endpoints, 64 frames per endpoint (a 10 ms cycle's worth of the DBC's
// frames several times over).
using LoopbackBus = BasicLoopbackBus<8, 64>;
extern template class BasicLoopbackBus<8, 64>;

}  // namespace hlad::hal
