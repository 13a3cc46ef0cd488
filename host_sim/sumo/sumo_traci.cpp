// The module libhlad_sumo_traci.so: the TraCI client (libtracicpp) of a SUMO server.
#include <libsumo/libtraci.h>

#include "host_sim/sumo/sumo_backend.hpp"

namespace {

struct TraciClient {
  using Simulation = libtraci::Simulation;
  using Vehicle = libtraci::Vehicle;
  using Lane = libtraci::Lane;
  using Edge = libtraci::Edge;
  static constexpr bool kTraci = true;
};

}  // namespace

extern "C" hlad::sim::SumoApi* hlad_sumo_api_create() {
  return new hlad::sim::SumoBackend<TraciClient>();
}
