// config/default.yaml documents every key the daemon's I/O parts read, with their defaults.
#include <catch2/catch.hpp>

#include "quadtrack/config/config.hpp"
#include "quadtrack/daemon/io/control_socket.hpp"
#include "quadtrack/daemon/io/flight_log.hpp"
#include "quadtrack/daemon/io/telemetry.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;

TEST_CASE("default.yaml: the daemon I/O keys are there - read - and equal the built-in defaults") {
  const auto cfg = config::Config::from_file(QUADTRACK_SOURCE_DIR "/config/default.yaml");
  const auto socket = ControlSocketSettings::from_config(cfg);
  const auto log = FlightLogSettings::from_config(cfg);
  const auto telemetry = TelemetrySettings::from_config(cfg);
  CHECK(socket.path == ControlSocketSettings{}.path);
  CHECK(log.flight_dir == FlightLogSettings{}.flight_dir);
  CHECK(log.max_flight_log_mb == FlightLogSettings{}.max_flight_log_mb);
  CHECK(log.ring_rows == FlightLogSettings{}.ring_rows);
  CHECK(telemetry.enabled == TelemetrySettings{}.enabled);
  CHECK(telemetry.address == TelemetrySettings{}.address);
  CHECK(telemetry.port == TelemetrySettings{}.port);
  CHECK(telemetry.rate_hz == TelemetrySettings{}.rate_hz);
  for (const char* key :
       {"daemon.socket", "daemon.control.max_clients", "daemon.control.idle_timeout_s",
        "logging.flight_dir", "logging.max_flight_log_mb", "logging.flight_log_ring_rows",
        "telemetry.enabled", "telemetry.address", "telemetry.port", "telemetry.rate_hz"}) {
    INFO(key);
    CHECK(cfg.has(key));
  }
  CHECK_NOTHROW(cfg.reject_unknown({"daemon.control", "logging", "telemetry"}));
}
