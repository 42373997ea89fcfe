// quadtrackd follows a moving target that `quadtrack-sim serve` publishes as a
// second VRPN tracker (separate processes, ephemeral loopback ports). The
// test watches both bodies through its own VRPN client, so the error it
// states is the true distance between the drone and the offset target. The
// plant has the lag and the delay of the figures (0.15 s input lag, 50 ms
// actuation delay).
#include <signal.h>
#include <sys/stat.h>

#include <Eigen/Core>
#include <algorithm>
#include <asio/io_context.hpp>
#include <asio/post.hpp>
#include <asio/steady_timer.hpp>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon_fixture.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/mocap/client/vrpn_client.hpp"

using namespace quadtrack;
using namespace quadtrack::test;
using namespace std::chrono_literals;

namespace {

const std::string kCtl = QUADTRACK_BINARY_DIR "/quadtrackctl";
const std::string kFollowConfig = QUADTRACK_SOURCE_DIR "/config/follow-sim.yaml";
const Eigen::Vector3d kOffset(0, 0, 1.5);  // follow.yaml's mission.follow.offset_m
const std::vector<std::string> kLagPlant = {"plant.input_lag_s=0.15",
                                            "plant.actuation_delay_s=0.05"};

// Both bodies as VRPN reports them, sampled every 20 ms on a clock of the test.
class Watcher {
 public:
  struct Sample {
    double t = 0;  // s since the watcher started
    Eigen::Vector3d drone = Eigen::Vector3d::Zero();
    Eigen::Vector3d target = Eigen::Vector3d::Zero();
    bool target_fresh = false;  // a target pose younger than 100 ms
  };

  explicit Watcher(unsigned vrpn_port)
      : client_(io_, settings(vrpn_port)), timer_(io_), start_(Clock::now()) {
    client_.start();
    arm();
    thread_ = std::thread([this] { io_.run(); });
  }
  ~Watcher() {
    asio::post(io_, [this] {
      timer_.cancel();
      client_.stop();
      io_.stop();
    });
    thread_.join();
  }
  std::vector<Sample> samples() const {
    std::lock_guard lock(mutex_);
    return samples_;
  }

 private:
  static mocap::ClientSettings settings(unsigned port) {
    auto c = config::Config::from_file(kFollowConfig);
    c.set("mocap.tracker", "drone1@tcp://127.0.0.1:" + std::to_string(port));
    return mocap::ClientSettings::from_config(c, "mocap");
  }
  void arm() {
    timer_.expires_after(20ms);
    timer_.async_wait([this](const asio::error_code& error) {
      if (error) return;
      mocap::TrackedPose drone, target;
      const TimePoint now = Clock::now();
      if (client_.latest(0, drone) && client_.latest(1, target)) {
        Sample s;
        s.t = seconds_since(start_, now);
        s.drone = {drone.position[0], drone.position[1], drone.position[2]};
        s.target = {target.position[0], target.position[1], target.position[2]};
        s.target_fresh = seconds_since(target.receive_time, now) < 0.1;
        std::lock_guard lock(mutex_);
        samples_.push_back(s);
      }
      arm();
    });
  }

