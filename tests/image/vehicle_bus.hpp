// The plant's CAN side in the qemu image: publishes the DBC's vehicle frames at their cycle times
// (COUNTER + CHECKSUM; the actuator status authenticated with the test key) from the plant's
// state through the simulator's frame builder (host_sim/loop/vehicle_frames.hpp, float), and
// takes the ECU's commands after their E2E check (checksum, counter +1 mod 16, 50 ms timeout) and
// their SecOC verification, like the vehicle's actuator gateways would.
#pragma once

#include <cstdint>

#include "hal/can.hpp"
#include "host_sim/loop/vehicle_frames.hpp"
#include "tests/image/plant.hpp"

namespace hlad::target::qemu {

inline constexpr uint8_t kTrackIdV2 = 2;  // the paper's vehicle numbers, as host_sim uses them
inline constexpr uint8_t kTrackIdV3 = 3;

struct Commands {
  float steer = 0.0f;  // rad, applied when active and fresh
  float accel = 0.0f;  // m/s^2
  bool steer_active = false;
  bool accel_active = false;
  uint8_t mode = 0;  // ECU_Status
  int8_t decision = 0;
  uint8_t lc_state = 0;
  uint16_t fault_bits = 0;
  uint32_t kappa_raw = 0;  // ECU_Status kappa_ego, Q16 raw
  uint32_t accepted = 0;
  uint32_t rejected = 0;  // checksum, SecOC, counter or length errors
  uint32_t timeouts = 0;
};

class VehicleBus {
 public:
  explicit VehicleBus(hal::CanPort* port);
  // The frames due in 10 ms cycle k (period P ms: due when 10 k % P == 0).
  void publish(uint32_t cycle, const Plant& plant);
  // Reads every pending ECU frame (bounded) and supervises the command timeouts at now_us.
  void receive(uint64_t now_us);
  const Commands& commands() const { return cmd_; }
  uint32_t tx_refused() const { return tx_refused_; }

 private:
  bool check(int slot, const hal::CanFrame& f, uint64_t now_us);

  hal::CanPort* port_;
  sim::VehicleFrameBuilder frames_;
  secoc::Cmac cmac_;
  secoc::Receiver secoc_;
  uint32_t tx_refused_ = 0;
  Commands cmd_;
  int last_counter_[3] = {-1, -1, -1};
  uint64_t last_ok_us_[3] = {};
};

}  // namespace hlad::target::qemu
