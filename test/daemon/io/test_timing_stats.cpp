#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "quadtrack/daemon/io/timing_stats.hpp"
#include "support/allocation_counter.hpp"

using quadtrack::daemon::TimingStats;

namespace {

// The reference: nearest rank over the sorted samples.
double exact_percentile(std::vector<double> sorted, double p) {
  std::sort(sorted.begin(), sorted.end());
  auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(sorted.size()) / 100.0));
  rank = std::clamp<std::size_t>(rank, 1, sorted.size());
  return sorted[rank - 1];
}

double tolerance(double exact) {
  return std::max(TimingStats::kAbsoluteResolutionUs, exact * TimingStats::kRelativeResolution);
}

}  // namespace

TEST_CASE("timing_stats: percentiles match a sorted-array reference on seeded data") {
  struct Shape {
    const char* name;
    std::function<double(std::mt19937_64&)> draw;
  };
  const Shape shapes[] = {
      {"uniform 0-50us",
       [](std::mt19937_64& g) { return std::uniform_real_distribution(0.0, 50.0)(g); }},
      {"lognormal latency",
       [](std::mt19937_64& g) { return std::lognormal_distribution(5.0, 0.6)(g); }},
      {"exponential jitter",
       [](std::mt19937_64& g) { return std::exponential_distribution(1.0 / 80)(g); }},
      {"wide 0-10s",
       [](std::mt19937_64& g) { return std::uniform_real_distribution(0.0, 1e7)(g); }},
      {"bimodal",
       [](std::mt19937_64& g) {
         return std::bernoulli_distribution(0.97)(g) ? std::normal_distribution(200.0, 10.0)(g)
                                                     : std::normal_distribution(25000.0, 500.0)(g);
       }},
  };
  for (const auto& shape : shapes) {
    for (const std::uint64_t seed : {1u, 7u, 2026u}) {
      std::mt19937_64 gen(seed);
      const std::size_t n = seed == 7 ? 37 : 20000;
      TimingStats stats;
      std::vector<double> samples;
      for (std::size_t i = 0; i < n; ++i) {
        const double v = std::max(0.0, shape.draw(gen));
        samples.push_back(v);
        stats.add(v);
      }
      INFO(shape.name << " seed " << seed << " n " << n);
      REQUIRE(stats.count() == n);
      CHECK(stats.max() == *std::max_element(samples.begin(), samples.end()));
      CHECK(stats.min() == *std::min_element(samples.begin(), samples.end()));
      for (const double p : {0.0, 1.0, 10.0, 50.0, 90.0, 99.0, 99.9, 100.0}) {
        const double exact = exact_percentile(samples, p);
        INFO("p" << p << " exact " << exact << " histogram " << stats.percentile(p));
        CHECK(std::abs(stats.percentile(p) - exact) <= tolerance(exact));
      }
    }
  }
}

TEST_CASE("timing_stats: edge values") {
  TimingStats stats;
  CHECK(stats.count() == 0);
  CHECK(stats.percentile(99) == 0.0);
  CHECK(stats.max() == 0.0);

  stats.add(std::numeric_limits<double>::quiet_NaN());
  CHECK(stats.count() == 0);
  CHECK(stats.rejected() == 1);

  stats.add(-5.0);  // a clock step backwards counts as 0
  CHECK(stats.count() == 1);
  CHECK(stats.percentile(50) == 0.0);

  stats.add(std::numeric_limits<double>::infinity());
  stats.add(1e300);
  CHECK(stats.count() == 3);
  CHECK(std::isinf(stats.max()));
  CHECK(stats.percentile(100) > 6e7);  // the top bin, ~68 s

  stats.reset();
  CHECK(stats.count() == 0);
  CHECK(stats.rejected() == 0);
  stats.add(123.0);
  CHECK(stats.percentile(50) == 123.0);  // a single sample: clamped to [min, max]
  CHECK(stats.mean() == 123.0);
}

TEST_CASE("timing_stats: add allocates nothing") {
  auto stats = std::make_unique<TimingStats>();
  const long before = quadtrack::test::allocation_count();
  for (int i = 0; i < 100000; ++i) stats->add(static_cast<double>(i % 5000) * 0.7);
  const double p99 = stats->percentile(99);
  CHECK(quadtrack::test::allocation_count() == before);
  CHECK(p99 > 0.0);
}
