// The control socket against a hostile local client (docs/security.md): its
// file mode whatever the umask, what it does with a symlink at its path, NUL
// bytes and invalid UTF-8, a request cut by end of stream or trickled in a byte
// at a time, and a flood of hundreds of connections held at once or churned.
#include <sys/stat.h>
#include <sys/types.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "control_test_support.hpp"
#include "quadtrack/daemon/io/control_protocol.hpp"
#include "quadtrack/daemon/io/control_socket.hpp"
#include "support/process.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using namespace std::chrono_literals;

namespace {

// Counts the requests that reached it (none of the hostile ones may).
struct CountingHandler {
  std::atomic<int> calls{0};
  ControlHandler handler() {
    return [this](const OperatorRequest&) {
      ++calls;
      return reply_ok();
    };
  }
};

ControlSocketSettings at(const std::string& path, int max_clients = 8, double idle_s = 30.0) {
  ControlSocketSettings s;
  s.path = path;
  s.max_clients = max_clients;
  s.idle_timeout_s = idle_s;
  return s;
}

// An error reply that is valid JSON with a reason.
bool is_error_reply(const std::optional<std::string>& line) {
  if (!line) return false;
  const auto j = nlohmann::json::parse(*line, nullptr, false);
  return j.is_object() && j.value("ok", true) == false && !j.value("error", std::string()).empty();
}

std::size_t open_descriptors() {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator("/proc/self/fd"))
    ++n;
  return n;
}

template <class Done>
bool eventually(Done&& done, std::chrono::milliseconds limit = 10s) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

}  // namespace

TEST_CASE("control_socket abuse: mode 0660 whatever the process umask") {
  test::TempDir dir;
  CountingHandler h;
  for (const mode_t mask : {0000, 0022, 0077, 0777}) {
    INFO("umask " << std::oct << mask);
    const mode_t old = ::umask(mask);
    {
      test::ServedControlSocket server(at(dir.file("ctl.sock")), h.handler());
      ::umask(old);
      struct stat info {};
      REQUIRE(::stat(dir.file("ctl.sock").c_str(), &info) == 0);
      CHECK((info.st_mode & 0777) == 0660);  // group operators yes, others never
      CHECK((info.st_mode & S_IWOTH) == 0);
    }
    ::umask(old);
  }
}

TEST_CASE("control_socket abuse: a symlink at the path is refused and left alone") {
  test::TempDir dir;
  CountingHandler h;
  const std::string link = dir.file("ctl.sock");
  asio::io_context io;

  SECTION("to a regular file") {
    const std::string target = dir.file("precious");
    { std::ofstream(target) << "keep me"; }
    std::filesystem::create_symlink(target, link);
    ControlSocket socket(io, at(link), h.handler());
    CHECK_THROWS_WITH(socket.start(), Catch::Contains("not a socket"));
    CHECK(std::filesystem::is_symlink(link));
    std::ifstream in(target);
    std::string text;
    std::getline(in, text);
    CHECK(text == "keep me");
  }
  SECTION("dangling: the target is never created") {
    const std::string target = dir.file("elsewhere.sock");
    std::filesystem::create_symlink(target, link);
    ControlSocket socket(io, at(link), h.handler());
    CHECK_THROWS_WITH(socket.start(), Catch::Contains("not a socket"));
    CHECK_FALSE(std::filesystem::exists(target));
    CHECK(std::filesystem::is_symlink(link));
  }
  SECTION("to a live daemon's socket: that daemon keeps serving") {
    const std::string live = dir.file("live.sock");
    test::ServedControlSocket server(at(live), h.handler());
    std::filesystem::create_symlink(live, link);
    ControlSocket socket(io, at(link), h.handler());
    CHECK_THROWS_WITH(socket.start(), Catch::Contains("not a socket"));
    test::RawClient client(live);
    REQUIRE(client.send("{\"cmd\":\"status\"}\n"));
    CHECK(client.read_line() == std::string("{\"ok\":true}"));
  }
}

