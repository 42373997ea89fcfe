// Replays kept inputs through one fuzz target's LLVMFuzzerTestOneInput in the
// normal (gcc) build, without libFuzzer: quadtrack-fuzz-replay-<target>
// [--optional DIR] FILE|DIR ...; a directory stands for the files in it (not
// recursive). Each directory must hold at least one file, and at least one
// input must run: an empty or missing corpus fails the ctest entry instead of
// passing it. `--optional DIR` may be missing (crashes/<target>: only targets
// where a crash was found have one). A broken invariant traps (the entry
// fails with the input named on stderr).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

bool read_file(const std::filesystem::path& path, std::vector<std::uint8_t>& bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return !in.bad();
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s [--optional DIR] FILE|DIR ...\n", argv[0]);
    return 64;
  }
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i) {
    const bool optional = std::string_view(argv[i]) == "--optional" && i + 1 < argc;
    const fs::path arg = argv[optional ? ++i : i];
    std::error_code error;
    if (optional && !fs::exists(arg, error)) continue;
    if (fs::is_directory(arg, error)) {
      std::vector<fs::path> files;
      for (const auto& entry : fs::directory_iterator(arg, error))
        if (entry.is_regular_file()) files.push_back(entry.path());
      if (files.empty()) {
        std::fprintf(stderr, "%s: no input files in the directory\n", arg.c_str());
        return 1;
      }
      std::sort(files.begin(), files.end());
      inputs.insert(inputs.end(), files.begin(), files.end());
    } else if (fs::is_regular_file(arg, error)) {
      inputs.push_back(arg);
    } else {
      std::fprintf(stderr, "%s: not a file or directory\n", arg.c_str());
      return 1;
    }
  }
  std::vector<std::uint8_t> bytes;
  for (const auto& input : inputs) {
    if (!read_file(input, bytes)) {
      std::fprintf(stderr, "%s: cannot read\n", input.c_str());
      return 1;
    }
    std::fprintf(stderr, "%s\n", input.c_str());  // the last one named is the one that broke
    // A copy of exactly the input's size, so that reading past it is a real overrun.
    const std::vector<std::uint8_t> exact(bytes.begin(), bytes.end());
    LLVMFuzzerTestOneInput(exact.data(), exact.size());
  }
  std::printf("%zu inputs ran\n", inputs.size());
  return inputs.empty() ? 1 : 0;
}
