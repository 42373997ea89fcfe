#include <iostream>
#include <set>

#include "bench.hpp"

namespace quadtrack::bench {
std::vector<Benchmark>& registry() {
  static std::vector<Benchmark> benchmarks;
  return benchmarks;
}
}  // namespace quadtrack::bench

#ifndef QUADTRACK_BUILD_FLAGS
#define QUADTRACK_BUILD_FLAGS "unknown"
#endif

int main(int argc, char** argv) {
  using quadtrack::bench::registry;
  std::set<std::string> wanted(argv + 1, argv + argc);
  if (wanted.count("--list") != 0) {
    for (const auto& b : registry()) std::cout << b.name << "\n";
    return 0;
  }
  std::cout << "quadtrack-bench, built with: " << QUADTRACK_BUILD_FLAGS << "\n";
  int ran = 0;
  for (const auto& b : registry()) {
    if (!wanted.empty() && wanted.count(b.name) == 0) continue;
    std::cout << "\n== " << b.name << "\n";
    b.run(std::cout);
    ++ran;
  }
  if (ran == 0) {
    std::cerr << "quadtrack-bench: no benchmark matched (try --list)\n";
    return 1;
  }
  return 0;
}
