// Small command-line helpers shared by the hlad-sim subcommands (exit 2 on usage errors).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace hlad::sim::cli {

inline constexpr int kUsage = 2;

// Value of flag argv[*i] (advances *i); prints an error naming the flag when it is missing.
inline bool take_value(int argc, char** argv, int* i, std::string* out) {
  if (*i + 1 >= argc) {
    std::fprintf(stderr, "hlad-sim %s: %s needs a value\n", argv[0], argv[*i]);
    return false;
  }
  *out = argv[++*i];
  return true;
}

inline bool parse_int(const std::string& text, int* out) {
  if (text.empty()) return false;
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (*end != '\0' || v < -1000000 || v > 1000000) return false;
  *out = static_cast<int>(v);
  return true;
}

inline bool is_help(const char* a) { return std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0; }

}  // namespace hlad::sim::cli
