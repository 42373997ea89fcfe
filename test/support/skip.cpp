#include "support/skip.hpp"

#include <cstdio>
#include <cstdlib>

namespace quadtrack::test {

void skip_test(std::string_view reason) {
  std::fprintf(stdout, "SKIPPED: %.*s\n", static_cast<int>(reason.size()), reason.data());
  std::fflush(stdout);
  std::fflush(stderr);
  // A Catch2 test case cannot be skipped in 2.13: leave the process, so
  // ctest shows the entry as skipped (one test case per entry).
  std::_Exit(kSkipReturnCode);
}

}  // namespace quadtrack::test
