// A test that cannot run its check says so instead of passing: skip_test()
// prints the reason and ends the process with exit code 77, which ctest
// reports as "Skipped" (SKIP_RETURN_CODE 77 on every discovered entry).
// Use it only for a missing facility of the machine (a second loopback
// address, a program that was not built); a failed check is a failure.
#pragma once

#include <string_view>

namespace quadtrack::test {

inline constexpr int kSkipReturnCode = 77;

[[noreturn]] void skip_test(std::string_view reason);

}  // namespace quadtrack::test
