// The two authenticated links of the ECU, as SecOC receivers: the commands it sends, verified on
// the actuator side, and the actuators' status, verified by the ECU (firmware/secoc/README.md).
// One definition for the ECU, the simulated actuators and the tests.
#pragma once

#include "firmware/secoc/secoc.hpp"

namespace hlad::ecu {

// ECU_SteeringCmd and ECU_AccelCmd, received by the actuators under key (nullptr: nothing verifies).
secoc::RxParams command_receiver(const secoc::Cmac* key);
// VEH_SteerStatus and VEH_PowertrainStatus, received by the ECU under key.
secoc::RxParams status_receiver(const secoc::Cmac* key);

}  // namespace hlad::ecu
