// The `drone` and `sim.drone` config sections: defaults, the shipped files, and
// errors that name the key.
#include <catch2/catch.hpp>
#include <string>

#include "quadtrack/ardrone/session/config_handshake.hpp"
#include "quadtrack/ardrone/session/session_settings.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/sim/drone/fake_drone_settings.hpp"

namespace {

using quadtrack::ardrone::ConfigHandshake;
using quadtrack::ardrone::SessionSettings;
using quadtrack::config::Config;
using quadtrack::config::ConfigError;
using quadtrack::sim::FakeDroneEndpointSettings;

const std::string kConfigDir = std::string(QUADTRACK_SOURCE_DIR) + "/config/";

// The key a bad `key=value` override is reported under, and the message.
std::pair<std::string, std::string> error_for(const std::string& assignment, bool fake_drone) {
  Config config = Config::from_file(kConfigDir + "sim.yaml");
  config.set_assignment(assignment);
  try {
    if (fake_drone) {
      (void)FakeDroneEndpointSettings::from_config(config);
    } else {
      (void)SessionSettings::from_config(config);
    }
  } catch (const ConfigError& error) {
    return {error.key(), error.what()};
  }
  return {"", "no error"};
}

}  // namespace

TEST_CASE("default.yaml documents every drone key - with the real drone's address and ports") {
  const Config config = Config::from_file(kConfigDir + "default.yaml");
  const SessionSettings s = SessionSettings::from_config(config);
  CHECK_NOTHROW(config.reject_unknown({"drone"}));  // no key in the file that nobody reads
  CHECK(s.host == "192.168.1.1");  // named for real hardware; no test ever sends there
  CHECK(s.at_port == 5556);
  CHECK(s.navdata_port == 5554);
  CHECK(s.period_ms == 30);
  CHECK(s.link_lost_ms == 2000);
  CHECK(s.limits.euler_angle_max == Approx(0.2094));
  CHECK(s.limits.altitude_max == Approx(3.0));
  CHECK(s.session_id == "5174a001");

  const FakeDroneEndpointSettings d = FakeDroneEndpointSettings::from_config(config);
  CHECK_NOTHROW(config.reject_unknown({"sim.drone"}));
  CHECK(d.drone.watchdog_ms == 50);
  CHECK(d.drone.drop_after_ms == 2000);
  CHECK(d.drone.demo_rate_hz == Approx(15.0));
  CHECK(d.drone.initial_session_id == "00000000");
}

TEST_CASE("sim.yaml points the daemon and the fake drone at the same loopback endpoint") {
  const Config config = Config::from_file(kConfigDir + "sim.yaml");
  const SessionSettings s = SessionSettings::from_config(config);
  const FakeDroneEndpointSettings d = FakeDroneEndpointSettings::from_config(config);
  CHECK(s.host == "127.0.0.1");
  CHECK(s.local_address == "127.0.0.1");
  CHECK(d.address == s.host);
  CHECK(d.at_port == s.at_port);
  CHECK(d.navdata_port == s.navdata_port);
}

TEST_CASE("drone config errors name the key - the value and the limit") {
  auto [key, what] = error_for("drone.at_port=0", false);
  CHECK(key == "drone.at_port");
  CHECK(what.find("[1, 65535]") != std::string::npos);

  std::tie(key, what) = error_for("drone.host=drone.local", false);
  CHECK(key == "drone.host");
  CHECK(what.find("not an IPv4 address") != std::string::npos);

  std::tie(key, what) = error_for("drone.session_id=12345", false);
  CHECK(key == "drone.session_id");
  CHECK(what.find("8 hex digits") != std::string::npos);

  std::tie(key, what) = error_for("drone.limits.euler_angle_max=0.7", false);
  CHECK(key == "drone.limits.euler_angle_max");
  CHECK(what.find("0.7") != std::string::npos);
  CHECK(what.find("0.52") != std::string::npos);

  std::tie(key, what) = error_for("drone.link_lost_ms=100", false);  // below link_degraded_ms
  CHECK(key == "drone.link_lost_ms");

  // Ranges bounded by another key (session_schema.hpp: within the table's own range).
  std::tie(key, what) = error_for("drone.min_at_interval_ms=40", false);  // above period_ms 30
  CHECK(key == "drone.min_at_interval_ms");
  CHECK(what.find("[0, 30]") != std::string::npos);
  std::tie(key, what) = error_for("drone.takeoff_timeout_ms=1000", false);  // below 1500
  CHECK(key == "drone.takeoff_timeout_ms");
  CHECK(what.find("[1500, 60000]") != std::string::npos);

  std::tie(key, what) = error_for("drone.limits.outdoor=maybe", false);
  CHECK(key == "drone.limits.outdoor");

  std::tie(key, what) = error_for("sim.drone.initial_session_id=xyz", true);
  CHECK(key == "sim.drone.initial_session_id");

  std::tie(key, what) = error_for("sim.drone.takeoff_s=0", true);
  CHECK(key == "sim.drone.takeoff_s");

  std::tie(key, what) = error_for("drone.navdata_port=-1", true);
  CHECK(key == "drone.navdata_port");

  std::tie(key, what) = error_for("plant.rate_hz=1", true);  // the fake drone's plant
  CHECK(key == "plant.rate_hz");
}

TEST_CASE("session writes the limits in the drone's units - as C-locale text") {
  SessionSettings s;
  s.limits.euler_angle_max = 0.25;
  s.limits.control_vz_max = 1.2;  // m/s -> mm/s
  s.limits.control_yaw = 3.5;
  s.limits.altitude_max = 2.5;  // m -> mm
  s.limits.flight_without_shell = true;
  const ConfigHandshake h(s);
  REQUIRE(h.entry_count() == 10);
  const auto value = [&](std::string_view key) {
    for (std::size_t i = 0; i < h.entry_count(); ++i)
      if (h.entry(i).key == key) return std::string(h.entry(i).value.view());
    return std::string("<missing>");
  };
  CHECK(value("custom:session_id") == "5174a001");
  CHECK(value("custom:profile_id") == "5174a002");
  CHECK(value("custom:application_id") == "5174a003");
  CHECK(value("general:navdata_demo") == "TRUE");
  CHECK(value("control:outdoor") == "FALSE");
  CHECK(value("control:flight_without_shell") == "TRUE");
  CHECK(value("control:euler_angle_max") == "0.25");
  CHECK(value("control:control_vz_max") == "1200");
  CHECK(value("control:control_yaw") == "3.5");
  CHECK(value("control:altitude_max") == "2500");
  // navdata_demo first (bootstrap is left early), then the ids, and
  // outdoor/hull before the limits they select.
  CHECK(std::string(h.entry(0).key) == "general:navdata_demo");
  CHECK(std::string(h.entry(1).key) == "custom:session_id");
  CHECK(std::string(h.entry(4).key) == "control:outdoor");
}
