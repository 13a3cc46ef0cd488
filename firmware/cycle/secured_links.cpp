#include "firmware/cycle/secured_links.hpp"

#include "hlad/can_codec.hpp"
#include "hlad/params.hpp"

namespace hlad::ecu {

namespace {

static_assert(params::kSecoc.freshness_window >= 1.0 && params::kSecoc.freshness_window <= 255.0,
              "the window must fit the 8-bit truncated freshness value");

// Both ends provisioned together start from the sender's epoch 0 (docs/security.md).
secoc::RxParams two_channels(const secoc::Cmac* key, secoc::Channel first, secoc::Channel second) {
  secoc::RxParams p{};
  p.cmac = key;
  p.channels[0] = first;
  p.channels[1] = second;
  p.channel_count = 2;
  p.window = static_cast<uint16_t>(params::kSecoc.freshness_window);
  p.known_freshness = 0U;
  return p;
}

}  // namespace

secoc::RxParams command_receiver(const secoc::Cmac* key) {
  return two_channels(key, secoc::Channel{can::EcuSteeringCmd::kId, can::EcuSteeringCmd::kDataId},
                      secoc::Channel{can::EcuAccelCmd::kId, can::EcuAccelCmd::kDataId});
}

secoc::RxParams status_receiver(const secoc::Cmac* key) {
  return two_channels(key, secoc::Channel{can::VehSteerStatus::kId, can::VehSteerStatus::kDataId},
                      secoc::Channel{can::VehPowertrainStatus::kId, can::VehPowertrainStatus::kDataId});
}

}  // namespace hlad::ecu
