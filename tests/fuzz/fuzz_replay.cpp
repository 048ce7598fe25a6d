// Replays fuzz inputs without libFuzzer (any compiler): hstool_fuzz_replay FILE|DIR ...
// A .csv file goes through the CSV target, anything else through the config target with the
// analyses. Exit 0 when every input ended cleanly (a finding aborts, which ctest reports).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <vector>

#include "fuzz_targets.hpp"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    fs::path p = argv[i];
    if (fs::is_directory(p)) {
      for (const auto& e : fs::recursive_directory_iterator(p))
        if (e.is_regular_file() && e.path().filename().string()[0] != '.') files.push_back(e.path());
    } else {
      files.push_back(p);
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::cerr << "hstool_fuzz_replay: no inputs\n";
    return 2;
  }
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::cerr << "replay " << f.string() << " (" << bytes.size() << " bytes)\n";
    if (f.extension() == ".csv")
      hstool::fuzz::fuzzCsv(bytes.data(), bytes.size());
    else
      hstool::fuzz::fuzzConfig(bytes.data(), bytes.size(), /*analyse=*/true);
  }
  std::cerr << "replayed " << files.size() << " inputs, all clean\n";
  return 0;
}