  asio::io_context io_;
  mocap::VrpnClient client_;
  asio::steady_timer timer_;
  TimePoint start_;
  mutable std::mutex mutex_;
  std::vector<Sample> samples_;
  std::thread thread_;
};

// World (daemon_fixture.hpp) with the target on and the lag + delay plant;
// the daemon on config/follow-sim.yaml.
struct FollowWorld : World {
  explicit FollowWorld(std::vector<std::string> serve_sets) : World(with(serve_sets), 120) {}
  static std::vector<std::string> with(std::vector<std::string> sets) {
    sets.insert(sets.begin(), "sim.target.enabled=true");
    sets.insert(sets.end(), kLagPlant.begin(), kLagPlant.end());
    return sets;
  }
  std::vector<std::string> follow_args(const std::vector<std::string>& sets) const {
    return daemon_args(sets, kFollowConfig);
  }
  RunResult ctl(std::vector<std::string> a) const {
    a.insert(a.begin(), {"--socket", dir + "/ctl.sock"});
    return run_process(kCtl, a, 10s);
  }
};

// The first sample with the drone off the ground: the serve's target time 0.
double takeoff_time(const std::vector<Watcher::Sample>& samples) {
  for (const auto& s : samples)
    if (s.drone(2) > 0.05) return s.t;
  return -1;
}

struct Distance {
  int n = 0;
  double rms = 0, max = 0;
};
Distance distance(const std::vector<Watcher::Sample>& samples, double from, double to) {
  Distance d;
  double sum = 0;
  for (const auto& s : samples) {
    if (s.t < from || s.t > to) continue;
    const double e = (s.drone - (s.target + kOffset)).norm();
    sum += e * e;
    d.max = std::max(d.max, e);
    ++d.n;
  }
  if (d.n > 0) d.rms = std::sqrt(sum / d.n);
  return d;
}

// The reference of the flight log's mission rows: its largest speed and
// acceleration. The log's t has 0.1 ms resolution, so the speed is checked
// per row against (dt + 0.1 ms), and the acceleration over 0.1 s windows.
struct ReferenceMotion {
  int rows = 0;
  double max_speed = 0, max_accel = 0;
  Eigen::Vector3d last = Eigen::Vector3d::Zero();  // w of the last mission row
};
ReferenceMotion reference_motion(const std::string& dir) {
  std::string path;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".csv") path = e.path().string();
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return {};
  const auto cells = [](const std::string& text) {
    std::vector<std::string> out;
    std::stringstream ss(text);
    for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
    return out;
  };
  const auto header = cells(line);
  const auto col = [&](const char* name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t t = col("t"), mode = col("mode"), wx = col("w_x");
  // Runs of consecutive mission rows: (t, w).
  std::vector<std::vector<std::pair<double, Eigen::Vector3d>>> runs(1);
  while (std::getline(in, line)) {
    const auto r = cells(line);
    if (r.size() != header.size() || r[mode] != "mission") {
      if (!runs.back().empty()) runs.emplace_back();
      continue;
    }
    runs.back().push_back({std::stod(r[t]), Eigen::Vector3d(std::stod(r[wx]), std::stod(r[wx + 1]),
                                                            std::stod(r[wx + 2]))});
  }
  ReferenceMotion m;
  constexpr std::size_t kWindow = 10;  // rows (0.1 s)
  for (const auto& run : runs) {
    m.rows += static_cast<int>(run.size());
    if (!run.empty()) m.last = run.back().second;
    for (std::size_t i = 1; i < run.size(); ++i) {
      const double dt = run[i].first - run[i - 1].first + 1e-4;
      m.max_speed = std::max(m.max_speed, (run[i].second - run[i - 1].second).norm() / dt);
    }
    for (std::size_t i = 2 * kWindow; i < run.size(); ++i) {
      const auto& a = run[i - 2 * kWindow];
      const auto& b = run[i - kWindow];
      const auto& c = run[i];
      const Eigen::Vector3d v1 = (b.second - a.second) / (b.first - a.first);
      const Eigen::Vector3d v2 = (c.second - b.second) / (c.first - b.first);
      m.max_accel = std::max(m.max_accel, (v2 - v1).norm() / (0.5 * (c.first - a.first)));
    }
  }
  return m;
}

}  // namespace

TEST_CASE("quadtrackd: --check-config of the follow preset") {
  const auto r = run_process(kDaemon, {"--config", kFollowConfig, "--check-config"}, 10s);
  INFO(r.err);
  CHECK(r.status.success());
}

