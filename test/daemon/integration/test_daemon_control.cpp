// quadtrackd operated through its control socket with quadtrackctl (and one
// raw client for the malformed request), flying quadtrack-sim serve.
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstring>
#include <string>
#include <vector>

#include "support/process.hpp"
#include "support/sim_serve.hpp"

using namespace quadtrack::test;
using namespace std::chrono_literals;

namespace {

const std::string kDaemon = QUADTRACK_BINARY_DIR "/quadtrackd";
const std::string kCtl = QUADTRACK_BINARY_DIR "/quadtrackctl";

// One request line on a fresh connection; the reply line ("" on failure).
std::string raw_request(const std::string& path, const std::string& line) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return "";
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
  std::string reply;
  timeval tv{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size())) {
    char c;
    while (::read(fd, &c, 1) == 1 && c != '\n') reply += c;
  }
  ::close(fd);
  return reply;
}

bool saw(Process& p, const std::string& text, std::chrono::milliseconds limit) {
  return p
      .wait_for_line([&](const std::string& l) { return l.find(text) != std::string::npos; }, limit,
                     true)
      .has_value();
}

}  // namespace

TEST_CASE(
    "quadtrackd: quadtrackctl takes off - holds - flies a mission - lands - bad requests get "
    "errors") {
  SimServe serve(90, {"sim.drone.takeoff_s=1.0"});
  REQUIRE(serve.read_ports());
  char templ[] = "/tmp/quadtrackd-ctl-XXXXXX";
  const std::string dir = ::mkdtemp(templ);
  const std::string sock = dir + "/ctl.sock";
  std::vector<std::string> args = {"--config", QUADTRACK_SOURCE_DIR "/config/sim.yaml"};
  auto sets = serve.client_sets();
  sets.insert(sets.end(), {"daemon.socket=" + sock, "logging.flight_dir=" + dir,
                           "mission.type=square", "mission.square.side_m=0.5",
                           "mission.square.speed_mps=0.5", "mission.square.altitude_m=1.0"});
  for (const auto& s : sets) args.insert(args.end(), {"--set", s});
  Process daemon(kDaemon, args);
  REQUIRE(saw(daemon, "init -> landed", 30s));
  const auto ctl = [&](std::vector<std::string> a) {
    a.insert(a.begin(), {"--socket", sock});
    return run_process(kCtl, a, 10s);
  };

  const auto status = ctl({"status", "--json"});
  INFO(status.out << status.err);
  CHECK(status.status.success());
  CHECK(status.out.find("\"state\":\"landed\"") != std::string::npos);
  CHECK(status.out.find("\"deadline_misses\":") != std::string::npos);

  // The reply is the supervisor's verdict: a refused request exits 1 with its reason.
  const auto refused = ctl({"hold"});
  INFO(refused.out << refused.err);
  CHECK(refused.status.exited);
  CHECK(refused.status.code == 1);
  CHECK(refused.err.find("hold refused: not_flying: take off first") != std::string::npos);
  CHECK(saw(daemon, "request hold refused: not_flying: take off first", 5s));
  // On the ground a mission never takes off (issue 25 item 9) ...
  const auto ground_mission = ctl({"mission", "square"});
  INFO(ground_mission.out << ground_mission.err);
  CHECK(ground_mission.status.code == 1);
  CHECK(ground_mission.err.find("mission refused: not_flying: take off first") !=
        std::string::npos);
  // ... reset outside emergency is refused, land on the ground is not "accepted" (item 10) ...
  const auto reset = ctl({"reset"});
  CHECK(reset.status.code == 1);
  CHECK(reset.err.find("reset refused: not_in_emergency") != std::string::npos);
  const auto ground_land = ctl({"land"});
  INFO(ground_land.out << ground_land.err);
  CHECK(ground_land.status.success());
  CHECK(ground_land.out.find("land: nothing to do: drone_landed") != std::string::npos);
  CHECK(ground_land.out.find("accepted") == std::string::npos);
  // ... and an unknown mission names the missions that exist.
  const auto nosuch = ctl({"mission", "nosuch"});
  CHECK(nosuch.status.code == 1);
  CHECK(nosuch.err.find("unknown mission 'nosuch' (missions: square)") != std::string::npos);
  const auto still = ctl({"status", "--json"});
  CHECK(still.out.find("\"state\":\"landed\"") != std::string::npos);

  const auto takeoff = ctl({"takeoff"});
  CHECK(takeoff.status.success());
  CHECK(takeoff.out.find("takeoff: accepted") != std::string::npos);
  // A mission during the take-off is accepted, not dropped: it flies once airborne.
  const auto early = ctl({"mission", "square"});
  INFO(early.out << early.err);
  CHECK(early.status.success());
  CHECK(early.out.find("mission: accepted") != std::string::npos);
  REQUIRE(saw(daemon, "taking_off -> flying", 20s));
  CHECK(saw(daemon, "mission_started", 15s));
  CHECK(ctl({"hold"}).status.success());
  CHECK(saw(daemon, "flying -> flying: operator_hold", 10s));
  const auto unknown = ctl({"mission", "nosuch"});
  CHECK_FALSE(unknown.status.success());
  CHECK(ctl({"mission", "square"}).status.success());
  CHECK(saw(daemon, "flying -> flying: operator_mission", 10s));
  CHECK(saw(daemon, "mission_started", 15s));

  // Malformed, unknown and oversized requests: an error reply each, the daemon carries on.
  CHECK(raw_request(sock, "{not json\n").find("\"ok\":false") != std::string::npos);
  CHECK(raw_request(sock, "{\"cmd\":\"fly-to-the-moon\"}\n").find("\"ok\":false") !=
        std::string::npos);
  CHECK(raw_request(sock, std::string(5000, 'x') + "\n").find("\"ok\":false") != std::string::npos);
  const auto flying = ctl({"status", "--json"});
  CHECK(flying.out.find("\"state\":\"flying\"") != std::string::npos);

  CHECK(ctl({"land"}).status.success());
  REQUIRE(saw(daemon, "landing -> landed", 20s));
  daemon.signal(SIGTERM);
  const auto exit = daemon.wait(10s);
  REQUIRE(exit.has_value());
  CHECK(exit->success());
}
