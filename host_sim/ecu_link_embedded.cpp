// The embedded default: the firmware's ECU cycle (hlad::ecu::Ecu) in this process, on its own
// endpoint of an in-process loopback bus; the simulator holds the other endpoint. Lock-stepped:
// the plant's frames of cycle k are on the bus before Ecu::step(k), whose frames the simulator
// collects before it integrates. Deterministic: no clock, no threads, bus time = simulation time.
#include <cstring>
#include <memory>

#include "firmware/cycle/ecu.hpp"
#include "hal/loopback/loopback.hpp"
#include "host_sim/simulation.hpp"

namespace hlad::sim {
namespace {

class EmbeddedLink final : public EcuLink {
 public:
  EmbeddedLink() : bus_(std::make_unique<hal::LoopbackBus>()), ecu_(std::make_unique<ecu::Ecu>()) {
    sim_ = bus_->open();
    ecu_port_ = bus_->open();
  }

  bool start(const std::string& model, std::string* err) override {
    for (int i = 0; i < params::kModelCount; ++i) {
      if (model == params::kModels[i]->name) {
        ecu_->configure(*ecu::kConfigs[i]);
        ecu_->reset();
        if (ecu::Ecu::install_filters(*ecu_port_) != hal::CanStatus::kOk) {
          *err = "loopback: the ECU's acceptance filters were refused";
          return false;
        }
        return true;
      }
    }
    *err = "--model " + model + ": no such parameter set";
    return false;
  }

  bool send(const hal::CanFrame& f) override { return sim_->send(f) == hal::CanStatus::kOk; }

  bool cycle(uint32_t /*k*/, uint64_t now_us, std::vector<hal::CanFrame>* out) override {
    bus_->set_time_us(now_us);
    ecu_->step(*ecu_port_, now_us);
    hal::CanFrame f;
    while (sim_->receive(&f) == hal::CanStatus::kOk) out->push_back(f);
    return true;
  }

  void stop() override {}
  std::string iface() const override { return "sim0"; }
  std::string transport() const override { return "loopback"; }

 private:
  std::unique_ptr<hal::LoopbackBus> bus_;
  std::unique_ptr<ecu::Ecu> ecu_;
  hal::LoopbackBus::Endpoint* sim_ = nullptr;
  hal::LoopbackBus::Endpoint* ecu_port_ = nullptr;
};

}  // namespace

std::unique_ptr<EcuLink> make_embedded_link() { return std::make_unique<EmbeddedLink>(); }

}  // namespace hlad::sim