TEST_CASE("quadtrackd follows a random walk - a 2 m jump within the limits - target lost lands") {
  // A random walk at 0.2 m/s in x [-2, 0.5] (the jumped target, 2 m further
  // in x, stays inside the fence); 18.5 s after take-off its pose jumps 2 m,
  // 28.5 s after take-off it is gone for good (3.5 s later than before the
  // take-off's frame probe, which comes first).
  FollowWorld w({"sim.target.area_min_m=[-2, -1.5]", "sim.target.area_max_m=[0.5, 1.5]",
                 "sim.target.start=[-0.5, 0]", "sim.target.jump.at_s=18.5",
                 "sim.target.jump.duration_s=1000", "sim.target.jump.offset_m=[2, 0, 0]",
                 "sim.target.blackout.at_s=28.5", "sim.target.blackout.duration_s=1000"});
  Watcher watcher(w.serve.vrpn_port);
  Process daemon(kDaemon, w.follow_args({"daemon.autostart=true", "daemon.exit_when_landed=true",
                                         "mission.follow.max_speed_mps=0.5",
                                         "mission.follow.max_accel_mps2=0.5",
                                         "mission.follow.lost_grace_s=2"}));
  REQUIRE(saw(daemon, "follow: idle -> tracking: started", 30s));
  std::this_thread::sleep_for(8s);
  const auto status = w.ctl({"status", "--json"});
  INFO(status.out);
  CHECK(status.out.find("\"mission\":\"follow\"") != std::string::npos);
  CHECK(status.out.find("\"target_state\":\"tracking\"") != std::string::npos);
  const auto age_at = status.out.find("\"target_age_ms\":");
  REQUIRE(age_at != std::string::npos);
  CHECK(std::stod(status.out.substr(age_at + 16)) < 100.0);
  const auto speed_at = status.out.find("\"target_speed_mps\":");
  REQUIRE(speed_at != std::string::npos);
  const double speed = std::stod(status.out.substr(speed_at + 19));
  CHECK(speed > 0.02);
  CHECK(speed < 0.3);
  CHECK(w.ctl({"status"}).out.find("target:          tracking") != std::string::npos);

  const auto exit = daemon.wait(90s);
  const std::string err = daemon.stderr_text();
  INFO(err);
  REQUIRE(exit.has_value());
  CHECK(exit->success());
  CHECK(err.find("follow: tracking: target_jump") != std::string::npos);
  CHECK(err.find("follow: tracking -> holding: target_stale") != std::string::npos);
  CHECK(err.find("follow: holding -> lost: target_lost") != std::string::npos);
  CHECK(err.find("flying -> landing: target_lost") != std::string::npos);
  CHECK(err.find("landing -> landed: drone_landed") != std::string::npos);
  CHECK(err.find("failsafe") == std::string::npos);

  const auto samples = watcher.samples();
  const double t0 = takeoff_time(samples);
  REQUIRE(t0 > 0);
  // Following: from 9.5 s after take-off (climbed, the frame probe's 3.5 s done,
  // caught up) to just before the jump.
  const Distance before = distance(samples, t0 + 9.5, t0 + 18.3);
  // After the jump, once caught up again (2 m at 0.5 m/s), until the target goes.
  const Distance after = distance(samples, t0 + 24.5, t0 + 28.3);
  INFO("take-off at " << t0 << " s; true distance to the offset target: RMS " << before.rms
                      << " max " << before.max << " m (" << before.n
                      << " samples); after the jump RMS " << after.rms << " max " << after.max);
  REQUIRE(before.n > 300);
  CHECK(before.rms < 0.10);
  CHECK(before.max < 0.25);
  CHECK(after.rms < 0.10);
  // The reference the controller flew never exceeded the limits (0.5 m/s, 0.5 m/s^2).
  const ReferenceMotion ref = reference_motion(w.dir);
  INFO("flight log: " << ref.rows << " mission rows, reference max speed " << ref.max_speed
                      << " max accel " << ref.max_accel);
  CHECK(ref.rows > 2000);
  CHECK(ref.max_speed <= 0.5 + 1e-3);
  CHECK(ref.max_accel <= 0.5 * 1.05);
  // The drone itself after the jump (10-sample differences of its true position).
  double peak = 0;
  for (std::size_t i = 10; i < samples.size(); ++i)
    if (samples[i].t > t0 + 18.5 && samples[i].t < t0 + 28.3)
      peak = std::max(peak, (samples[i].drone - samples[i - 10].drone).norm() /
                                (samples[i].t - samples[i - 10].t));
  // Measured 0.71-0.74 m/s: the drone lags the accelerating reference and the
  // NMPC closes the gap faster than the reference moves (0.61 m/s in-process
  // even without TPC); the reference itself keeps 0.5 m/s (above).
  INFO("drone peak speed after the jump " << peak << " m/s");
  CHECK(peak < 0.9);
  // Target lost (28.5 s): stale after 0.2 s, the reference brakes to a halt at
  // its stopping point (the last mission row's w) and holds there; the drone,
  // which overshoots a braking reference on this plant, stays within 0.1 m of
  // it from half a second after the stale until it lands (at 30.7 s).
  double off_hold = 0;
  int n = 0;
  std::ostringstream track;
  for (const auto& s : samples) {
    if (s.t > t0 + 28.3 && s.t < t0 + 30.8 && static_cast<int>(s.t * 50) % 10 == 0)
      track << " " << s.t - t0 << ": " << s.drone.transpose() << ";";
    if (s.t < t0 + 29.2 || s.t > t0 + 30.6) continue;
    off_hold = std::max(off_hold, (s.drone - ref.last).norm());
    ++n;
  }
  INFO("held at " << ref.last.transpose() << ": the drone within " << off_hold << " m; the drone at"
                  << track.str());
  CHECK(n > 50);
  CHECK(off_hold < 0.10);
}

