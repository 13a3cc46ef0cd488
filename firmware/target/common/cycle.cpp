// Bring-up stage: until the ECU cycle (firmware/cycle) lands, a cycle drains the CAN port and
// runs the fixed-point vehicle model's 3 s prediction, so startup, board support, markers and
// the measurement tools can be exercised on a real workload.
#include "firmware/target/common/cycle.hpp"

#include "firmware/vehicle/vehicle_model.hpp"

namespace hlad::target {
namespace {
vehicle::Model g_model;
vehicle::State g_state{MetersPerSecond::from_double(12.0), Radians::zero(),
                       Meters::from_double(-100.0), Meters::from_double(-3.0)};
vehicle::State g_prediction[vehicle::kMaxPredictionSteps];
constexpr int kMaxFramesPerCycle = 32;
}  // namespace

bool cycle_init() { return true; }

void cycle_step(hal::CanPort& port, uint64_t now_us) {
  (void)now_us;
  hal::CanFrame frame;
  for (int i = 0; i < kMaxFramesPerCycle && port.receive(&frame) == hal::CanStatus::kOk; ++i) {
  }
  const vehicle::Control u{MetersPerSecond2::zero(), Radians::zero()};
  (void)g_model.predict(g_state, u, Period::from_double(0.5), 6, g_prediction);
  g_state = g_model.step(g_state, u, Period::from_double(0.01));
}

}  // namespace hlad::target
