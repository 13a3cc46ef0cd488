// dlopen of the SUMO modules (host_sim/sumo/sumo_library.hpp).
#include "host_sim/sumo/sumo_library.hpp"

#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <climits>

namespace hlad::sim {
namespace {

std::string exe_dir() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = '\0';
  const std::string p(buf);
  const size_t slash = p.rfind('/');
  return slash == std::string::npos ? "." : p.substr(0, slash);
}

}  // namespace

std::string sumo_module_path(SumoLink link) {
  const char* name = link == SumoLink::kInProcess ? "libhlad_sumo_inproc.so" : "libhlad_sumo_traci.so";
  return exe_dir() + "/../lib/" + name;
}

std::unique_ptr<SumoApi> open_sumo(SumoLink link, std::string* err) {
  const std::string path = sumo_module_path(link);
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    *err = path + ": missing (it is built with hlad-sim: make build)";
    return nullptr;
  }
  // RTLD_LOCAL: libsumocpp and libtracicpp define the same types; neither leaks into the other.
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = ::dlerror();
    *err = std::string("SUMO is not installed or incomplete (") + (why != nullptr ? why : "dlopen failed") +
           "); install the Debian packages sumo and sumo-tools (make deps)";
    return nullptr;
  }
  auto create = reinterpret_cast<SumoApiFactory>(::dlsym(handle, kSumoApiFactory));
  if (create == nullptr) {
    *err = path + ": no " + kSumoApiFactory + " (a stale build: make build)";
    return nullptr;
  }
  return std::unique_ptr<SumoApi>(create());
}

}  // namespace hlad::sim
