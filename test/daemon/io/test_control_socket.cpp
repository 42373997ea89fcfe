#include <sys/stat.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <fstream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "control_test_support.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/daemon/io/control_protocol.hpp"
#include "quadtrack/daemon/io/control_socket.hpp"
#include "quadtrack/daemon/io/daemon_status.hpp"
#include "support/process.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using namespace std::chrono_literals;

namespace {

// The daemon's handler, faked: records what it was asked, answers like the daemon.
struct FakeDaemon {
  std::mutex mutex;
  std::vector<OperatorRequest> requests;

  ControlHandler handler() {
    return [this](const OperatorRequest& request) -> std::string {
      {
        std::lock_guard lock(mutex);
        requests.push_back(request);
      }
      switch (request.command) {
        case OperatorCommand::kStatus: {
          DaemonStatus s;
          set_text(s.state, "flying");
          set_text(s.mission, "square");
          set_text(s.realtime, "SCHED_FIFO 10");
          set_text(s.flight_log, "/tmp/flight.csv");
          s.d_m = 0.25;
          s.battery_pct = 77;
          s.latency_us_p99 = 321;
          s.deadline_misses = 2;
          return reply_ok(s);
        }
        case OperatorCommand::kHold:
          return reply_error("not flying");
        case OperatorCommand::kReset:
          throw std::runtime_error("boom");
        default:
          return reply_ok();
      }
    };
  }
  std::size_t count() {
    std::lock_guard lock(mutex);
    return requests.size();
  }
  OperatorRequest last() {
    std::lock_guard lock(mutex);
    return requests.back();
  }
};

ControlSocketSettings settings_at(const std::string& path, int max_clients = 8,
                                  double idle_s = 30.0) {
  ControlSocketSettings s;
  s.path = path;
  s.max_clients = max_clients;
  s.idle_timeout_s = idle_s;
  return s;
}

test::RunResult ctl(const std::vector<std::string>& args,
                    const std::vector<std::string>& env = {}) {
  return test::run_process(QUADTRACK_BINARY_DIR "/quadtrackctl", args, 30s, env);
}

}  // namespace

TEST_CASE("control_socket: quadtrackctl drives a server with a fake handler") {
  test::TempDir dir;
  const std::string path = dir.file("ctl.sock");
  FakeDaemon daemon;
  test::ServedControlSocket server(settings_at(path), daemon.handler());

  struct stat info {};
  REQUIRE(::stat(path.c_str(), &info) == 0);
  CHECK(S_ISSOCK(info.st_mode));
  CHECK((info.st_mode & 0777) == 0660);

  const auto human = ctl({"--socket", path, "status"});
  CHECK(human.status.success());
  CHECK(human.out.find("flying") != std::string::npos);
  CHECK(human.out.find("square") != std::string::npos);
  CHECK(human.out.find("SCHED_FIFO 10") != std::string::npos);

  const auto json = ctl({"--socket", path, "status", "--json"});
  REQUIRE(json.status.success());
  CHECK(std::count(json.out.begin(), json.out.end(), '\n') == 1);
  const auto j = nlohmann::json::parse(json.out);
  CHECK(j["state"] == "flying");
  CHECK(j["d_m"] == Approx(0.25));
  CHECK(j["deadline_misses"] == 2);
  CHECK(j["latency_us_p99"] == Approx(321));
  CHECK(daemon.last().json);

  // The socket from the environment.
  const auto takeoff = ctl({"takeoff"}, {"QUADTRACK_SOCKET=" + path});
  CHECK(takeoff.status.success());
  CHECK(daemon.last().command == OperatorCommand::kTakeoff);

  for (const auto& [word, command] : std::vector<std::pair<std::string, OperatorCommand>>{
           {"land", OperatorCommand::kLand}, {"emergency", OperatorCommand::kEmergency}}) {
    const auto r = ctl({"--socket", path, word});
    CHECK(r.status.success());
    CHECK(daemon.last().command == command);
  }
  const auto mission = ctl({"--socket", path, "mission", "square"});
  CHECK(mission.status.success());
  CHECK(daemon.last().command == OperatorCommand::kMission);
  CHECK(std::string(daemon.last().mission) == "square");

  // The daemon's refusal: exit 1 and its reason.
  const auto hold = ctl({"--socket", path, "hold"});
  CHECK(hold.status.exited);
  CHECK(hold.status.code == 1);
  CHECK(hold.err.find("not flying") != std::string::npos);

  // A handler that throws: an error reply, and the server goes on.
  const auto reset = ctl({"--socket", path, "reset"});
  CHECK(reset.status.code == 1);
  CHECK(reset.err.find("internal error") != std::string::npos);
  CHECK(ctl({"--socket", path, "status"}).status.success());
  CHECK(server.socket().counters().handler_errors == 1);

  // Usage errors never reach the daemon.
  const std::size_t before = daemon.count();
  CHECK(ctl({"--socket", path}).status.code == 64);
  CHECK(ctl({"--socket", path, "fly"}).status.code == 64);
  CHECK(ctl({"--socket", path, "mission"}).status.code == 64);
  CHECK(ctl({"--socket", path, "mission", "a/b"}).status.code == 64);
  CHECK(ctl({"--socket", path, "land", "now"}).status.code == 64);
  CHECK(daemon.count() == before);
}

