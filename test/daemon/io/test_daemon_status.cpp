#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <type_traits>

#include "quadtrack/common/latest_value.hpp"
#include "quadtrack/daemon/io/daemon_status.hpp"

using namespace quadtrack::daemon;

static_assert(std::is_trivially_copyable_v<DaemonStatus>);

TEST_CASE("daemon_status: to_json carries the fields of status --json") {
  DaemonStatus s;
  set_text(s.state, "flying");
  set_text(s.mission, "square");
  set_text(s.realtime, "SCHED_FIFO 50, mlockall");
  set_text(s.flight_log, "/var/log/quadtrack/flight-20261215-200000.csv");
  s.d_m = 0.125;
  s.battery_pct = 81;
  s.pose_age_ms = 4.5;
  s.navdata_age_ms = 12;
  s.latency_us_p50 = 150;
  s.latency_us_p99 = 420;
  s.jitter_us_p99 = 300;
  s.compute_us_p99 = 90;
  s.deadline_misses = 3;
  s.ticks = 6000;
  s.airborne_ticks = 4000;
  s.flight_log_rows = 3990;
  s.flight_log_dropped = 10;
  s.at_datagrams = 501;
  s.mocap_datagrams = 800;

  const auto j = nlohmann::json::parse(to_json(s));
  for (const char* key : {"state", "mission", "d_m", "battery_pct", "pose_age_ms", "navdata_age_ms",
                          "latency_us_p50", "latency_us_p99", "jitter_us_p99", "compute_us_p99",
                          "deadline_misses", "realtime", "flight_log"}) {
    INFO(key);
    CHECK(j.contains(key));
  }
  CHECK(j["state"] == "flying");
  CHECK(j["mission"] == "square");
  CHECK(j["realtime"] == "SCHED_FIFO 50, mlockall");
  CHECK(j["flight_log"] == "/var/log/quadtrack/flight-20261215-200000.csv");
  CHECK(j["d_m"] == Approx(0.125));
  CHECK(j["battery_pct"] == Approx(81));
  CHECK(j["pose_age_ms"] == Approx(4.5));
  CHECK(j["navdata_age_ms"] == Approx(12));
  CHECK(j["latency_us_p50"] == Approx(150));
  CHECK(j["latency_us_p99"] == Approx(420));
  CHECK(j["jitter_us_p99"] == Approx(300));
  CHECK(j["compute_us_p99"] == Approx(90));
  CHECK(j["deadline_misses"] == 3);
  CHECK(j["ticks"] == 6000);
  CHECK(j["airborne_ticks"] == 4000);  // tools/soak: rows written + dropped
  CHECK(j["flight_log_rows"] == 3990);
  CHECK(j["flight_log_dropped"] == 10);
  CHECK(j["at_datagrams"] == 501);  // what --record's pcap holds, for comparison
  CHECK(j["mocap_datagrams"] == 800);
  CHECK(j["send_errors"] == 0);
}

TEST_CASE("daemon_status: unterminated text - bad bytes and NaN still give valid JSON") {
  DaemonStatus s;
  std::memset(s.state, 'x', sizeof s.state);  // no NUL at all
  std::memset(s.flight_log, '\xff', sizeof s.flight_log - 1);
  s.d_m = std::numeric_limits<double>::quiet_NaN();
  s.battery_pct = std::numeric_limits<double>::infinity();
  std::string text;
  REQUIRE_NOTHROW(text = to_json(s));
  const auto j = nlohmann::json::parse(text);
  CHECK(j["state"].get<std::string>() == std::string(sizeof s.state, 'x'));
  CHECK(j["d_m"].is_null());
  CHECK(j["battery_pct"].is_null());

  char line[64];
  const std::size_t n = format_summary(s, line, sizeof line);
  CHECK(n == std::strlen(line));
  CHECK(n < sizeof line);
}

TEST_CASE("daemon_status: set_text truncates and terminates") {
  char field[8];
  set_text(field, "landing now");
  CHECK(std::string(field) == "landing");
  set_text(field, "");
  CHECK(std::string(field).empty());
}

TEST_CASE("daemon_status: the summary line names state - mission and figures") {
  DaemonStatus s;
  set_text(s.state, "flying");
  set_text(s.mission, "square");
  s.d_m = 0.12;
  s.battery_pct = 81;
  s.latency_us_p99 = 240;
  s.deadline_misses = 2;
  char line[256];
  format_summary(s, line, sizeof line);
  const std::string text = line;
  CHECK(text.rfind("flying square ", 0) == 0);
  CHECK(text.find("d=0.12m") != std::string::npos);
  CHECK(text.find("battery=81%") != std::string::npos);
  CHECK(text.find("latency p99=240us") != std::string::npos);
  CHECK(text.find("misses=2") != std::string::npos);
}

TEST_CASE("daemon_status: crosses threads through LatestValue") {
  quadtrack::LatestValue<DaemonStatus> slot;
  DaemonStatus s;
  set_text(s.state, "landed");
  s.ticks = 42;
  slot.store(s);
  const DaemonStatus back = slot.load();
  CHECK(std::string(back.state) == "landed");
  CHECK(back.ticks == 42);
}

TEST_CASE("daemon_status: a follow mission's target state - age and speed") {
  DaemonStatus s;
  auto j = nlohmann::json::parse(to_json(s));
  CHECK(j["target_state"] == "");  // not a follow mission
  CHECK(j["target_age_ms"] == Approx(-1));
  set_text(s.target_state, "holding");
  set_text(s.target_reason, "tracking -> holding: target_stale");
  s.target_age_ms = 250;
  s.target_speed_mps = 0.2;
  j = nlohmann::json::parse(to_json(s));
  CHECK(j["target_state"] == "holding");
  CHECK(j["target_reason"] == "tracking -> holding: target_stale");
  CHECK(j["target_age_ms"] == Approx(250));
  CHECK(j["target_speed_mps"] == Approx(0.2));
}
