// The in-flight tilt monitor: navdata tilt against the mocap orientation's,
// the attitudes built as the simulator's mocap sees them (sim::vehicle_pose).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>

#include "quadtrack/daemon/frame_tilt_monitor.hpp"
#include "quadtrack/sim/mocap/vrpn_server_frame.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using std::numbers::pi;

namespace {
constexpr double kDeg = pi / 180.0;
// The drone leans forward `f` and left `l` (rad) at heading `yaw`. The mocap
// sees that attitude through `rigid` (the rigid body's axes relative to the
// drone's: identity when defined right); navdata reports theta and phi as the
// fake drone does (nose up and right side down positive: theta = -f, phi = -l).
struct Lean {
  double f = 0, l = 0, yaw = 0;
};
TiltMonitorInput tilt_input(const Lean& d, const Eigen::Quaterniond& rigid, double t) {
  TiltMonitorInput in;
  in.t_s = t;
  in.active = true;
  in.new_navdata = true;
  const mocap::WorldPose truth = sim::vehicle_pose(Eigen::Vector3d::Zero(), d.yaw, d.f, d.l);
  in.mocap = tilt_of(truth.orientation * rigid);
  in.navdata = navdata_tilt(-d.f, -d.l);
  return in;
}
// `offset`: the floor offset the monitor is given (none by default).
bool tilt_run(TiltMonitor& m, const Lean& d, const Eigen::Quaterniond& rigid, double seconds,
              double& t, const Tilt& offset = {}) {
  for (double end = t + seconds; t < end; t += 0.005) {
    TiltMonitorInput in = tilt_input(d, rigid, t);
    in.offset = offset;
    if (m.update(in)) return true;
  }
  return false;
}
const Eigen::Quaterniond kRight = Eigen::Quaterniond::Identity();
}  // namespace

TEST_CASE("tilt monitor: a right rigid body agrees in every lean - at any heading") {
  TiltMonitor m;
  double t = 0;
  for (double yaw : {0.0, 1.0, pi, -2.0})
    for (const Lean& d : {Lean{8 * kDeg, 0, yaw}, Lean{0, -8 * kDeg, yaw}, Lean{6 * kDeg, 6 * kDeg, yaw}})
      CHECK_FALSE(tilt_run(m, d, kRight, 1.0, t));
  CHECK(m.largest_rad() < 1e-9);
}

TEST_CASE("tilt monitor: a forward axis 90 deg off trips it once the drone leans - naming both") {
  const FrameCheckSettings s;
  TiltMonitor m(s);
  const Eigen::Quaterniond yaw_90(Eigen::AngleAxisd(pi / 2, Eigen::Vector3d::UnitZ()));
  double t = 0;
  // Level: a yaw offset shows in no tilt.
  CHECK_FALSE(tilt_run(m, Lean{0, 0, 0.3}, yaw_90, 2.0, t));
  const double from = t;
  REQUIRE(tilt_run(m, Lean{6 * kDeg, 0, 0.3}, yaw_90, 3.0, t));
  CHECK(t - from >= s.sustain_s);
  CHECK(t - from <= s.window_s + s.sustain_s + 0.05);
  const std::string message = m.message();
  CHECK_THAT(message, Catch::Contains("navdata tilt roll 0.0, pitch 6.0 deg") &&
                          Catch::Contains("limit 5.0 deg"));
  m.reset();
  CHECK_FALSE(m.mismatch());
}

TEST_CASE("tilt monitor: the rigid body's offset on the floor is taken off - not judged") {
  // 4 deg off in roll and in pitch: within the ground check's 5 deg per axis,
  // 5.7 deg together. Measured on the floor, it is no mismatch in flight.
  const Eigen::Quaterniond rigid(Eigen::AngleAxisd(4 * kDeg, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(4 * kDeg, Eigen::Vector3d::UnitY()));
  const TiltMonitorInput floor = tilt_input(Lean{}, rigid, 0);
  const Tilt offset{floor.mocap.roll - floor.navdata.roll, floor.mocap.pitch - floor.navdata.pitch};
  TiltMonitor m;
  double t = 0;
  CHECK_FALSE(tilt_run(m, Lean{5 * kDeg, -3 * kDeg, 0.5}, rigid, 3.0, t, offset));
  CHECK(m.largest_rad() < 0.5 * kDeg);
  // Without the offset the same flight trips it.
  TiltMonitor raw;
  t = 0;
  CHECK(tilt_run(raw, Lean{5 * kDeg, -3 * kDeg, 0.5}, rigid, 3.0, t));
}

TEST_CASE("tilt monitor: a brief disagreement - or one below the limit - holds - inactive judges nothing") {
  const FrameCheckSettings s;
  TiltMonitor m(s);
  const Eigen::Quaterniond yaw_90(Eigen::AngleAxisd(pi / 2, Eigen::Vector3d::UnitZ()));
  double t = 0;
  // 3 deg of lean through a 90 deg offset: 4.2 deg apart, under the limit.
  CHECK_FALSE(tilt_run(m, Lean{3 * kDeg, 0, 0}, yaw_90, 3.0, t));
  CHECK_FALSE(tilt_run(m, Lean{}, kRight, 1.0, t));
  // 10 deg for 0.15 s (a gust under mocap latency): above the limit for less than sustain_s.
  CHECK_FALSE(tilt_run(m, Lean{10 * kDeg, 0, 0}, yaw_90, 0.15, t));
  CHECK_FALSE(tilt_run(m, Lean{}, kRight, 1.0, t));
  CHECK(m.largest_rad() > s.monitor_tilt_max_rad);
  TiltMonitorInput idle = tilt_input(Lean{10 * kDeg, 0, 0}, yaw_90, t);
  idle.active = false;
  CHECK_FALSE(m.update(idle));
}
