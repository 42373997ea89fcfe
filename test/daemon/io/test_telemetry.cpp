#include <asio/ip/udp.hpp>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "quadtrack/config/config.hpp"
#include "quadtrack/daemon/io/telemetry.hpp"
#include "support/allocation_counter.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using namespace std::chrono_literals;

TEST_CASE("telemetry: PlotJuggler JSON datagrams - rate-limited - to the configured address") {
  asio::io_context io;
  asio::ip::udp::socket receiver(
      io, asio::ip::udp::endpoint(asio::ip::make_address_v4("127.0.0.1"), 0));
  TelemetrySettings settings;
  settings.enabled = true;
  settings.port = receiver.local_endpoint().port();
  settings.rate_hz = 20;  // 50 ms
  TelemetrySender sender(io, settings);

  DaemonStatus status;
  set_text(status.state, "flying");
  set_text(status.mission, "sq\"uare");
  status.d_m = 0.125;
  status.latency_us_p99 = 250;
  status.deadline_misses = 1;
  const TimePoint t0{};  // virtual time for the rate limit
  const long before = test::allocation_count();
  CHECK(sender.offer(status, t0));
  CHECK_FALSE(sender.offer(status, t0 + 10ms));
  CHECK_FALSE(sender.offer(status, t0 + 49ms));
  CHECK(sender.offer(status, t0 + 50ms));
  CHECK(test::allocation_count() == before);
  CHECK(sender.sent() == 2);

  const double now_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  for (int i = 0; i < 2; ++i) {
    std::array<char, 8192> buffer{};
    receiver.non_blocking(false);
    const std::size_t n = receiver.receive(asio::buffer(buffer));
    const auto j = nlohmann::json::parse(std::string(buffer.data(), n));
    CHECK(j["timestamp"].get<double>() == Approx(now_s).margin(60));
    CHECK(j["quadtrackd"]["state"] == "flying");
    CHECK(j["quadtrackd"]["mission"] == "sq\"uare");
    CHECK(j["quadtrackd"]["d_m"] == Approx(0.125));
    CHECK(j["quadtrackd"]["latency_us_p99"] == Approx(250));
    CHECK(j["quadtrackd"]["deadline_misses"] == 1);
  }
}

TEST_CASE("telemetry: disabled sends nothing - settings validated with the key") {
  asio::io_context io;
  TelemetrySender off(io, TelemetrySettings{});
  CHECK_FALSE(off.offer(DaemonStatus{}, Clock::now()));

  const auto error_key = [](const std::string& yaml) {
    try {
      TelemetrySettings::from_config(config::Config::from_string(yaml));
    } catch (const config::ConfigError& e) {
      return e.key();
    }
    return std::string("no error");
  };
  CHECK(error_key("telemetry: {address: 'not an ip'}") == "telemetry.address");
  CHECK(error_key("telemetry: {port: 0}") == "telemetry.port");
  CHECK(error_key("telemetry: {rate_hz: 0}") == "telemetry.rate_hz");
  CHECK(error_key("telemetry: {enabled: maybe}") == "telemetry.enabled");
  CHECK(error_key("telemetry: {enabled: true, address: 127.0.0.1, port: 9870}") == "no error");
}

TEST_CASE("telemetry: any status text still formats as valid JSON") {
  DaemonStatus status;
  std::memset(status.state, '\xff', sizeof status.state);
  std::memset(status.mission, '\\', sizeof status.mission);
  status.d_m = std::nan("");
  char buffer[4096];
  const std::size_t n = format_telemetry(status, 1.5, buffer, sizeof buffer);
  REQUIRE(n > 0);
  const auto j = nlohmann::json::parse(std::string(buffer, n));
  CHECK(j["timestamp"] == Approx(1.5));
  CHECK(j["quadtrackd"]["mission"].get<std::string>() == std::string(sizeof status.mission, '\\'));
  CHECK(format_telemetry(status, 1.5, buffer, 16) ==
        0);  // does not fit: nothing half-written counts
}
