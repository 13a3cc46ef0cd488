// Whole-file reads for tests that watch a child process through the file its stderr goes to.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <string>

namespace hlad::test {

// The file's contents; empty when it cannot be opened (the child has not created it yet).
inline std::string read_text(const std::string& path) {
  std::string text;
  FILE* f = std::fopen(path.c_str(), "r");
  if (f == nullptr) return text;
  char buf[1024];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  std::fclose(f);
  return text;
}

// read_text, then removes the file: each run's file is read once.
inline std::string take_text(const std::string& path) {
  std::string text = read_text(path);
  unlink(path.c_str());
  return text;
}

}  // namespace hlad::test
