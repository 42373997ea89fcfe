// The lab's first flight, end to end: quadtrackd flies mission.type identify
// (config/identify.yaml) against `quadtrack-sim serve` whose drone is not the
// model, warns that it is not, and tools/quadtrack-identify reads the
// daemon's own flight log and finds the drone's gain.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "daemon_fixture.hpp"
#include "support/skip.hpp"

using namespace quadtrack;
using namespace quadtrack::test;
using namespace std::chrono_literals;

namespace {

// The fake drone flies the `attitude` plant (the AR.Drone through its attitude
// loop, tum_ardrone's constants) with its default 100 ms delay and 1.5x the
// thrust per PCMD (plant.velocity_gain_scale). For small tilts that is eq. (3)
// with gain 1.5 c1 c2 sin(euler_angle_max) = 1.5 * 0.58 * 17.8 * sin(0.2094)
// = 3.22 (2.2x the model's), damping -c1, and the tilt's lag 1 / c3 = 0.1 s
// behind the delay.
constexpr double kPlantGain = 1.5 * 0.58 * 17.8 * 0.2079;
// (The 100 ms is set: sim.yaml, through default.yaml, has actuation_delay_s 0.)
const std::vector<std::string> kPlant = {"plant.type=attitude", "plant.velocity_gain_scale=1.5",
                                         "plant.actuation_delay_s=0.1"};

std::string flight_log(const std::string& dir) {
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().string();
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".csv") == 0) return name;
  }
  return "";
}

}  // namespace

TEST_CASE("quadtrackd flies the identify mission - quadtrack-identify reads its flight log") {
  const std::string python = "/usr/bin/python3";
  if (::access(python.c_str(), X_OK) != 0) skip_test("no /usr/bin/python3 for quadtrack-identify");
  if (run_process(python, {"-c", "import numpy"}, 30s).status.success() == false)
    skip_test("no numpy for quadtrack-identify");
  World w(kPlant, 120);
  // identify.yaml (its controller and mission) on the loopback of sim.yaml.
  const std::string config = w.dir + "/identify-sim.yaml";
  {
    std::ofstream f(config);
    f << "extends: " QUADTRACK_SOURCE_DIR "/config/identify.yaml\n"
         "drone: {host: 127.0.0.1, local_address: 127.0.0.1}\n"
         "mocap: {local_address: 127.0.0.1}\n";
  }
  Process daemon(kDaemon, w.daemon_args({"daemon.autostart=true", "daemon.exit_when_landed=true"},
                                        config));
  const auto status = daemon.wait(110s);
  const std::string err = daemon.stderr_text();
  INFO(err);
  REQUIRE(status.has_value());
  CHECK(status->success());
  CHECK(err.find("mission_started") != std::string::npos);
  CHECK(err.find("flying -> landing: mission_complete") != std::string::npos);
  // 2.2x the model's gain: the daemon says so, with what to do.
  const auto warning = err.find("model mismatch: the drone responds ");
  CHECK(warning != std::string::npos);
  if (warning != std::string::npos) {
    const double ratio = number_after(err.substr(warning), "responds ");
    CHECK(ratio > 1.5);
    CHECK(ratio < 2.5);
    CHECK(err.find("quadtrack-identify", warning) != std::string::npos);
  }

  const std::string log = flight_log(w.dir);
  REQUIRE_FALSE(log.empty());
  const auto fit = run_process(
      python, {QUADTRACK_SOURCE_DIR "/tools/quadtrack-identify", log}, 120s);
  INFO(fit.err);
  REQUIRE(fit.status.success());
  // The JSON line is the last; the model's gain is in "model".
  const auto model = fit.out.rfind("\"model\":{");
  REQUIRE(model != std::string::npos);
  const double gain = number_after(fit.out.substr(model), "\"velocity_gain\":");
  const double delay = number_after(fit.out.substr(fit.out.rfind("\"delay_s\":")), "\"delay_s\":");
  INFO(fit.out);
  const double lag = number_after(fit.out.substr(fit.out.rfind("\"lag_s\":")), "\"lag_s\":");
  INFO(fit.out);
  // Through the link, the drone's gain within 5 %, and its dead time plus lag
  // within 20 ms of the plant's 0.1 s delay and 0.1 s tilt lag: the link adds
  // a little (PCMD applied at the fake drone's next 200 Hz update) and takes
  // a little (each update steps the plant 5 ms ahead before the VRPN server
  // reads its pose).
  CHECK(gain == Approx(kPlantGain).epsilon(0.05));
  CHECK(delay + lag == Approx(0.2).margin(0.02));
  CHECK(fit.out.find("\"source\":\"pose\"") != std::string::npos);
}
