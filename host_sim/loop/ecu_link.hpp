// The ECU as the closed loop reaches it: only through CAN frames. The embedded default runs the
// firmware cycle in this process on the loopback bus; HIL runs hlad-ecu as a separate process
// over SocketCAN.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hal/can.hpp"
#include "host_sim/loop/scenario.hpp"

namespace hlad::sim {

class EcuLink {
 public:
  virtual ~EcuLink() = default;
  // Prepare the ECU for a run of `model`; false with a message on failure.
  virtual bool start(const std::string& model, std::string* err) = 0;
  // A frame from the plant onto the bus.
  virtual bool send(const hal::CanFrame& f) = 0;
  // Run ECU cycle k at now_us (after this cycle's plant frames were sent) and collect the
  // frames the ECU sent in it. False if the ECU did not answer (HIL: counted as a missed cycle).
  virtual bool cycle(uint32_t k, uint64_t now_us, std::vector<hal::CanFrame>* from_ecu) = 0;
  virtual void stop() = 0;
  virtual std::string iface() const = 0;      // name used in can.log
  virtual std::string transport() const = 0;  // "loopback" | "socketcan:vcan0 (lock-step)" ...
};

// The embedded default: hlad::ecu::Ecu on an in-process loopback bus.
std::unique_ptr<EcuLink> make_embedded_link();
// The same for one scene: the model's shipped set, with keep_right on where the scene drives the
// keep-right rule (keeps_right, scenario.hpp); nullptr for a model that does not exist.
std::unique_ptr<EcuLink> make_scene_link(ScenarioSet set, const std::string& model);
// HIL: spawn `ecu_path --can iface [--sync] --model M` and talk to it over SocketCAN.
std::unique_ptr<EcuLink> make_hil_link(const std::string& iface, const std::string& ecu_path, bool realtime);

}  // namespace hlad::sim
