#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <optional>
#include <string>

#include "control_test_support.hpp"
#include "quadtrack/daemon/io/systemd_notify.hpp"

using namespace quadtrack;
using namespace std::chrono_literals;

namespace {

// A NOTIFY_SOCKET as systemd provides it: a datagram socket bound to a path.
class NotifyListener {
 public:
  explicit NotifyListener(const std::string& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
    bound_ = ::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0;
  }
  ~NotifyListener() { ::close(fd_); }
  bool bound() const { return bound_; }
  std::optional<std::string> next(std::chrono::milliseconds timeout = 5s) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return std::nullopt;
    char buffer[1024];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
    if (n < 0) return std::nullopt;
    return std::string(buffer, static_cast<std::size_t>(n));
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
};

}  // namespace

TEST_CASE("systemd_notify: messages reach NOTIFY_SOCKET") {
  test::TempDir dir;
  NotifyListener listener(dir.file("notify"));
  REQUIRE(listener.bound());
  ::setenv("NOTIFY_SOCKET", dir.file("notify").c_str(), 1);
  ::setenv("WATCHDOG_USEC", "3000000", 1);
  ::unsetenv("WATCHDOG_PID");
  daemon::SystemdNotifier notifier;
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  REQUIRE(notifier.enabled());
  CHECK(notifier.watchdog_interval() == 1500ms);

  // sd_notify reads NOTIFY_SOCKET at each call: set it for the calls.
  ::setenv("NOTIFY_SOCKET", dir.file("notify").c_str(), 1);
  CHECK(notifier.ready());
  CHECK(listener.next() == std::optional<std::string>("READY=1"));
  CHECK(notifier.status("flying square d=0.10m\nsecond line"));
  CHECK(listener.next() == std::optional<std::string>("STATUS=flying square d=0.10m second line"));
  CHECK(notifier.watchdog_if_progress(10));
  CHECK(listener.next() == std::optional<std::string>("WATCHDOG=1"));
  CHECK_FALSE(notifier.watchdog_if_progress(10));  // the loop is stuck: no ping
  CHECK_FALSE(listener.next(100ms).has_value());
  CHECK(notifier.watchdog_if_progress(11));
  CHECK(listener.next() == std::optional<std::string>("WATCHDOG=1"));
  CHECK(notifier.stopping());
  CHECK(listener.next() == std::optional<std::string>("STOPPING=1"));
  ::unsetenv("NOTIFY_SOCKET");
}

TEST_CASE("systemd_notify: without NOTIFY_SOCKET nothing is sent") {
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  daemon::SystemdNotifier notifier;
  CHECK_FALSE(notifier.enabled());
  CHECK(notifier.watchdog_interval() == 0us);
  CHECK_FALSE(notifier.ready());
  CHECK_FALSE(notifier.watchdog());
  CHECK_FALSE(notifier.status("x"));
}
