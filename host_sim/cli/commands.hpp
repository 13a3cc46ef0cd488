// hlad-sim subcommands: each is `int cmd_NAME(int argc, char** argv)` with argv[0] = NAME, in
// host_sim/cmd_NAME.cpp, and one row in main.cpp's table. Exit codes: 0 ok, 1 failure, 2 usage.
#pragma once

namespace hlad::sim {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);
};

}  // namespace hlad::sim
