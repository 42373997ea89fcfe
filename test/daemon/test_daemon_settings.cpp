// DaemonSettings read from the config: the units of the daemon section's
// own keys (the process-level tests see them only through a flight).
#include <catch2/catch.hpp>

#include "quadtrack/config/config.hpp"
#include "quadtrack/daemon/app/daemon_settings.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;

namespace {
config::Config sim_config() {
  return config::Config::from_file(QUADTRACK_SOURCE_DIR "/config/sim.yaml");
}
}  // namespace

TEST_CASE("daemon settings: shutdown_timeout_ms is read in milliseconds - held in seconds") {
  auto c = sim_config();
  CHECK(DaemonSettings::from_config(c).shutdown_timeout_s ==
        Approx(20.0));  // the default, 20000 ms
  c.set("daemon.shutdown_timeout_ms", "2500");
  CHECK(DaemonSettings::from_config(c).shutdown_timeout_s == Approx(2.5));
  c.set("daemon.shutdown_timeout_ms", "100");  // the lower limit
  CHECK(DaemonSettings::from_config(c).shutdown_timeout_s == Approx(0.1));
  c.set("daemon.shutdown_timeout_ms", "600000");  // the upper limit: 10 min
  CHECK(DaemonSettings::from_config(c).shutdown_timeout_s == Approx(600.0));
  c.set("daemon.shutdown_timeout_ms", "99");
  CHECK_THROWS_WITH(DaemonSettings::from_config(c), Catch::Contains("daemon.shutdown_timeout_ms"));
}
