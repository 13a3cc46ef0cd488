// One closed-loop run of a scenario: the plant (1 ms RK4), the sensors and the actuator side on
// one side of a CAN bus, the ECU on the other, lock-stepped per 10 ms cycle. The ECU is reached
// only through CAN frames, via an EcuLink: the embedded default (the firmware cycle in this
// process on the loopback bus) or HIL (hlad-ecu as a separate process over SocketCAN).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hal/can.hpp"
#include "host_sim/metrics.hpp"
#include "host_sim/report_io.hpp"
#include "host_sim/scenario.hpp"

namespace hlad::sim {

class FaultInjector;  // host_sim/faults.hpp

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
  virtual std::string iface() const = 0;     // name used in can.log
  virtual std::string transport() const = 0;  // "loopback" | "socketcan:vcan0 (lock-step)" ...
};

// The embedded default: hlad::ecu::Ecu on an in-process loopback bus.
std::unique_ptr<EcuLink> make_embedded_link();
// HIL: spawn `ecu_path --can iface [--sync] --model M` and talk to it over SocketCAN.
std::unique_ptr<EcuLink> make_hil_link(const std::string& iface, const std::string& ecu_path,
                                       bool realtime);

class Driver;  // host_sim/drive.hpp: a person (or a script) driving V1 or V2

struct RunOptions {
  ScenarioId id;
  double duration_s = kRunDuration;
  std::string out_dir;        // empty: write nothing
  bool write_can_log = true;  // DIR/can.log
  bool progress = false;      // a progress line on stderr
  // hlad-sim drive: a driver steering V1 (driven = 1: its commands replace the ECU's at the host's
  // actuators; the ECU keeps running) or V2 (driven = 2: replaces the competitor's IDM).
  Driver* driver = nullptr;
  int driven = 2;
  // hlad-sim run --fault / make faults: faults on the bus path (host_sim/faults.hpp), or none.
  FaultInjector* faults = nullptr;
};

struct RunResult {
  std::vector<Sample> samples;  // 100 Hz, t = 0 .. duration
  Metrics metrics;
  RunFacts facts;
  std::string error;  // non-empty: the run failed
};

RunResult run_scenario(const RunOptions& opt, EcuLink& link);

// Writes trajectory.csv and metrics.json (and can.log during the run) into opt.out_dir.
bool write_run_files(const RunOptions& opt, const RunResult& r, std::string* err);

}  // namespace hlad::sim
