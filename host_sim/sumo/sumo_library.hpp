// Loads one of the two SUMO modules (host_sim/sumo/sumo_api.hpp) at run time: in-process
// (libhlad_sumo_inproc.so, which needs libsumocpp) or TraCI (libhlad_sumo_traci.so, libtracicpp).
// The modules live in lib/ beside the executable's bin/ (build/lib/ for build/bin/hlad-sim).
#pragma once

#include <memory>
#include <string>

#include "host_sim/sumo/sumo_api.hpp"

namespace hlad::sim {

enum class SumoLink { kInProcess, kTraci };

// A fresh SumoApi, or nullptr with *err naming the cause: the module missing (a build problem)
// or SUMO's library missing ("SUMO is not installed ...", with the loader's message). The module
// stays loaded for the life of the process.
std::unique_ptr<SumoApi> open_sumo(SumoLink link, std::string* err);

// The module's file for a link (for messages and tests).
std::string sumo_module_path(SumoLink link);

}  // namespace hlad::sim
