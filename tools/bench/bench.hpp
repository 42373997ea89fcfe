// quadtrack-bench: each benchmark file registers itself with a static
// Registration; main runs them (all, or those named on the command line) and
// prints their tables with the build flags. Benchmarks print figures; they
// never assert on time.
#pragma once

#include <algorithm>
#include <cstddef>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace quadtrack::bench {

using BenchFunction = std::function<void(std::ostream& out)>;

struct Benchmark {
  std::string name;
  BenchFunction run;
};

std::vector<Benchmark>& registry();

struct Registration {
  Registration(std::string name, BenchFunction run) {
    registry().push_back({std::move(name), std::move(run)});
  }
};

// Summary of a sample of durations (microseconds).
struct Percentiles {
  double median = 0, p99 = 0, max = 0;
};

inline Percentiles percentiles(std::vector<double> samples) {
  Percentiles result;
  if (samples.empty()) return result;
  std::sort(samples.begin(), samples.end());
  const auto at = [&](double q) {
    const auto index = static_cast<std::size_t>(q * static_cast<double>(samples.size() - 1) + 0.5);
    return samples[std::min(index, samples.size() - 1)];
  };
  result.median = at(0.5);
  result.p99 = at(0.99);
  result.max = samples.back();
  return result;
}

}  // namespace quadtrack::bench
