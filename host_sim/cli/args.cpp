#include "host_sim/cli/args.hpp"

#include <cstdio>
#include <cstring>

namespace hlad::sim::cli {
namespace {

std::string text_of(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

}  // namespace

bool is_help(const char* arg) {
  return std::strcmp(arg, "--help") == 0 || std::strcmp(arg, "-h") == 0;
}

bool take_value(int argc, const char* const* argv, int* i, std::string* out, std::string* err) {
  if (*i + 1 >= argc) {
    *err = std::string(argv[*i]) + " needs a value";
    return false;
  }
  *out = argv[++*i];
  return true;
}

bool number_flag(const std::string& flag, const std::string& text, double lo, double hi, double* out,
                 std::string* err, const std::string& range) {
  double v = 0.0;
  if (parse_double(text, &v) && v >= lo && v <= hi) {
    *out = v;
    return true;
  }
  const std::string interval =
      range.empty() ? "a number in [" + text_of(lo) + ", " + text_of(hi) + "]" : range;
  *err = flag + " must be " + interval + " (got '" + text + "')";
  return false;
}

bool number_flag(const std::string& flag, const std::string& text, int lo, int hi, int* out,
                 std::string* err) {
  int v = 0;
  if (parse_int(text, &v) && v >= lo && v <= hi) {
    *out = v;
    return true;
  }
  *err = flag + " must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + " (got '" +
         text + "')";
  return false;
}

int usage_error(const char* cmd, const std::string& message) {
  std::fprintf(stderr, "hlad-sim %s: %s\n", cmd, message.c_str());
  return kUsage;
}

}  // namespace hlad::sim::cli
