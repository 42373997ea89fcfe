// The operator control protocol of quadtrackd: one JSON object per line on the
// control socket, one JSON reply line per request.
//
// Requests:  {"cmd":"status"} {"cmd":"takeoff"} {"cmd":"land"} {"cmd":"hold"}
//            {"cmd":"mission","name":"square"} {"cmd":"emergency"} {"cmd":"reset"}
//            ("status" also takes an optional "json":true; unknown fields are refused).
// Replies:   {"ok":true} | {"ok":true,"status":{...}} | {"ok":false,"error":"..."}
//            flight requests: the supervisor's verdict, {"ok":true,"verdict":"accepted"},
//            {"ok":true,"verdict":"pending","reason":"navdata_lost"} (carried out once
//            the link is back), {"ok":true,"verdict":"in_effect","reason":"drone_landed"}
//            (nothing to do), or {"ok":false,"verdict":"refused","reason":"operator_emergency",
//            "error":"operator_emergency"} (quadtrackctl exits 1 on a refusal).
//
// parse_request() runs on the service thread for bytes that came from a socket:
// it never throws, and every malformed line gets a reason (a static string).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace quadtrack::daemon {

struct DaemonStatus;

enum class OperatorCommand : std::uint8_t {
  kStatus,
  kTakeoff,
  kLand,
  kHold,
  kMission,
  kEmergency,
  kReset
};

// The wire name ("status", "takeoff", ...).
const char* to_string(OperatorCommand command) noexcept;

// Trivially copyable, so it can cross to the flight thread through a lock-free slot.
struct OperatorRequest {
  OperatorCommand command = OperatorCommand::kStatus;
  char mission[64] = {};  // kMission only: NUL-terminated name of a configured mission
  bool json = false;      // kStatus: the client asked for JSON (the reply is JSON either way)
};

struct ParseResult {
  bool ok = false;
  OperatorRequest request;
  const char* error = nullptr;  // when !ok: a static reason, e.g. "unknown command"
};

// Longest request line accepted (without the newline). The socket enforces it
// too, before buffering more; parse_request() refuses longer input itself.
inline constexpr std::size_t kMaxRequestBytes = 1024;

// The urgent socket beside the stream socket `path` (control_socket.hpp):
// a datagram socket for land and emergency only.
inline std::string urgent_socket_path(const std::string& path) { return path + ".urgent"; }
// Longest stream socket path that leaves room for the urgent one (and the
// temporary name it is bound under) in a sockaddr_un.
inline constexpr std::size_t kMaxControlSocketPath = 107 - 8;

// Only these may use the urgent socket.
inline constexpr bool is_urgent(OperatorCommand command) {
  return command == OperatorCommand::kLand || command == OperatorCommand::kEmergency;
}

// Mission names: 1..63 characters of [A-Za-z0-9_.-].
bool is_valid_mission_name(std::string_view name) noexcept;

// Parses one request line (a trailing "\r" or "\n" is ignored). Never throws.
ParseResult parse_request(std::string_view line) noexcept;

// The request line (with "\n") a client sends; the inverse of parse_request().
std::string format_request(const OperatorRequest& request);

// Reply lines, each ending in "\n" (service thread: they allocate).
std::string reply_ok();
std::string reply_ok(const DaemonStatus& status);  // {"ok":true,"status":{to_json(status)}}
std::string reply_error(std::string_view reason);  // reason is escaped (any bytes are safe)
// A flight request's verdict (docs/flying.md "Replies").
enum class Verdict : std::uint8_t {
  kAccepted,  // carried out now
  kPending,   // sent on, carried out once the link is back (reason: why not now)
  kInEffect,  // nothing to do: it is so already (reason: what shows it)
  kRefused,   // not carried out (reason: the real cause)
};
const char* to_string(Verdict verdict) noexcept;
std::string reply_verdict(Verdict verdict, std::string_view reason);

}  // namespace quadtrack::daemon
