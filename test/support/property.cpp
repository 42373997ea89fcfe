#include "support/property.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

namespace quadtrack::test {

namespace {

bool parse(const char* name, unsigned long long& value) {
  const char* text = std::getenv(name);
  if (text == nullptr || *text == '\0') return false;
  char* end = nullptr;
  value = std::strtoull(text, &end, 0);
  if (end == text || *end != '\0') {
    std::fprintf(stderr, "%s=%s is not a number: ignored\n", name, text);
    return false;
  }
  return true;
}

}  // namespace

std::uint64_t property_seed() {
  unsigned long long v = 0;
  return parse("QUADTRACK_PROPERTY_SEED", v) ? v : kDefaultPropertySeed;
}

int property_cases(int default_cases) {
  unsigned long long v = 0;
  return parse("QUADTRACK_PROPERTY_CASES", v) && v > 0 && v < 100000000ULL ? static_cast<int>(v)
                                                                           : default_cases;
}

std::uint64_t case_seed(std::uint64_t base, int index) {
  if (index == 0) return base;
  std::uint64_t z = base + 0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(index);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::string rerun_hint(std::uint64_t seed) {
  return "QUADTRACK_PROPERTY_SEED=" + std::to_string(seed) + " QUADTRACK_PROPERTY_CASES=1";
}

}  // namespace quadtrack::test