TEST_CASE("control_socket: quadtrackctl says so when no daemon runs") {
  test::TempDir dir;
  const auto r = ctl({"--socket", dir.file("none.sock"), "status"});
  CHECK(r.status.exited);
  CHECK(r.status.code == 69);
  CHECK(r.err.find("quadtrackd is not running") != std::string::npos);
  CHECK(r.err.find(dir.file("none.sock")) != std::string::npos);
}

TEST_CASE("control_socket: malformed and unknown requests get an error and the link stays") {
  test::TempDir dir;
  FakeDaemon daemon;
  test::ServedControlSocket server(settings_at(dir.file("ctl.sock")), daemon.handler());
  test::RawClient client(dir.file("ctl.sock"));
  REQUIRE(client.connected());
  const std::vector<std::string> bad = {"garbage",           "{}",
                                        "{\"cmd\":\"fly\"}", "{\"cmd\":42}",
                                        "[\"land\"]",        "{\"cmd\":\"mission\"}",
                                        "\xff\xfe\x00\x01",  ""};
  for (const auto& line : bad) {
    INFO(line);
    REQUIRE(client.send(line + "\n"));
    const auto reply = client.read_line();
    REQUIRE(reply.has_value());
    const auto j = nlohmann::json::parse(*reply);
    CHECK(j["ok"] == false);
    CHECK_FALSE(j["error"].get<std::string>().empty());
  }
  CHECK(daemon.count() == 0);
  CHECK(server.socket().counters().bad_requests == bad.size());

  // Several requests in one write, CRLF endings: answered in order.
  REQUIRE(client.send("{\"cmd\":\"takeoff\"}\r\n{\"cmd\":\"land\"}\n{\"cmd\":\"status\"}\n"));
  for (int i = 0; i < 3; ++i) {
    const auto reply = client.read_line();
    REQUIRE(reply.has_value());
    CHECK(nlohmann::json::parse(*reply)["ok"] == true);
  }
  CHECK(daemon.count() == 3);
}

