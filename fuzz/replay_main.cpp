// The CTest replay of a fuzz target in the normal (g++) build: feeds every file of the directories
// given on the command line to the target's LLVMFuzzerTestOneInput, once each, in name order.
// Fails (exit 1) when a directory is missing or holds no file, so a replay that checks nothing
// cannot pass; a broken invariant aborts (see fuzz_input.hpp).
// Usage: fuzz_replay_<target> DIR...

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "fuzz/fuzz_input.hpp"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::size_t replayed = 0;
  for (int a = 1; a < argc; ++a) {
    const fs::path dir = argv[a];
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
      std::fprintf(stderr, "replay: %s is not a directory\n", dir.c_str());
      return 1;
    }
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      std::ifstream in(f, std::ios::binary);
      const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                            std::istreambuf_iterator<char>());
      (void)LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
      ++replayed;
    }
    std::printf("replay: %zu inputs from %s\n", files.size(), dir.c_str());
  }
  if (replayed == 0) {
    std::fprintf(stderr, "replay: no input to replay\n");
    return 1;
  }
  std::printf("replay: %zu inputs, no invariant broken\n", replayed);
  return 0;
}
