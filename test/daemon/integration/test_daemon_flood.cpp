// quadtrackd flying quadtrack-sim serve while this process floods its control
// socket (docs/security.md): 500 connections opened at once and held, then
// connect/close churn with partial and oversized requests. The flight is
// unaffected: it stays flying, the flight loop ticks on at its rate, and an
// operator connected before the flood and quadtrackctl after it are served.
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "daemon/io/control_test_support.hpp"
#include "daemon_fixture.hpp"

using namespace quadtrack::test;
using namespace std::chrono_literals;

namespace {

const std::string kCtl = QUADTRACK_BINARY_DIR "/quadtrackctl";

struct Sample {
  std::chrono::steady_clock::time_point at;
  nlohmann::json status;
};

// A status request on the operator's long-lived connection.
Sample status_of(RawClient& client) {
  Sample s;
  REQUIRE(client.send("{\"cmd\":\"status\",\"json\":true}\n"));
  const auto line = client.read_line();
  s.at = std::chrono::steady_clock::now();
  REQUIRE(line.has_value());
  const auto j = nlohmann::json::parse(*line, nullptr, false);
  REQUIRE(j.is_object());
  REQUIRE(j.contains("status"));
  s.status = j["status"];
  return s;
}

double tick_rate(const Sample& a, const Sample& b) {
  const double dt = std::chrono::duration<double>(b.at - a.at).count();
  return (b.status["ticks"].get<double>() - a.status["ticks"].get<double>()) / dt;
}

}  // namespace

TEST_CASE("quadtrackd: a flood of control connections in flight - the flight is unaffected") {
  World w;
  const std::string sock = w.dir + "/ctl.sock";
  Process daemon(kDaemon, w.daemon_args({"daemon.control.idle_timeout_s=120",
                                         "daemon.control.max_clients=8"}));
  REQUIRE(saw(daemon, "init -> landed", 30s));
  REQUIRE(run_process(kCtl, {"--socket", sock, "takeoff"}, 10s).status.success());
  REQUIRE(saw(daemon, "taking_off -> flying", 20s));

  RawClient operator_client(sock);
  REQUIRE(operator_client.connected());
  const Sample before = status_of(operator_client);
  std::this_thread::sleep_for(2s);
  const Sample baseline = status_of(operator_client);
  REQUIRE(baseline.status["state"] == "flying");
  const double baseline_rate = tick_rate(before, baseline);

  // 500 connections at once, held for 2 s while the operator asks for status.
  std::vector<int> held;
  for (int i = 0; i < 500; ++i) {
    const int fd = connect_nonblocking(sock);
    if (fd >= 0) held.push_back(fd);
  }
  std::vector<Sample> during;
  for (int i = 0; i < 4; ++i) {
    std::this_thread::sleep_for(500ms);
    during.push_back(status_of(operator_client));
  }
  for (const int fd : held) ::close(fd);

  // Churn: connect, maybe a partial or an oversized request, close.
  const std::string oversized(4096, 'x');
  for (int i = 0; i < 3000; ++i) {
    const int fd = connect_nonblocking(sock);
    if (fd >= 0) {
      // MSG_NOSIGNAL: the daemon may already have closed its side (a full slot table,
      // an oversized line); that must be EPIPE here, never SIGPIPE ending the test.
      if (i % 3 == 0) (void)!::send(fd, "{\"cmd\":\"takeoff\"", 16, MSG_NOSIGNAL);
      if (i % 7 == 0) (void)!::send(fd, oversized.data(), oversized.size(), MSG_NOSIGNAL);
      ::close(fd);
    }
    if (i % 750 == 749) during.push_back(status_of(operator_client));
  }
  const Sample after = status_of(operator_client);

  // quadtrackctl right after the flood, as an operator would.
  const auto ctl = run_process(kCtl, {"--socket", sock, "status", "--json"}, 20s);
  INFO(ctl.out << ctl.err);
  CHECK(ctl.status.success());
  CHECK(ctl.out.find("\"state\":\"flying\"") != std::string::npos);

  for (const auto& s : during) CHECK(s.status["state"] == "flying");
  const double flood_rate = tick_rate(baseline, after);
  const auto misses = after.status["deadline_misses"].get<long long>() -
                      baseline.status["deadline_misses"].get<long long>();
  WARN("flood: held " << held.size() << " connections, 3000 churned; ticks/s " << baseline_rate
                      << " before, " << flood_rate << " during; deadline misses " << misses
                      << " during; d_m " << baseline.status["d_m"] << " -> "
                      << after.status["d_m"]);
  CHECK(held.size() > 8u);
  // The flight thread never serves the socket: a loaded machine may slow it, never halve it.
  CHECK(flood_rate > 0.5 * baseline_rate);
  CHECK_FALSE(saw(daemon, "failsafe", 200ms));

  CHECK(run_process(kCtl, {"--socket", sock, "land"}, 10s).status.success());
  CHECK(saw(daemon, "landing -> landed", 20s));
  daemon.signal(SIGTERM);
  const auto exit = daemon.wait(10s);
  REQUIRE(exit.has_value());
  CHECK(exit->success());
}
