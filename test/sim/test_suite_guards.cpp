// The guards that keep the suite from passing by accident (test_main.cpp,
// support/test_names, support/skip): names that would split or rewrite a
// ctest entry are refused before any test runs.
#include <catch2/catch.hpp>
#include <string>

#include "support/skip.hpp"
#include "support/test_names.hpp"

using quadtrack::test::unsafe_test_name_reason;

TEST_CASE("test names that would split a ctest entry are refused") {
  for (const char* name : {"a;b", "a, b", "a\\b", "say \"x\"", "a*", "~a", "#1 first", " a", "a ",
                           "", "two\nlines", "a\tb"}) {
    INFO('"' << name << '"');
    CHECK(unsafe_test_name_reason(name) != nullptr);
  }
}

TEST_CASE("ordinary test names pass the guard") {
  for (const char* name : {"session takes off and hovers", "fake drone: 15 Hz and 200 Hz",
                           "call-back: a connection from another address is refused",
                           "REF bit 8 (emergency) toggles", "a [bracket] is escaped by CMake",
                           "what node-ar-drone 0.3.3 sends is accepted", "dt < 0.5 s"}) {
    INFO(name);
    CHECK(unsafe_test_name_reason(name) == nullptr);
  }
}

TEST_CASE("every test name of this executable passes the guard") {
  const auto& tests = Catch::getRegistryHub().getTestCaseRegistry().getAllTests();
  REQUIRE(!tests.empty());
  for (const auto& test : tests) {
    INFO(test.name);
    CHECK(unsafe_test_name_reason(test.name) == nullptr);
  }
  CHECK(quadtrack::test::kSkipReturnCode == 77);  // the SKIP_RETURN_CODE of every entry
}