TEST_CASE("control_socket abuse: NUL bytes - invalid UTF-8 - binary get an error and no handler") {
  test::TempDir dir;
  CountingHandler h;
  test::ServedControlSocket server(at(dir.file("ctl.sock")), h.handler());
  test::RawClient client(dir.file("ctl.sock"));
  REQUIRE(client.connected());

  using namespace std::string_literals;  // "..."s keeps embedded NULs
  std::string binary;
  for (int b = 0; b < 256; ++b)
    if (b != '\n') binary += static_cast<char>(b);
  const std::vector<std::string> hostile = {
      "{\"cmd\":\"sta\0tus\"}"s,                          // NUL inside the string
      "\0{\"cmd\":\"status\"}"s,                          // NUL before
      "{\"cmd\":\"status\"}\0"s,                          // NUL after
      "{\"cmd\":\"status\\u0000\"}",                      // an escaped NUL
      "{\"cmd\":\"mission\",\"name\":\"sq\\u0000are\"}",  // NUL in a mission name
      "{\"cmd\":\"\xff\xfe\"}",                           // not UTF-8
      "{\"cmd\":\"mission\",\"name\":\"\xc3\x28\"}",      // a broken sequence
      "{\"cmd\":\"\xc0\xaf\"}",                           // an overlong encoding
      "{\"cmd\":\"%s%n%x{}{}\"}",                         // format directives: plain text
      binary,
  };
  for (const auto& line : hostile) {
    INFO(nlohmann::json(line).dump(-1, ' ', true, nlohmann::json::error_handler_t::replace));
    REQUIRE(client.send(line + "\n"));
    CHECK(is_error_reply(client.read_line()));
  }
  CHECK(h.calls == 0);
  CHECK(server.socket().counters().bad_requests == hostile.size());
  // The link is still good.
  REQUIRE(client.send("{\"cmd\":\"status\"}\n"));
  CHECK(client.read_line() == std::string("{\"ok\":true}"));
}

TEST_CASE("control_socket abuse: a request cut by end of stream is answered - never handled") {
  test::TempDir dir;
  CountingHandler h;
  test::ServedControlSocket server(at(dir.file("ctl.sock")), h.handler());
  test::RawClient client(dir.file("ctl.sock"));
  REQUIRE(client.send("{\"cmd\":\"takeoff\"}"));  // complete JSON, but no newline
  client.shutdown_write();
  const auto reply = client.read_line();
  CHECK(is_error_reply(reply));
  CHECK(reply.value_or("").find("incomplete") != std::string::npos);
  CHECK(client.closed_by_peer());
  CHECK(h.calls == 0);
  CHECK(server.socket().counters().bad_requests == 1);
}

TEST_CASE("control_socket abuse: a request trickled a byte at a time is closed by the timeout") {
  test::TempDir dir;
  CountingHandler h;
  const double idle_s = 0.3;
  test::ServedControlSocket server(at(dir.file("ctl.sock"), 8, idle_s), h.handler());
  test::RawClient slow(dir.file("ctl.sock"));
  REQUIRE(slow.connected());
  // 200 bytes 50 ms apart: 10 s, over 30 times the timeout, each byte well within it.
  const std::string request = "{\"cmd\":\"status\"" + std::string(183, ' ') + "}\n";
  REQUIRE(request.size() == 200);
  bool closed = false;
  std::size_t sent = 0;
  for (; sent < request.size() && !closed; ++sent) {
    if (!slow.send(request.substr(sent, 1))) break;  // the server closed it
    closed = slow.closed_by_peer(50ms);
  }
  CHECK((closed || sent < request.size()));
  CHECK(h.calls == 0);
  CHECK(server.socket().counters().idle_closed == 1);
}

