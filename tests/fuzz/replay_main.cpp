// Corpus replay for the normal (gcc) and ASan builds: runs LLVMFuzzerTestOneInput on every file of
// the directories given (the checked-in seed corpus and any crash reproducer), so the fuzz
// harnesses and their invariants run in every `ctest` without libFuzzer. Prints the count.
#include <dirent.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {
bool run_file(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  std::vector<uint8_t> buf;
  uint8_t chunk[4096];
  size_t n = 0;
  while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) buf.insert(buf.end(), chunk, chunk + n);
  std::fclose(f);
  LLVMFuzzerTestOneInput(buf.data(), buf.size());
  return true;
}
}  // namespace

int main(int argc, char** argv) {
  int files = 0;
  for (int i = 1; i < argc; ++i) {
    DIR* d = opendir(argv[i]);
    if (d == nullptr) {
      if (!run_file(argv[i])) {
        std::fprintf(stderr, "replay: %s: cannot open\n", argv[i]);
        return 1;
      }
      ++files;
      continue;
    }
    std::vector<std::string> names;
    while (dirent* e = readdir(d)) {
      if (e->d_name[0] != '.') names.push_back(std::string(argv[i]) + "/" + e->d_name);
    }
    closedir(d);
    for (const auto& p : names) {
      if (!run_file(p)) {
        std::fprintf(stderr, "replay: %s: cannot open\n", p.c_str());
        return 1;
      }
      ++files;
    }
  }
  std::printf("replay: %d inputs, no invariant broken\n", files);
  return files > 0 ? 0 : 1;
}
