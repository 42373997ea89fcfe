// The in-flight velocity monitor: navdata body velocity against the mocap's,
// with made-up readings.
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>

#include "quadtrack/daemon/frame_monitor.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using std::numbers::pi;

namespace {
// The monitor fed with navdata `nav` (body) and mocap velocity `moc` (world) at heading yaw.
bool monitor_run(FrameMonitor& m, const Eigen::Vector2d& nav, const Eigen::Vector2d& moc,
                 double yaw, double seconds, double& t) {
  for (double end = t + seconds; t < end; t += 0.005) {
    MonitorInput in;
    in.t_s = t;
    in.active = true;
    in.new_navdata = true;
    in.vx_m_s = nav.x();
    in.vy_m_s = nav.y();
    in.has_mocap_velocity = true;
    in.mocap_velocity = Eigen::Vector3d(moc.x(), moc.y(), 0);
    in.yaw_rad = yaw;
    if (m.update(in)) return true;
  }
  return false;
}
}  // namespace

TEST_CASE("monitor: agreeing velocities at any heading never trip it") {
  FrameMonitor m;
  double t = 0;
  for (double yaw : {0.0, 1.0, pi, -2.0}) {
    const Eigen::Vector2d body(0.4, -0.2);
    CHECK_FALSE(monitor_run(m, body, Eigen::Rotation2Dd(yaw) * body, yaw, 2.0, t));
  }
  CHECK(m.largest_m_s() < 1e-9);
}

TEST_CASE("monitor: a tracker that stops following the drone trips it - after sustain_s") {
  const FrameCheckSettings s;
  FrameMonitor m(s);
  double t = 0;
  CHECK_FALSE(monitor_run(m, Eigen::Vector2d(0.25, 0), Eigen::Vector2d(0.25, 0), 0, 1.0, t));
  const double from = t;
  REQUIRE(monitor_run(m, Eigen::Vector2d(0.25, 0), Eigen::Vector2d(0, 0), 0, 3.0, t));
  // A full window above the limit, then sustain_s: not sooner (nor much later).
  CHECK(t - from >= s.sustain_s);
  CHECK(t - from <= s.window_s + s.sustain_s + 0.05);
  CHECK_THAT(std::string(m.message()), Catch::Contains("frame mismatch"));
  // Latched until reset.
  CHECK(monitor_run(m, Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 0), 0, 0.1, t));
  m.reset();
  CHECK_FALSE(m.mismatch());
}

TEST_CASE("monitor: below the limit - or above it for less than sustain_s - it holds") {
  const FrameCheckSettings s;
  FrameMonitor m(s);
  double t = 0;
  CHECK_FALSE(monitor_run(m, Eigen::Vector2d(0.1, 0), Eigen::Vector2d(0, 0), 0, 3.0, t));
  CHECK_FALSE(monitor_run(m, Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 0), 0, 1.0, t));
  // A brief disagreement (a corner under mocap latency): its window mean is
  // above the limit for less than sustain_s.
  CHECK_FALSE(monitor_run(m, Eigen::Vector2d(0.4, 0), Eigen::Vector2d(0, 0), 0, 0.2, t));
  CHECK_FALSE(monitor_run(m, Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 0), 0, 1.0, t));
  CHECK(m.largest_m_s() > s.velocity_max_m_s);  // it was above, not long enough
  // Inactive (on the ground, in a failsafe hover): nothing judged.
  MonitorInput idle;
  idle.t_s = t;
  idle.active = false;
  CHECK_FALSE(m.update(idle));
}
