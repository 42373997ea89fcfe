// The name guard of every test executable (test_main.cpp): catch_discover_tests
// turns each test case name into a ctest entry that runs the executable with
// the name as its test spec. A name that CMake or Catch's spec parser splits
// or rewrites gives entries that match no test case, so the test never runs.
#pragma once

#include <string_view>

namespace quadtrack::test {

// Why `name` cannot be a ctest entry, or nullptr if it can.
const char* unsafe_test_name_reason(std::string_view name);

}  // namespace quadtrack::test
