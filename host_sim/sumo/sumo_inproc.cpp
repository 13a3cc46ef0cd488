// The module libhlad_sumo_inproc.so: SUMO in this process (libsumocpp), one simulation per process.
#include <libsumo/libsumo.h>

#include "host_sim/sumo/sumo_backend.hpp"

namespace {

struct InProcess {
  using Simulation = libsumo::Simulation;
  using Vehicle = libsumo::Vehicle;
  using Lane = libsumo::Lane;
  using Edge = libsumo::Edge;
  static constexpr bool kTraci = false;
};

}  // namespace

extern "C" hlad::sim::SumoApi* hlad_sumo_api_create() {
  return new hlad::sim::SumoBackend<InProcess>();
}
