#include "support/test_names.hpp"

namespace quadtrack::test {

const char* unsafe_test_name_reason(std::string_view name) {
  if (name.empty()) return "empty";
  if (name.front() == ' ' || name.back() == ' ')
    return "leading or trailing space (trimmed by the spec parser)";
  if (name.front() == '~') return "leading '~' (an exclusion in a test spec)";
  if (name.front() == '#') return "leading '#' (quoted by --list-test-names-only)";
  for (const char c : name) {
    switch (c) {
      case ';':
        return "';' (splits the CMake list of names)";
      case ',':
        return "',' (separates alternatives in a test spec)";
      case '\\':
        return "'\\' (an escape in CMake and in a test spec)";
      case '"':
        return "'\"' (quotes in a test spec)";
      case '*':
        return "'*' (a wildcard in a test spec)";
      case '\t':
      case '\n':
      case '\r':
        return "a tab or line break";
      default:
        break;
    }
  }
  return nullptr;
}

}  // namespace quadtrack::test
