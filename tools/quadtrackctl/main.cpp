// quadtrackctl: the operator's command line for quadtrackd's control socket.
//
//   quadtrackctl [--socket PATH] status [--json] | takeoff | land | hold |
//                mission NAME | emergency | reset
//
// The socket is --socket, else $QUADTRACK_SOCKET, else daemon.socket's default.
// Exit: 0 done (a flight request: the supervisor accepted it); 1 the daemon
// answered with an error or the supervisor refused it (the reason is printed);
// 64 usage; 69 the daemon is not running (or does not answer, or stays busy:
// too many clients for 3 s, retried with back-off); 77 no permission on the socket.
// land and emergency go over the urgent socket PATH.urgent (a datagram socket
// no flood of connections can fill), the others over PATH (transport.hpp).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "quadtrack/daemon/io/control_protocol.hpp"
#include "quadtrack/daemon/io/control_socket_schema.hpp"
#include "transport.hpp"

namespace {

using quadtrack::daemon::OperatorCommand;
using quadtrack::daemon::OperatorRequest;

using quadtrackctl::kExitUnavailable;
using quadtrackctl::kExitUsage;

constexpr int kExitRefused = 1;
// The daemon's default (daemon/io/control_socket_schema.hpp).
constexpr std::string_view kDefaultSocket = quadtrack::daemon::kControlSocketSchema.text("socket");

std::string usage() {
  return "usage: quadtrackctl [--socket PATH] status [--json] | takeoff | land | hold |\n"
         "                    mission NAME | emergency | reset\n"
         "  the socket defaults to $QUADTRACK_SOCKET, then " +
         std::string(kDefaultSocket) + "\n";
}

struct Args {
  std::string socket;
  OperatorRequest request;
};

bool parse_args(int argc, char** argv, Args& args) {
  const char* env = std::getenv("QUADTRACK_SOCKET");
  args.socket = env != nullptr && *env != '\0' ? std::string(env) : std::string(kDefaultSocket);
  std::vector<std::string_view> words;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--socket") {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "quadtrackctl: --socket needs a path\n");
        return false;
      }
      args.socket = argv[++i];
    } else if (a == "-h" || a == "--help") {
      return false;
    } else {
      words.push_back(a);
    }
  }
  if (words.empty()) {
    std::fprintf(stderr, "quadtrackctl: no command\n");
    return false;
  }
  const std::string_view command = words[0];
  struct Simple {
    std::string_view name;
    OperatorCommand command;
  };
  constexpr Simple kSimple[] = {{"takeoff", OperatorCommand::kTakeoff},
                                {"land", OperatorCommand::kLand},
                                {"hold", OperatorCommand::kHold},
                                {"emergency", OperatorCommand::kEmergency},
                                {"reset", OperatorCommand::kReset}};
  for (const auto& s : kSimple) {
    if (command == s.name) {
      if (words.size() != 1) {
        std::fprintf(stderr, "quadtrackctl: %s takes no argument\n", s.name.data());
        return false;
      }
      args.request.command = s.command;
      return true;
    }
  }
  if (command == "status") {
    args.request.command = OperatorCommand::kStatus;
    for (std::size_t i = 1; i < words.size(); ++i) {
      if (words[i] != "--json") {
        std::fprintf(stderr, "quadtrackctl: status: unknown option '%.*s'\n",
                     static_cast<int>(words[i].size()), words[i].data());
        return false;
      }
      args.request.json = true;
    }
    return true;
  }
  if (command == "mission") {
    if (words.size() != 2) {
      std::fprintf(stderr, "quadtrackctl: mission needs one NAME\n");
      return false;
    }
    if (!quadtrack::daemon::is_valid_mission_name(words[1])) {
      std::fprintf(stderr,
                   "quadtrackctl: mission name '%.*s' must be 1 to 63 characters of A-Z a-z "
                   "0-9 _ . -\n",
                   static_cast<int>(words[1].size()), words[1].data());
      return false;
    }
    args.request.command = OperatorCommand::kMission;
    std::memcpy(args.request.mission, words[1].data(), words[1].size());
    args.request.mission[words[1].size()] = '\0';
    return true;
  }
  std::fprintf(stderr, "quadtrackctl: unknown command '%.*s'\n", static_cast<int>(command.size()),
               command.data());
  return false;
}