TEST_CASE("control_socket: a huge line is refused and the server still answers") {
  test::TempDir dir;
  FakeDaemon daemon;
  test::ServedControlSocket server(settings_at(dir.file("ctl.sock")), daemon.handler());

  for (const bool with_newline : {false, true}) {
    test::RawClient huge(dir.file("ctl.sock"));
    REQUIRE(huge.connected());
    // The server reads only its limit, answers and closes: the send may fail part-way.
    std::string line(1 << 20, 'x');
    if (with_newline) line = "{\"cmd\":\"" + std::string(kMaxRequestBytes, 'a') + "\"}\n";
    huge.send(line);
    const auto reply = huge.read_line();
    REQUIRE(reply.has_value());
    const auto j = nlohmann::json::parse(*reply);
    CHECK(j["ok"] == false);
    CHECK(j["error"].get<std::string>().find("too long") != std::string::npos);
    CHECK(huge.closed_by_peer());
  }
  CHECK(server.socket().counters().oversized == 2);
  // Exactly at the limit is fine (then refused as an unknown field, not as too long).
  test::RawClient at_limit(dir.file("ctl.sock"));
  std::string padded = "{\"cmd\":\"land\",\"x\":\"";
  padded += std::string(kMaxRequestBytes - padded.size() - 2, 'p') + "\"}";
  REQUIRE(padded.size() == kMaxRequestBytes);
  REQUIRE(at_limit.send(padded + "\r\n"));
  const auto reply = at_limit.read_line();
  REQUIRE(reply.has_value());
  CHECK(nlohmann::json::parse(*reply)["error"] == "unknown field for this command");

  test::RawClient after(dir.file("ctl.sock"));
  REQUIRE(after.send("{\"cmd\":\"status\"}\n"));
  const auto status = after.read_line();
  REQUIRE(status.has_value());
  CHECK(nlohmann::json::parse(*status)["status"]["state"] == "flying");
}

TEST_CASE("control_socket: a flood of connections is refused cleanly") {
  test::TempDir dir;
  FakeDaemon daemon;
  const int kMax = 4;
  test::ServedControlSocket server(settings_at(dir.file("ctl.sock"), kMax), daemon.handler());

  std::vector<std::unique_ptr<test::RawClient>> held;
  for (int i = 0; i < kMax; ++i) {
    held.push_back(std::make_unique<test::RawClient>(dir.file("ctl.sock")));
    REQUIRE(held.back()->connected());
    // A round trip makes sure the server has accepted this one before the next.
    REQUIRE(held.back()->send("{\"cmd\":\"land\"}\n"));
    REQUIRE(held.back()->read_line().has_value());
  }
  int refused = 0;
  for (int i = 0; i < 64; ++i) {
    test::RawClient extra(dir.file("ctl.sock"));
    if (!extra.connected()) continue;  // backlog full: also a clean refusal
    const auto reply = extra.read_line();
    REQUIRE(reply.has_value());
    CHECK(nlohmann::json::parse(*reply)["error"] == "too many clients");
    CHECK(extra.closed_by_peer());
    ++refused;
  }
  CHECK(refused > 0);
  CHECK(server.socket().counters().refused == static_cast<std::uint64_t>(refused));
  // The held clients are still served.
  for (auto& c : held) {
    REQUIRE(c->send("{\"cmd\":\"status\"}\n"));
    CHECK(c->read_line().has_value());
  }
  held.clear();
  // Slots free again once they leave.
  bool served = false;
  for (int attempt = 0; attempt < 200 && !served; ++attempt) {
    test::RawClient again(dir.file("ctl.sock"));
    again.send("{\"cmd\":\"status\"}\n");
    const auto reply = again.read_line();
    served = reply && nlohmann::json::parse(*reply)["ok"] == true;
    if (!served) std::this_thread::sleep_for(10ms);
  }
  CHECK(served);
}

TEST_CASE("control_socket: a client that does not read stalls only itself - idle ones are closed") {
  test::TempDir dir;
  FakeDaemon daemon;
  test::ServedControlSocket server(settings_at(dir.file("ctl.sock"), 8, 0.3), daemon.handler());

  // Sends status requests and never reads: its replies fill the socket buffers.
  test::RawClient hog(dir.file("ctl.sock"));
  std::string many;
  for (int i = 0; i < 200; ++i) many += "{\"cmd\":\"status\"}\n";
  for (int i = 0; i < 20; ++i) hog.send(many);

  test::RawClient other(dir.file("ctl.sock"));
  REQUIRE(other.send("{\"cmd\":\"takeoff\"}\n"));
  const auto reply = other.read_line();
  REQUIRE(reply.has_value());
  CHECK(nlohmann::json::parse(*reply)["ok"] == true);

  // A silent client is closed by the idle timeout.
  test::RawClient silent(dir.file("ctl.sock"));
  REQUIRE(silent.connected());
  CHECK(silent.closed_by_peer(20s));
  CHECK(server.socket().counters().idle_closed >= 1);
}

