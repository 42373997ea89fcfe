// The mocap link warnings on virtual time.
#include <catch2/catch.hpp>
#include <chrono>
#include <cstring>
#include <string>

#include "quadtrack/daemon/mocap_watch.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using namespace std::chrono_literals;

namespace {

mocap::ClientSettings client(const char* tracker, std::int32_t sensor) {
  mocap::ClientSettings c;
  c.server.host = "127.0.0.1";
  c.server.port = 3883;
  c.subscriptions = {{tracker, sensor}};
  return c;
}

struct Watch {
  MocapWatch watch{client("drone1", 0), MocapWatchSettings{}};
  TimePoint t0 = TimePoint{} + 100s;
  std::string no_report, unreachable;
  void at(Duration since_t0, mocap::LinkState state, std::uint64_t attempts, bool has_pose = false,
          double pose_age_s = 0, const mocap::IgnoredTrackers* ignored = nullptr) {
    MocapWatchInput in;
    in.now = t0 + since_t0;
    in.state = state;
    in.attempts = attempts;
    in.has_pose = has_pose;
    in.pose_age_s = pose_age_s;
    in.ignored = ignored;
    watch.update(in, no_report, unreachable);
  }
};

constexpr auto kLinked = mocap::LinkState::kLinked;
constexpr auto kRequesting = mocap::LinkState::kRequesting;

}  // namespace

TEST_CASE("mocap watch: linked without a report for the tracker for 2 s names what was seen") {
  Watch w;
  mocap::IgnoredTrackers ignored;
  std::strcpy(ignored.entries[0].name, "drone2");
  ignored.entries[1].sensor = 1;
  std::strcpy(ignored.entries[1].name, "drone1");
  ignored.count = 2;
  w.at(0s, kLinked, 1, false, 0, &ignored);
  CHECK(w.no_report.empty());
  w.at(1900ms, kLinked, 1, false, 0, &ignored);
  CHECK(w.no_report.empty());
  w.at(2s, kLinked, 1, false, 0, &ignored);
  INFO(w.no_report);
  CHECK(w.no_report.find("no report for tracker 'drone1' sensor 0") != std::string::npos);
  CHECK(w.no_report.find("'drone2' sensor 0, 'drone1' sensor 1") != std::string::npos);
  CHECK(w.no_report.find("mocap.tracker") != std::string::npos);
  CHECK(w.unreachable.empty());
  w.at(5s, kLinked, 1, false, 0, &ignored);  // rate-limited: once per 10 s
  CHECK(w.no_report.empty());
  w.at(12s, kLinked, 1, false, 0, &ignored);
  CHECK_FALSE(w.no_report.empty());
  w.at(13s, kLinked, 1, true, 0.01, &ignored);  // reports arrive: quiet
  CHECK(w.no_report.empty());
  w.at(15s, kLinked, 1, true, 2.0, &ignored);  // stopped again for 2 s: at once
  CHECK(w.no_report.find("for 2.0 s") != std::string::npos);
  // No tracker at all from the server.
  Watch empty;
  empty.at(0s, kLinked, 1);
  empty.at(3s, kLinked, 1);
  CHECK(empty.no_report.find("reports no tracker at all") != std::string::npos);
}

TEST_CASE("mocap watch: a sender name with a newline and ESC is escaped in the warning") {
  Watch w;
  mocap::IgnoredTrackers ignored;
  // What a hostile server could name a tracker: a forged log line and a terminal escape.
  std::strcpy(ignored.entries[0].name, "x\n2026-01-01 [error] forged\x1b[2J'q'\\");
  ignored.count = 1;
  w.at(0s, kLinked, 1, false, 0, &ignored);
  w.at(3s, kLinked, 1, false, 0, &ignored);
  INFO(w.no_report);
  CHECK(w.no_report.find('\n') == std::string::npos);
  CHECK(w.no_report.find('\x1b') == std::string::npos);
  CHECK(w.no_report.find("'x\\x0a2026-01-01 [error] forged\\x1b[2J\\x27q\\x27\\x5c' sensor 0") !=
        std::string::npos);
  for (const char c : w.no_report) CHECK((c >= 0x20 && c < 0x7f));
}

TEST_CASE(
    "mocap watch: still unreachable after N attempts - rate-limited - counted from the last link") {
  Watch w;
  for (std::uint64_t a = 0; a < 5; ++a) {
    w.at(std::chrono::seconds(a), kRequesting, a);
    CHECK(w.unreachable.empty());
  }
  w.at(5s, kRequesting, 5);
  INFO(w.unreachable);
  CHECK(w.unreachable.find("127.0.0.1:3883 still unreachable after 5 attempts") !=
        std::string::npos);
  w.at(6s, kRequesting, 6);
  CHECK(w.unreachable.empty());
  w.at(15s, kRequesting, 15);
  CHECK(w.unreachable.find("after 15 attempts") != std::string::npos);
  w.at(16s, kLinked, 16);  // linked: quiet, and attempts count from here
  CHECK(w.unreachable.empty());
  w.at(17s, kRequesting, 20);
  CHECK(w.unreachable.empty());
  w.at(18s, kRequesting, 21);
  CHECK(w.unreachable.find("after 5 attempts") != std::string::npos);
  CHECK(w.no_report.empty());  // not linked: not this warning
}

TEST_CASE("mocap watch: connection attempts from the client counters") {
  mocap::ClientCounters c;
  c.requests_sent = 3;
  c.drops[static_cast<std::size_t>(mocap::DropReason::kConnectFailed)] = 2;
  c.drops[static_cast<std::size_t>(mocap::DropReason::kTimeout)] = 1;
  c.drops[static_cast<std::size_t>(mocap::DropReason::kClosed)] = 7;  // a link that was up
  CHECK(connection_attempts(c) == 6);
}
