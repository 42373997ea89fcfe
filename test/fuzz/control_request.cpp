// Fuzz target: the control socket's request parser (parse_request), which
// runs on every line a local client sends. Checks: a line is a request or has
// a reason (a one-line static string whose error reply is valid JSON); an
// accepted request is well formed (a known command, a valid NUL-terminated
// mission name only for `mission`) and format_request() of it parses back to
// the same request; a line over kMaxRequestBytes is never accepted; and, read
// from the text itself (no escapes in the line), the first "cmd" and "name"
// keys hold the accepted command and mission: a parser that let a repeated
// key win ({"cmd":"status","cmd":"land"} landed the drone, issue 25) fails.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <optional>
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

// The string after the first `"key"` that is a key (followed by ':'), read
// from the text; nullopt if there is none. Only for lines without escapes.
std::optional<std::string_view> first_string_value(std::string_view line, std::string_view key) {
  const std::string quoted = "\"" + std::string(key) + "\"";
  for (std::size_t at = line.find(quoted); at != std::string_view::npos;
       at = line.find(quoted, at + 1)) {
    std::size_t i = at + quoted.size();
    while (i < line.size() && std::strchr(" \t\r\n", line[i]) != nullptr) ++i;
    if (i >= line.size() || line[i] != ':') continue;  // a value, not a key
    ++i;
    while (i < line.size() && std::strchr(" \t\r\n", line[i]) != nullptr) ++i;
    if (i >= line.size() || line[i] != '"') return std::string_view();
    const std::size_t end = line.find('"', i + 1);
    if (end == std::string_view::npos) return std::string_view();
    return line.substr(i + 1, end - i - 1);
  }
  return std::nullopt;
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
  if (stripped.find('\\') == std::string_view::npos) {
    FUZZ_CHECK(first_string_value(stripped, "cmd") == std::string_view(to_string(request.command)));
    if (request.command == OperatorCommand::kMission)
      FUZZ_CHECK(first_string_value(stripped, "name") ==
                 std::string_view(request.mission, name_length));
  }

  const std::string formatted = format_request(request);
  check_one_json_line(formatted);
  const ParseResult again = parse_request(formatted);
  FUZZ_CHECK(again.ok && same(again.request, request));
  return 0;
}