TEST_CASE("control_socket: stale socket files are replaced - live ones and other files are not") {
  test::TempDir dir;
  const std::string path = dir.file("ctl.sock");
  FakeDaemon daemon;
  {
    // A socket file nobody listens on, as a crashed daemon leaves it.
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
    REQUIRE(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0);
    ::close(fd);
  }
  {
    test::ServedControlSocket server(settings_at(path), daemon.handler());
    test::RawClient client(path);
    REQUIRE(client.send("{\"cmd\":\"status\"}\n"));
    CHECK(client.read_line().has_value());

    // A second daemon on the same path refuses to start and leaves the first alone.
    asio::io_context io;
    ControlSocket second(io, settings_at(path), daemon.handler());
    CHECK_THROWS_WITH(second.start(), Catch::Contains("another quadtrackd"));
    test::RawClient still(path);
    REQUIRE(still.send("{\"cmd\":\"status\"}\n"));
    CHECK(still.read_line().has_value());
  }
  CHECK_FALSE(std::filesystem::exists(path));  // stop() removed it

  const std::string plain = dir.file("not-a-socket");
  { std::ofstream(plain) << "keep me"; }
  asio::io_context io;
  ControlSocket socket(io, settings_at(plain), daemon.handler());
  CHECK_THROWS_WITH(socket.start(), Catch::Contains("not a socket"));
  CHECK(std::filesystem::exists(plain));

  ControlSocket nowhere(io, settings_at(dir.file("missing/dir/ctl.sock")), daemon.handler());
  CHECK_THROWS_WITH(nowhere.start(), Catch::Contains("cannot bind"));
}

TEST_CASE("control_socket: settings are validated with the key named") {
  const auto from = [](const std::string& yaml) {
    return ControlSocketSettings::from_config(config::Config::from_string(yaml));
  };
  const auto defaults = from("{}");
  CHECK(defaults.path == "/run/quadtrack/ctl.sock");
  CHECK(from("daemon: {socket: /tmp/x.sock}").path == "/tmp/x.sock");
  const auto error_key = [&](const std::string& yaml) {
    try {
      from(yaml);
    } catch (const config::ConfigError& e) {
      return e.key();
    }
    return std::string("no error");
  };
  CHECK(error_key("daemon: {socket: \"\"}") == "daemon.socket");
  CHECK(error_key("daemon: {socket: /" + std::string(120, 'a') + "}") == "daemon.socket");
  CHECK(error_key("daemon: {socket: [1, 2]}") == "daemon.socket");
  CHECK(error_key("daemon: {control: {max_clients: 0}}") == "daemon.control.max_clients");
  CHECK(error_key("daemon: {control: {idle_timeout_s: nope}}") == "daemon.control.idle_timeout_s");
  CHECK(error_key("daemon: {control: {request_timeout_s: 0}}") ==
        "daemon.control.request_timeout_s");
  // Room for the urgent socket beside it: 99 bytes fit, 100 do not.
  CHECK(from("daemon: {socket: /" + std::string(98, 'a') + "}").path.size() == 99);
  CHECK(error_key("daemon: {socket: /" + std::string(99, 'a') + "}") == "daemon.socket");
}

TEST_CASE("control_socket: config/default.yaml documents the keys it reads") {
  const auto cfg = config::Config::from_file(QUADTRACK_SOURCE_DIR "/config/default.yaml");
  const auto s = ControlSocketSettings::from_config(cfg);
  CHECK(s.path == ControlSocketSettings{}.path);
  CHECK(s.max_clients == ControlSocketSettings{}.max_clients);
  CHECK(s.idle_timeout_s == ControlSocketSettings{}.idle_timeout_s);
  CHECK(s.request_timeout_s == ControlSocketSettings{}.request_timeout_s);
  CHECK(cfg.has("daemon.socket"));
  CHECK_NOTHROW(cfg.reject_unknown({"daemon.control"}));
}
