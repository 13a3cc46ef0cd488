#include "host_sim/loop/ecu_link_embedded.hpp"

#include "firmware/secoc/test_key.hpp"

namespace hlad::sim {

EmbeddedLink::EmbeddedLink()
    : bus_(std::make_unique<hal::LoopbackBus>()), ecu_(std::make_unique<ecu::Ecu>()) {
  sim_ = bus_->open();
  ecu_port_ = bus_->open();
}

EmbeddedLink::EmbeddedLink(const ecu::Config& c) : EmbeddedLink() {
  fixed_config_ = c;
}

bool EmbeddedLink::start(const std::string& model, std::string* err) {
  const ecu::Config* config = fixed_config_ ? &*fixed_config_ : nullptr;
  for (int i = 0; config == nullptr && i < params::kModelCount; ++i) {
    if (model == params::kModels[i]->name) config = ecu::kConfigs[i];
  }
  if (config == nullptr) {
    *err = "--model " + model + ": no such parameter set";
    return false;
  }
  ecu_->configure(*config);
  (void)ecu_->provision(secoc::testing::kTestSlot);  // the simulator's ECU: the test key
  ecu_->reset();
  if (ecu::Ecu::install_filters(*ecu_port_) != hal::CanStatus::kOk) {
    *err = "loopback: the ECU's acceptance filters were refused";
    return false;
  }
  return true;
}

bool EmbeddedLink::send(const hal::CanFrame& f) {
  return sim_->send(f) == hal::CanStatus::kOk;
}

bool EmbeddedLink::cycle(uint32_t /*k*/, uint64_t now_us, std::vector<hal::CanFrame>* out) {
  bus_->set_time_us(now_us);
  ecu_->step(*ecu_port_, now_us);
  hal::CanFrame f;
  while (sim_->receive(&f) == hal::CanStatus::kOk) out->push_back(f);
  return true;
}

std::string EmbeddedLink::transport() const {
  return fixed_config_ ? "loopback (run-time parameter set)" : "loopback";
}

std::unique_ptr<EcuLink> make_embedded_link() {
  return std::make_unique<EmbeddedLink>();
}

std::unique_ptr<EcuLink> make_scene_link(ScenarioSet set, const std::string& model) {
  if (!keeps_right(set)) return make_embedded_link();
  for (int i = 0; i < params::kModelCount; ++i) {
    if (model == params::kModels[i]->name) {
      ecu::Config c = *ecu::kConfigs[i];
      c.decision.keep_right = true;
      return std::make_unique<EmbeddedLink>(c);
    }
  }
  return nullptr;
}

}  // namespace hlad::sim
