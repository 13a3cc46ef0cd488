// The embedded default: the firmware's ECU cycle (hlad::ecu::Ecu) in this process, on its own
// endpoint of an in-process loopback bus; the simulator holds the other endpoint. Lock-stepped:
// the plant's frames of cycle k are on the bus before Ecu::step(k), whose frames the simulator
// collects before it integrates. Deterministic: no clock, no threads, bus time = simulation time.
// One class for `run`/`tables` (a shipped model by name), the calibration (a Config built at run
// time) and `drive` (which also reads the ECU's status for the dashboard).
#pragma once

#include <memory>
#include <optional>

#include "firmware/cycle/ecu.hpp"
#include "hal/loopback/loopback.hpp"
#include "host_sim/loop/ecu_link.hpp"

namespace hlad::sim {

class EmbeddedLink final : public EcuLink {
 public:
  EmbeddedLink();                               // start(model) picks the shipped parameter set
  explicit EmbeddedLink(const ecu::Config& c);  // start() uses this set whatever the name

  bool start(const std::string& model, std::string* err) override;
  bool send(const hal::CanFrame& f) override;
  bool cycle(uint32_t k, uint64_t now_us, std::vector<hal::CanFrame>* out) override;
  void stop() override {}
  std::string iface() const override { return "sim0"; }
  std::string transport() const override;

  // The ECU's diagnostics after the last cycle (what the CAN status frame does not carry).
  const ecu::Status& ecu_status() const { return ecu_->status(); }

 private:
  std::optional<ecu::Config> fixed_config_;
  std::unique_ptr<hal::LoopbackBus> bus_;
  std::unique_ptr<ecu::Ecu> ecu_;
  hal::LoopbackBus::Endpoint* sim_ = nullptr;
  hal::LoopbackBus::Endpoint* ecu_port_ = nullptr;
};

}  // namespace hlad::sim
