// Seeds for the property tests (random states, references and faults): a
// fixed default, so every run checks the same cases, and an override to try
// others. QUADTRACK_PROPERTY_SEED=N sets the base seed; QUADTRACK_PROPERTY_CASES=N
// the number of cases (each test's default otherwise). Case i draws from
// case_seed(base, i), so one failing case is rerun alone with
// QUADTRACK_PROPERTY_SEED=<its case seed> QUADTRACK_PROPERTY_CASES=1.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>

namespace quadtrack::test {

inline constexpr std::uint64_t kDefaultPropertySeed = 20261220;

// QUADTRACK_PROPERTY_SEED, else kDefaultPropertySeed (a bad value is reported and not used).
std::uint64_t property_seed();
// QUADTRACK_PROPERTY_CASES, else `default_cases`.
int property_cases(int default_cases);
// The seed of case `index` (splitmix64 of base and index); case 0 is `base`
// itself, so a case seed given back as the base reruns that case first.
std::uint64_t case_seed(std::uint64_t base, int index);
// "QUADTRACK_PROPERTY_SEED=<seed> QUADTRACK_PROPERTY_CASES=1": how to rerun one case.
std::string rerun_hint(std::uint64_t seed);

// The random draws of one case.
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(rng_); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<>(lo, hi)(rng_); }
  bool chance(double p) { return std::bernoulli_distribution(p)(rng_); }
  // NaN, +-infinity, a huge finite value (1 .. 1e308, either sign) or the largest double.
  double bad_number() {
    switch (integer(0, 3)) {
      case 0:
        return std::numeric_limits<double>::quiet_NaN();
      case 1:
        return std::numeric_limits<double>::infinity() * (chance(0.5) ? 1 : -1);
      case 2:
        return std::pow(10.0, uniform(0, 308)) * (chance(0.5) ? 1 : -1);
      default:
        return std::numeric_limits<double>::max() * (chance(0.5) ? 1 : -1);
    }
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace quadtrack::test
