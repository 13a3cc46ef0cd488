// hlad-sim version: the build's version and the parameter sets it carries.
#include <cstdio>

#include "hlad/params.hpp"

namespace hlad::sim {

int cmd_version(int /*argc*/, char** /*argv*/) {
  std::printf("hlad-sim 0.1.0\nmodels:");
  for (const auto* m : params::kModels) std::printf(" %s", m->name);
  std::printf("\n");
  return 0;
}

}  // namespace hlad::sim
