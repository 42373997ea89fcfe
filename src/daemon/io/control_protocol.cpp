#include "quadtrack/daemon/io/control_protocol.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "quadtrack/daemon/io/daemon_status.hpp"

namespace quadtrack::daemon {
namespace {

struct CommandName {
  std::string_view name;
  OperatorCommand command;
};

constexpr std::array<CommandName, 7> kCommands{{
    {"status", OperatorCommand::kStatus},
    {"takeoff", OperatorCommand::kTakeoff},
    {"land", OperatorCommand::kLand},
    {"hold", OperatorCommand::kHold},
    {"mission", OperatorCommand::kMission},
    {"emergency", OperatorCommand::kEmergency},
    {"reset", OperatorCommand::kReset},
}};

ParseResult fail(const char* reason) {
  ParseResult result;
  result.error = reason;
  return result;
}

// nlohmann keeps the last of two equal keys: {"cmd":"status","cmd":"land"}
// would land while a reader of the first key sees a status request. The
// parser's callback sees every key of every object as it is read.
struct DuplicateKeys {
  std::vector<std::vector<std::string>> open;  // the keys of each object being read
  bool found = false;

  bool operator()(int /*depth*/, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) {
      open.emplace_back();
    } else if (event == Event::object_end) {
      if (!open.empty()) open.pop_back();
    } else if (event == Event::key && !open.empty() && parsed.is_string()) {
      auto& keys = open.back();
      const auto& key = parsed.get_ref<const std::string&>();
      if (std::find(keys.begin(), keys.end(), key) != keys.end()) {
        found = true;
      } else {
        keys.push_back(key);
      }
    }
    return true;
  }
};

ParseResult parse_object(const nlohmann::json& j) {
  if (!j.is_object()) return fail("request is not a JSON object");
  const auto cmd = j.find("cmd");
  if (cmd == j.end()) return fail("missing \"cmd\"");
  if (!cmd->is_string()) return fail("\"cmd\" is not a string");
  const auto& name = cmd->get_ref<const std::string&>();
  ParseResult result;
  bool known = false;
  for (const auto& entry : kCommands) {
    if (entry.name == name) {
      result.request.command = entry.command;
      known = true;
    }
  }
  if (!known) return fail("unknown command");

  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    if (key == "cmd") continue;
    if (key == "name" && result.request.command == OperatorCommand::kMission) continue;
    if (key == "json" && result.request.command == OperatorCommand::kStatus) continue;
    return fail("unknown field for this command");
  }
  if (result.request.command == OperatorCommand::kStatus) {
    const auto json = j.find("json");
    if (json != j.end()) {
      if (!json->is_boolean()) return fail("\"json\" is not a boolean");
      result.request.json = json->get<bool>();
    }
  }
  if (result.request.command == OperatorCommand::kMission) {
    const auto mission = j.find("name");
    if (mission == j.end()) return fail("mission needs \"name\"");
    if (!mission->is_string()) return fail("\"name\" is not a string");
    const auto& text = mission->get_ref<const std::string&>();
    if (!is_valid_mission_name(text))
      return fail("\"name\" must be 1 to 63 characters of A-Z a-z 0-9 _ . -");
    set_text(result.request.mission, text);
  }
  result.ok = true;
  return result;
}

}  // namespace

const char* to_string(OperatorCommand command) noexcept {
  for (const auto& entry : kCommands)
    if (entry.command == command) return entry.name.data();  // the literals are NUL-terminated
  return "unknown";
}

bool is_valid_mission_name(std::string_view name) noexcept {
  if (name.empty() || name.size() >= sizeof(OperatorRequest::mission)) return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

ParseResult parse_request(std::string_view line) noexcept {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  if (line.size() > kMaxRequestBytes) return fail("request line too long");
  if (line.empty()) return fail("empty request");
  // nlohmann's parser takes a NUL as the end of input: `{"cmd":"land"}\0junk` would pass.
  if (line.find('\0') != std::string_view::npos) return fail("request contains a NUL byte");
  try {
    // allow_exceptions = false: a syntax error yields a discarded value instead of a throw.
    DuplicateKeys keys;
    const nlohmann::json j = nlohmann::json::parse(line.begin(), line.end(), std::ref(keys), false);
    if (j.is_discarded()) return fail("malformed JSON");
    if (keys.found) return fail("duplicate key in the request");
    return parse_object(j);
  } catch (...) {  // bad_alloc, or anything the library might still throw: never past here
    return fail("request could not be parsed");
  }
}

std::string format_request(const OperatorRequest& request) {
  nlohmann::json j;
  j["cmd"] = to_string(request.command);
  if (request.command == OperatorCommand::kMission)
    j["name"] = std::string(request.mission, ::strnlen(request.mission, sizeof request.mission));
  if (request.command == OperatorCommand::kStatus && request.json) j["json"] = true;
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string reply_ok() { return "{\"ok\":true}\n"; }

std::string reply_ok(const DaemonStatus& status) {
  return "{\"ok\":true,\"status\":" + to_json(status) + "}\n";
}

const char* to_string(Verdict verdict) noexcept {
  switch (verdict) {
    case Verdict::kAccepted:
      return "accepted";
    case Verdict::kPending:
      return "pending";
    case Verdict::kInEffect:
      return "in_effect";
    case Verdict::kRefused:
      return "refused";
  }
  return "unknown";
}

std::string reply_verdict(Verdict verdict, std::string_view reason) {
  if (verdict == Verdict::kAccepted) return "{\"ok\":true,\"verdict\":\"accepted\"}\n";
  nlohmann::json j;
  j["ok"] = verdict != Verdict::kRefused;
  j["verdict"] = to_string(verdict);
  j["reason"] = std::string(reason);
  if (verdict == Verdict::kRefused) j["error"] = std::string(reason);
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string reply_error(std::string_view reason) {
  nlohmann::json j;
  j["ok"] = false;
  j["error"] = std::string(reason);
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace quadtrack::daemon
