#include <stdlib.h>

#include <catch2/catch.hpp>
#include <string>

#include "control_test_support.hpp"
#include "quadtrack/daemon/io/systemd_notify.hpp"
#include "support/datagram_listener.hpp"

using namespace quadtrack;
using namespace std::chrono_literals;

using NotifyListener = quadtrack::test::DatagramListener;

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