TEST_CASE("quadtrackd: mission follow - a target outside the geofence - the drone stops at it") {
  // A square of 6 m from (0, -1) at 0.5 m/s: its first side runs out of the
  // +-3 m fence along x (the reference stops mission.follow.fence_margin_m inside).
  FollowWorld w({"sim.target.path=square", "sim.target.square_side_m=6", "sim.target.start=[0, -1]",
                 "sim.target.speed_mps=0.5"});
  Watcher watcher(w.serve.vrpn_port);
  Process daemon(kDaemon, w.follow_args({}));
  REQUIRE(saw(daemon, "init -> landed", 30s));
  CHECK(w.ctl({"takeoff"}).status.success());
  REQUIRE(saw(daemon, "taking_off -> flying", 20s));
  CHECK(w.ctl({"mission", "follow"}).status.success());
  REQUIRE(saw(daemon, "mission_started", 10s));
  REQUIRE(saw(daemon, "follow: tracking: fence_reached", 20s));
  std::this_thread::sleep_for(6s);
  const auto status = w.ctl({"status", "--json"});
  INFO(status.out);
  CHECK(status.out.find("\"target_state\":\"tracking\"") != std::string::npos);
  CHECK(status.out.find("\"state\":\"flying\"") != std::string::npos);
  CHECK(w.ctl({"land"}).status.success());
  REQUIRE(saw(daemon, "landing -> landed", 20s));
  daemon.signal(SIGTERM);
  const auto exit = daemon.wait(10s);
  const std::string err = daemon.stderr_text();
  INFO(err);
  REQUIRE(exit.has_value());
  CHECK(exit->success());
  CHECK(err.find("outside_geofence") == std::string::npos);

  const auto samples = watcher.samples();
  double max_x = -1e9, target_max_x = -1e9;
  for (const auto& s : samples) {
    max_x = std::max(max_x, s.drone(0));
    target_max_x = std::max(target_max_x, s.target(0));
  }
  INFO("drone max x " << max_x << " m, target max x " << target_max_x << " m");
  CHECK(target_max_x > 4.0);  // the target went well outside
  CHECK(max_x > 2.4);         // the drone went to the fence ...
  CHECK(max_x < 3.0);         // ... and stopped inside it
}