TEST_CASE("control_socket abuse: hundreds of connections held - then churn - the server recovers") {
  test::TempDir dir;
  CountingHandler h;
  const int kMax = 8;
  const std::string path = dir.file("ctl.sock");
  test::ServedControlSocket server(at(path, kMax), h.handler());

  // An operator connected before the flood keeps being served through it.
  test::RawClient operator_client(path);
  REQUIRE(operator_client.send("{\"cmd\":\"status\"}\n"));
  REQUIRE(operator_client.read_line().has_value());
  const std::size_t baseline_fds = open_descriptors();

  std::vector<int> flood;
  int failed = 0;
  for (int i = 0; i < 500; ++i) {
    const int fd = test::connect_nonblocking(path);
    if (fd >= 0)
      flood.push_back(fd);
    else
      ++failed;  // the backlog was full at that instant: refused by the kernel
  }
  INFO("held " << flood.size() << ", refused by the kernel " << failed);
  CHECK(flood.size() > static_cast<std::size_t>(kMax));
  // Each silent newcomer evicts the oldest silent one; the operator, served
  // already, is never evicted.
  CHECK(eventually([&] {
    const auto c = server.socket().counters();
    return c.refused + c.evicted + kMax >= flood.size();
  }));
  CHECK(server.socket().counters().evicted > 0);
  CHECK(server.socket().clients() <= static_cast<std::size_t>(kMax));
  for (int i = 0; i < 5; ++i) {
    REQUIRE(operator_client.send("{\"cmd\":\"status\"}\n"));
    CHECK(operator_client.read_line() == std::string("{\"ok\":true}"));
  }
  for (const int fd : flood) ::close(fd);
  flood.clear();

  // Connect/close churn, some of it with hostile bytes.
  for (int i = 0; i < 2000; ++i) {
    const int fd = test::connect_nonblocking(path);
    if (fd < 0) continue;
    if (i % 3 == 0) (void)!::write(fd, "{\"cmd\":", 7);
    if (i % 5 == 0) (void)!::write(fd, std::string(2048, 'x').data(), 2048);
    ::close(fd);
  }
  CHECK(server.socket().clients() <= static_cast<std::size_t>(kMax));

  // Everything the flood opened is closed again on the server's side.
  CHECK(eventually([&] { return server.socket().clients() == 1; }));
  CHECK(eventually([&] { return open_descriptors() == baseline_fds; }));
  const auto land =
      test::run_process(QUADTRACK_BINARY_DIR "/quadtrackctl", {"--socket", path, "land"}, 30s);
  CHECK(land.status.success());
  REQUIRE(operator_client.send("{\"cmd\":\"status\"}\n"));
  CHECK(operator_client.read_line() == std::string("{\"ok\":true}"));
  CHECK(h.calls == 7 + 1);
}

TEST_CASE("control_socket abuse: quadtrackctl retries while all slots are taken") {
  test::TempDir dir;
  CountingHandler h;
  const std::string path = dir.file("ctl.sock");
  test::ServedControlSocket server(at(path, 1), h.handler());
  auto holder = std::make_unique<test::RawClient>(path);
  REQUIRE(holder->send("{\"cmd\":\"land\"}\n"));
  REQUIRE(holder->read_line().has_value());
  // The only slot is held for 0.5 s (by a client that was served: it is not
  // evicted); quadtrackctl is refused, retries, then is served. (takeoff: land
  // and emergency take the urgent socket, which has no slots.)
  std::thread release([&] {
    std::this_thread::sleep_for(500ms);
    holder.reset();
  });
  const auto r =
      test::run_process(QUADTRACK_BINARY_DIR "/quadtrackctl", {"--socket", path, "takeoff"}, 30s);
  release.join();
  INFO(r.out << r.err);
  CHECK(r.status.success());
  CHECK(h.calls == 2);
  CHECK(server.socket().counters().refused >= 1);
}