std::string text(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

double number(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : std::nan("");
}

// "12.3 ms" from `format`, or "unknown" where the daemon sent null (no pose
// yet, no navdata): never a placeholder number.
std::string figure(const nlohmann::json& j, const char* key, const char* format) {
  const double v = number(j, key);
  if (std::isnan(v)) return "unknown";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

void print_human(const nlohmann::json& s) {
  const std::string mission = text(s, "mission");
  const std::string reason = text(s, "reason");
  std::printf("state:           %s%s%s\n", text(s, "state").c_str(),
              mission.empty() ? "" : "  mission ", mission.c_str());
  if (!reason.empty()) std::printf("reason:          %s\n", reason.c_str());
  std::printf("links:           mocap %s, drone %s\n", text(s, "mocap_link").c_str(),
              text(s, "drone_link").c_str());
  std::printf("distance:        %s\n", figure(s, "d_m", "%.3f m").c_str());
  std::printf("battery:         %s\n", figure(s, "battery_pct", "%.0f %%").c_str());
  std::printf("pose age:        %s    navdata age: %s\n",
              figure(s, "pose_age_ms", "%.1f ms").c_str(),
              figure(s, "navdata_age_ms", "%.1f ms").c_str());
  const std::string target = text(s, "target_state");
  if (!target.empty())
    std::printf("target:          %s  age %.0f ms  speed %.2f m/s  (%s)\n", target.c_str(),
                number(s, "target_age_ms"), number(s, "target_speed_mps"),
                text(s, "target_reason").c_str());
  for (const char* q : {"latency", "jitter", "compute"}) {
    const std::string k = std::string(q) + "_us_";
    std::printf("%-8s (us):    p50 %.0f  p99 %.0f  max %.0f\n", q, number(s, (k + "p50").c_str()),
                number(s, (k + "p99").c_str()), number(s, (k + "max").c_str()));
  }
  const auto count = [&](const char* key) {
    const auto it = s.find(key);
    return it != s.end() && it->is_number() ? it->get<unsigned long long>() : 0ULL;
  };
  std::printf(
      "deadline misses: %llu    ticks: %llu    poses: %llu (%llu refused)    commands: %llu "
      "(%llu deferred by the send-rate ceiling)\n",
      count("deadline_misses"), count("ticks"), count("poses"), count("poses_refused"),
      count("commands_sent"), count("at_sends_deferred"));
  std::printf(
      "drone link:      navdata %llu accepted, %llu rejected, %llu foreign, %llu stale, %llu "
      "missing; %llu reconnects; AT %llu datagrams (%llu commands), %llu send errors\n",
      count("navdata_accepted"), count("navdata_rejected"), count("navdata_foreign"),
      count("navdata_stale"), count("navdata_missing"), count("drone_reconnects"),
      count("at_datagrams"), count("at_commands"), count("send_errors"));
  const std::string realtime = text(s, "realtime");
  std::printf("realtime:        %s\n", realtime.empty() ? "none" : realtime.c_str());
  const std::string log = text(s, "flight_log");
  std::printf("flight log:      %s (%llu rows, %llu dropped)\n", log.empty() ? "-" : log.c_str(),
              count("flight_log_rows"), count("flight_log_dropped"));
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!parse_args(argc, argv, args)) {
    std::fputs(usage().c_str(), stderr);
    return kExitUsage;
  }
  std::string reply;
  const int rc = quadtrackctl::exchange(args.socket, args.request, reply);
  if (rc != 0) return rc;
  const auto j = nlohmann::json::parse(reply, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("ok") || !j["ok"].is_boolean()) {
    std::fprintf(stderr, "quadtrackctl: unexpected reply from quadtrackd: %.200s\n", reply.c_str());
    return kExitUnavailable;
  }
  const char* command = quadtrack::daemon::to_string(args.request.command);
  if (!j["ok"].get<bool>()) {
    const std::string error = text(j, "error");
    std::fprintf(stderr, "quadtrackctl: %s refused: %s\n", command,
                 error.empty() ? "(no reason given)" : error.c_str());
    return kExitRefused;
  }
  if (args.request.command == OperatorCommand::kStatus) {
    const auto status = j.find("status");
    if (status == j.end() || !status->is_object()) {
      std::fprintf(stderr, "quadtrackctl: the status reply has no status\n");
      return kExitUnavailable;
    }
    if (args.request.json) {
      std::printf("%s\n",
                  status->dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    } else {
      print_human(*status);
    }
  } else {
    // Accepted, or said for what it is: pending (carried out once the link
    // is back) or in effect already (nothing done).
    const std::string verdict = text(j, "verdict");
    const std::string reason = text(j, "reason");
    if (verdict == "pending") {
      std::printf("%s: accepted: pending link (%s)\n", command, reason.c_str());
    } else if (verdict == "in_effect") {
      std::printf("%s: nothing to do: %s\n", command, reason.c_str());
    } else {
      std::printf("%s: %s\n", command, verdict.empty() ? "ok" : verdict.c_str());
    }
  }
  return 0;
}
