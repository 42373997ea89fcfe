// The main of every test executable. Every test case name is checked first:
// a name that would split or rewrite its ctest entry (support/test_names.hpp)
// makes every run of the executable fail, naming the file and line, since
// such an entry would match no test case and pass without running it.
// Listing still works (catch_discover_tests ignores its exit code, so an
// empty listing would drop the entries silently: they must stay and fail).
// Every run also fails on a spec that matches nothing and on a test case
// that asserts nothing.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>
#include <cstdio>
#include <string_view>

#include "support/test_names.hpp"

int main(int argc, char* argv[]) {
  int unsafe = 0;
  for (const auto& test : Catch::getRegistryHub().getTestCaseRegistry().getAllTests()) {
    if (const char* reason = quadtrack::test::unsafe_test_name_reason(test.name)) {
      std::fprintf(stderr, "%s:%zu: test name \"%s\" cannot be a ctest entry: %s\n",
                   test.lineInfo.file, test.lineInfo.line, test.name.c_str(), reason);
      ++unsafe;
    }
  }
  bool listing = false;
  for (int i = 1; i < argc; ++i) listing |= std::string_view(argv[i]).starts_with("--list");
  if (unsafe > 0 && !listing) return 2;
  Catch::Session session;
  if (const int error = session.applyCommandLine(argc, argv); error != 0) return error;
  // -w NoTests -w NoAssertions on every run: a spec that matches no test case,
  // or a test case (leaf section) without an assertion, fails.
  auto& config = session.configData();
  config.warnings = static_cast<Catch::WarnAbout::What>(
      config.warnings | Catch::WarnAbout::NoTests | Catch::WarnAbout::NoAssertions);
  return session.run();
}
