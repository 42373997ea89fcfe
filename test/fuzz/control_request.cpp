// Fuzz target: the control socket's request parser (parse_request), which
// runs on every line a local client sends. Checks: a line is a request or has
// a reason (a one-line static string whose error reply is valid JSON); an
// accepted request is well formed (a known command, a valid NUL-terminated
// mission name only for `mission`) and format_request() of it parses back to
// the same request; a line over kMaxRequestBytes is never accepted.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "quadtrack/daemon/io/control_protocol.hpp"

namespace {

using namespace quadtrack::daemon;

bool same(const OperatorRequest& a, const OperatorRequest& b) {
  return a.command == b.command && a.json == b.json &&
         std::memcmp(a.mission, b.mission, sizeof a.mission) == 0;
}

void check_one_json_line(const std::string& reply) {
  FUZZ_CHECK(!reply.empty() && reply.back() == '\n');
  FUZZ_CHECK(reply.find('\n') == reply.size() - 1);
  const auto parsed = nlohmann::json::parse(reply, nullptr, false);
  FUZZ_CHECK(!parsed.is_discarded() && parsed.is_object());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  const ParseResult result = parse_request(line);
  std::string_view stripped = line;
  while (!stripped.empty() && (stripped.back() == '\n' || stripped.back() == '\r'))
    stripped.remove_suffix(1);

  if (!result.ok) {
    FUZZ_CHECK(result.error != nullptr && result.error[0] != '\0');
    FUZZ_CHECK(std::strpbrk(result.error, "\r\n") == nullptr);
    // The reasons are a few static strings: each one's reply is checked once.
    static std::set<const char*> replied;
    if (replied.insert(result.error).second) check_one_json_line(reply_error(result.error));
    return 0;
  }
  FUZZ_CHECK(stripped.size() <= kMaxRequestBytes && !stripped.empty());
  const OperatorRequest& request = result.request;
  FUZZ_CHECK(std::string_view(to_string(request.command)) != "unknown");
  const std::size_t name_length = ::strnlen(request.mission, sizeof request.mission);
  FUZZ_CHECK(name_length < sizeof request.mission);  // NUL-terminated
  if (request.command == OperatorCommand::kMission) {
    FUZZ_CHECK(is_valid_mission_name(std::string_view(request.mission, name_length)));
  } else {
    FUZZ_CHECK(name_length == 0);
  }
  FUZZ_CHECK(!request.json || request.command == OperatorCommand::kStatus);

  const std::string formatted = format_request(request);
  check_one_json_line(formatted);
  const ParseResult again = parse_request(formatted);
  FUZZ_CHECK(again.ok && same(again.request, request));
  return 0;
}
