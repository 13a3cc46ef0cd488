#include "host_sim/loop/parse.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace hlad::sim {
namespace {

// strtod/strtol skip leading blanks; a number here starts with its first character.
bool starts_like_a_number(const std::string& text) {
  return !text.empty() && !std::isspace(static_cast<unsigned char>(text[0]));
}

}  // namespace

bool parse_double(const std::string& text, double* out) {
  if (!starts_like_a_number(text)) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool parse_int(const std::string& text, int* out) {
  if (!starts_like_a_number(text)) return false;
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || errno == ERANGE || v < -1000000000L || v > 1000000000L) {
    return false;
  }
  *out = static_cast<int>(v);
  return true;
}

}  // namespace hlad::sim