TEST_CASE(
    "control_socket abuse: land and emergency get through the urgent socket - every slot held") {
  test::TempDir dir;
  CountingHandler h;
  const std::string path = dir.file("ctl.sock");
  auto settings = at(path, 2);
  settings.request_timeout_s = 60;  // the half requests hold their slots for the whole test
  test::ServedControlSocket server(settings, h.handler());
  const std::string urgent = urgent_socket_path(path);
  REQUIRE(server.socket().urgent_path() == urgent);
  struct stat info {};
  REQUIRE(::stat(urgent.c_str(), &info) == 0);
  CHECK(S_ISSOCK(info.st_mode));
  CHECK((info.st_mode & 0777) == 0660);

  // Both slots held mid-request: not evictable; a third stream client is refused.
  std::vector<std::unique_ptr<test::RawClient>> held;
  for (int i = 0; i < 2; ++i) {
    held.push_back(std::make_unique<test::RawClient>(path));
    REQUIRE(held.back()->send("{\"cmd\":"));
  }
  REQUIRE(eventually([&] { return server.socket().clients() == 2; }));
  test::RawClient third(path);
  CHECK(third.read_line().value_or("").find("too many clients") != std::string::npos);

  // The urgent socket answers land and emergency, and only those.
  CHECK(test::urgent_request(urgent, "{\"cmd\":\"emergency\"}\n") == std::string("{\"ok\":true}"));
  CHECK(test::urgent_request(urgent, "{\"cmd\":\"land\"}") == std::string("{\"ok\":true}"));
  CHECK(h.calls == 2);
  const auto status = test::urgent_request(urgent, "{\"cmd\":\"status\"}\n");
  CHECK(is_error_reply(status));
  CHECK(status.value_or("").find("land and emergency only") != std::string::npos);
  CHECK(is_error_reply(test::urgent_request(urgent, "{\"cmd\":\"land\",\"cmd\":\"takeoff\"}")));
  CHECK(is_error_reply(test::urgent_request(urgent, std::string(3000, 'x'))));
  CHECK(is_error_reply(test::urgent_request(urgent, "")));
  CHECK(h.calls == 2);
  // quadtrackctl takes the urgent socket for both.
  for (const char* command : {"emergency", "land"}) {
    const auto r =
        test::run_process(QUADTRACK_BINARY_DIR "/quadtrackctl", {"--socket", path, command}, 30s);
    INFO(command << ": " << r.out << r.err);
    CHECK(r.status.success());
  }
  CHECK(h.calls == 4);
  const auto c = server.socket().counters();
  CHECK(c.urgent_requests == 4);
  CHECK(c.urgent_refused == 4);
  // The held clients were never dropped for it.
  CHECK(server.socket().clients() == 2);
}

TEST_CASE(
    "control_socket abuse: a half request is closed at the request timeout - silent ones evicted") {
  test::TempDir dir;
  CountingHandler h;
  const std::string path = dir.file("ctl.sock");
  auto settings = at(path, 1, 60.0);
  settings.request_timeout_s = 0.2;
  test::ServedControlSocket server(settings, h.handler());

  // Half a request: closed long before the 60 s idle timeout.
  test::RawClient half(path);
  REQUIRE(half.send("{\"cmd\":\"sta"));
  CHECK(half.closed_by_peer(20s));
  CHECK(server.socket().counters().idle_closed == 1);
  REQUIRE(eventually([&] { return server.socket().clients() == 0; }));

  // A silent client is evicted by a newcomer, which is then served.
  test::RawClient silent(path);
  REQUIRE(eventually([&] { return server.socket().clients() == 1; }));
  test::RawClient newcomer(path);
  CHECK(silent.closed_by_peer(20s));
  REQUIRE(newcomer.send("{\"cmd\":\"status\"}\n"));
  CHECK(newcomer.read_line() == std::string("{\"ok\":true}"));
  CHECK(server.socket().counters().evicted == 1);
  // Served, it keeps its slot: the next one is refused.
  test::RawClient late(path);
  CHECK(late.read_line().value_or("").find("too many clients") != std::string::npos);
  REQUIRE(newcomer.send("{\"cmd\":\"status\"}\n"));
  CHECK(newcomer.read_line() == std::string("{\"ok\":true}"));
  CHECK(server.socket().counters().evicted == 1);
}
