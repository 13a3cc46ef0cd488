// What every hlad-sim subcommand parses its flags with. A usage error is one line on stderr,
// "hlad-sim CMD: what is wrong", naming the flag and the value, and exit status 2.
#pragma once

#include <string>

#include "host_sim/loop/parse.hpp"

namespace hlad::sim::cli {

inline constexpr int kUsage = 2;

using sim::parse_double;
using sim::parse_int;

bool is_help(const char* arg);  // --help or -h

// The value after flag argv[*i] (advances *i); false with "FLAG needs a value" in *err.
bool take_value(int argc, const char* const* argv, int* i, std::string* out, std::string* err);

// FLAG's value as a number in [lo, hi] (an integer for number_flag(int*)); false with
// "FLAG must be a number in [lo, hi] (got 'TEXT')" in *err, or `range` in place of the interval
// when given (e.g. "in (0, 3600] s").
bool number_flag(const std::string& flag, const std::string& text, double lo, double hi, double* out,
                 std::string* err, const std::string& range = "");
bool number_flag(const std::string& flag, const std::string& text, int lo, int hi, int* out,
                 std::string* err);

// Prints "hlad-sim CMD: MESSAGE" on stderr and returns kUsage.
int usage_error(const char* cmd, const std::string& message);

}  // namespace hlad::sim::cli
