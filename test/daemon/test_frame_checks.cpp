// The mocap-frame checks as pure components: the mocap velocity, the ground
// check, the post-take-off probe and the in-flight monitor, each driven with
// made-up sensor readings (not the simulator): a right frame passes, each
// wrong one is named.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>

#include "quadtrack/daemon/frame_ground_check.hpp"
#include "quadtrack/daemon/frame_monitor.hpp"
#include "quadtrack/daemon/frame_probe.hpp"
#include "quadtrack/daemon/frame_tilt_monitor.hpp"
#include "quadtrack/sim/mocap/vrpn_server_frame.hpp"
#include "quadtrack/daemon/mocap_velocity.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using std::numbers::pi;

namespace {
constexpr double kDeg = pi / 180.0;

std::string line(const GroundVerdict& v, const FrameCheckSettings& s = {}) {
  char buffer[512];
  describe(v, s, buffer, sizeof buffer);
  return buffer;
}

GroundCheckInput level_on_floor() {
  GroundCheckInput in;
  in.has_pose = true;
  in.position = Eigen::Vector3d(0.5, -0.3, 0.01);
  in.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()));
  in.has_velocity = true;
  in.has_navdata = true;
  in.theta_rad = 0.5 * kDeg;  // a floor is never quite level
  in.phi_rad = -0.4 * kDeg;
  return in;
}
}  // namespace

TEST_CASE("mocap velocity: the slope of the positions over the window") {
  MocapVelocity v(0.1);
  CHECK_FALSE(v.valid(0.0, 0.15));
  for (int i = 0; i <= 20; ++i) v.add(0.01 * i, Eigen::Vector3d(0.3 * 0.01 * i, -1.0, 2.0));
  REQUIRE(v.valid(0.2, 0.15));
  CHECK(v.velocity().x() == Approx(0.3));
  CHECK(v.velocity().y() == Approx(0.0).margin(1e-12));
  CHECK_FALSE(v.valid(0.5, 0.15));  // the newest is too old
  v.add(0.1, Eigen::Vector3d::Zero());  // time went back: starts again
  CHECK_FALSE(v.valid(0.1, 0.15));
}

TEST_CASE("ground check: a level drone on the floor passes - at any heading") {
  const FrameCheckSettings s;
  for (double yaw : {0.0, 1.2, pi, -2.5}) {
    GroundCheckInput in = level_on_floor();
    in.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    CHECK(check_ground(s, in).finding == GroundFinding::kOk);
  }
}

TEST_CASE("ground check: a tilted rigid body is refused - naming both tilts") {
  const FrameCheckSettings s;
  GroundCheckInput in = level_on_floor();
  in.orientation = in.orientation * Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitX());
  const auto v = check_ground(s, in);
  REQUIRE(v.finding == GroundFinding::kTilted);
  CHECK(v.mocap.roll == Approx(10 * kDeg));
  CHECK_THAT(line(v), Catch::Contains("roll 10.0") && Catch::Contains("redefine it"));
  // The same tilt in navdata (the drone really sits on a slope): agreed, allowed.
  in.phi_rad = 10 * kDeg;
  CHECK(check_ground(s, in).finding == GroundFinding::kOk);
  // A 4 deg tilt is within the 5 deg limit; the sign of the comparison matters.
  in = level_on_floor();
  in.orientation = in.orientation * Eigen::AngleAxisd(4 * kDeg, Eigen::Vector3d::UnitY());
  in.theta_rad = 4 * kDeg;  // navdata pitch nose up = -pitch in W's body convention
  CHECK(check_ground(s, in).finding == GroundFinding::kTilted);
  in.theta_rad = -4 * kDeg;
  CHECK(check_ground(s, in).finding == GroundFinding::kOk);
}

TEST_CASE("ground check: a Y-up stream read as Z-up is named as such") {
  GroundCheckInput in = level_on_floor();
  in.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(-pi / 2, Eigen::Vector3d::UnitX()));
  const auto v = check_ground(FrameCheckSettings{}, in);
  REQUIRE(v.finding == GroundFinding::kUpAxis);
  CHECK_THAT(line(v), Catch::Contains("Y-up") && Catch::Contains("Up Axis"));
}

TEST_CASE("ground check: the mocap origin off the floor") {
  GroundCheckInput in = level_on_floor();
  in.position.z() = 0.8;
  const auto v = check_ground(FrameCheckSettings{}, in);
  REQUIRE(v.finding == GroundFinding::kNotOnFloor);
  CHECK_THAT(line(v), Catch::Contains("0.80 m") && Catch::Contains("Ground Plane"));
  in.position.z() = -0.19;
  CHECK(check_ground(FrameCheckSettings{}, in).finding == GroundFinding::kOk);
}

TEST_CASE("ground check: mocap moving while navdata is still - and the reverse") {
  const FrameCheckSettings s;
  GroundCheckInput in = level_on_floor();
  in.velocity = Eigen::Vector3d(0.3, 0.1, 0);
  auto v = check_ground(s, in);
  REQUIRE(v.finding == GroundFinding::kMocapMoving);
  CHECK_THAT(line(v), Catch::Contains("another object"));
  in.velocity = Eigen::Vector3d(0.05, 0.0, 0);  // noise of a still body
  CHECK(check_ground(s, in).finding == GroundFinding::kOk);
  in.velocity.setZero();
  in.vx_m_s = 0.4;
  CHECK(check_ground(s, in).finding == GroundFinding::kNavdataMoving);
  in.has_velocity = false;
  CHECK(check_ground(s, in).finding == GroundFinding::kUnknown);
}

TEST_CASE("ground check: NaN in the pose is a mismatch - never a pass") {
  GroundCheckInput in = level_on_floor();
  in.position.z() = std::nan("");
  CHECK(check_ground(FrameCheckSettings{}, in).finding != GroundFinding::kOk);
}

namespace {

// A probe against a made-up drone: it moves in its body frame as the probe's
// command says (first-order, 0.25 s), hovering brakes it; mocap reports that
// motion through `seen` (the 2x2 map of mocap's body axes from the drone's).
struct ProbeRig {
  FrameCheckSettings settings;
  FrameProbe probe{settings};
  Eigen::Matrix2d seen = Eigen::Matrix2d::Identity();  // mocap body = seen * true body
  double scale = 1.0;
  double yaw = 0;  // the heading mocap reports (positions in its world frame)
  double t = 0;
  Eigen::Vector2d p = Eigen::Vector2d::Zero();  // true position (body frame = world, yaw 0)
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  double z = 0;
  double max_distance = 0;
  bool mocap = true;
  double forward_s = 0, side_s = 0;  // time each leg's command was flown

  ProbeInput input(bool airborne) const {
    ProbeInput in;
    in.t_s = t;
    in.airborne = airborne;
    in.has_pose = mocap;
    const Eigen::Vector2d m = Eigen::Rotation2Dd(yaw) * (scale * seen * p);
    in.position = Eigen::Vector3d(m.x(), m.y(), z);
    in.yaw_rad = yaw;
    in.new_navdata = true;
    in.navdata_t_s = t;
    in.vx_m_s = v.x();
    in.vy_m_s = v.y();
    in.altitude_m = z;
    return in;
  }
  ProbeState run(double climb_seen = 1.0) {
    probe.begin(input(false));
    ProbeOutput out;
    for (int i = 0; i < 1000; ++i) {
      t += 0.01;
      const bool airborne = t > 1.0;
      z = std::min(t, 1.0);
      ProbeInput in = input(airborne);
      in.position.z() = climb_seen * z;
      probe.update(in, out);
      if (out.command) {
        CHECK(out.u(2) == 0);
        CHECK(out.u(3) == 0);
        (out.u(0) > 0 ? forward_s : side_s) += 0.01;
        if (settings.probe_command > 0) CHECK((out.u(0) > 0) != (out.u(1) > 0));
      }
      Eigen::Vector2d target = Eigen::Vector2d::Zero();
      if (out.command) target = Eigen::Vector2d(out.u(0), out.u(1)) * 1.458 / 0.5092 * 0.6;
      v += (target - v) * 0.01 / 0.25;
      p += v * 0.01;
      max_distance = std::max(max_distance, p.norm());
      if (out.finished) break;
    }
    return probe.state();
  }
};

Eigen::Matrix2d rotation(double deg) { return Eigen::Rotation2Dd(deg * kDeg).toRotationMatrix(); }

}  // namespace

TEST_CASE("probe: a right frame passes within a few centimetres") {
  ProbeRig rig;
  REQUIRE(rig.run() == ProbeState::kPassed);
  CHECK(rig.probe.finding() == ProbeFinding::kNone);
  CHECK(rig.probe.map().isApprox(Eigen::Matrix2d::Identity(), 1e-6));
  CHECK(rig.max_distance < 0.3);
  CHECK_THAT(std::string(rig.probe.message()), Catch::Contains("passed"));
}

TEST_CASE("probe: the mocap displacement is turned into the body frame by the mocap yaw") {
  for (double yaw : {2.0, -1.0, 3.1}) {
    ProbeRig right;
    right.yaw = yaw;
    CHECK(right.run() == ProbeState::kPassed);
    ProbeRig wrong;
    wrong.yaw = yaw;
    wrong.seen = rotation(-90);
    CHECK(wrong.run() == ProbeState::kFailed);
  }
}

TEST_CASE("probe: a yaw offset is named with the axis it maps to") {
  for (double deg : {90.0, -90.0, 180.0, 45.0}) {
    ProbeRig rig;
    rig.seen = rotation(-deg);  // mocap yaw = true yaw + deg
    REQUIRE(rig.run() == ProbeState::kFailed);
    CHECK(rig.probe.finding() == ProbeFinding::kRotated);
    const std::string m = rig.probe.message();
    CHECK_THAT(m, Catch::Contains("forward axis") && Catch::Contains("landing"));
    CHECK(std::abs(std::remainder(std::atan2(rig.probe.map()(1, 0), rig.probe.map()(0, 0)) -
                                      deg * kDeg,
                                  2 * pi)) < 0.05);
  }
  ProbeRig rig;
  rig.seen = rotation(-90);
  rig.run();
  CHECK_THAT(std::string(rig.probe.message()), Catch::Contains("+y (left)"));
}

TEST_CASE("probe: a small offset within the limit passes (the threshold)") {
  ProbeRig rig;
  rig.seen = rotation(20);
  CHECK(rig.run() == ProbeState::kPassed);
  ProbeRig wide;
  wide.seen = rotation(40);
  CHECK(wide.run() == ProbeState::kFailed);
}

TEST_CASE("probe: mirrored or swapped axes are named a reflection") {
  Eigen::Matrix2d swap;
  swap << 0, 1, 1, 0;
  for (const Eigen::Matrix2d& m :
       {Eigen::Matrix2d(Eigen::Vector2d(-1, 1).asDiagonal()),
        Eigen::Matrix2d(Eigen::Vector2d(1, -1).asDiagonal()), swap}) {
    ProbeRig rig;
    rig.seen = m;
    REQUIRE(rig.run() == ProbeState::kFailed);
    CHECK(rig.probe.finding() == ProbeFinding::kMirrored);
    CHECK_THAT(std::string(rig.probe.message()), Catch::Contains("mirrored"));
  }
}

TEST_CASE("probe: a climb mocap does not see - a scale it does not share - no motion - no mocap") {
  ProbeRig climb;
  REQUIRE(climb.run(0.0) == ProbeState::kFailed);
  CHECK(climb.probe.finding() == ProbeFinding::kClimb);
  CHECK_THAT(std::string(climb.probe.message()), Catch::Contains("vertical axis"));
  ProbeRig scale;
  scale.scale = 0.1;  // another object that barely moves
  REQUIRE(scale.run() == ProbeState::kFailed);
  CHECK(scale.probe.finding() == ProbeFinding::kScale);
  ProbeRig still;
  still.settings.probe_command = 0.0;  // nothing moves
  still.probe = FrameProbe(still.settings);
  REQUIRE(still.run() == ProbeState::kFailed);
  CHECK(still.probe.finding() == ProbeFinding::kNoMotion);
  ProbeRig dark;
  dark.probe.begin(dark.input(false));
  ProbeOutput out;
  dark.mocap = false;
  for (int i = 0; i < 300 && dark.probe.running(); ++i) {
    dark.t += 0.01;
    dark.probe.update(dark.input(dark.t > 0.5), out);
  }
  CHECK(dark.probe.finding() == ProbeFinding::kNoData);
}

TEST_CASE("probe: the legs command forward - then left - each for leg_s - and nothing else") {
  ProbeRig rig;
  REQUIRE(rig.run() == ProbeState::kPassed);
  CHECK(rig.forward_s == Approx(rig.settings.leg_s).margin(0.015));
  CHECK(rig.side_s == Approx(rig.settings.leg_s).margin(0.015));
}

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

namespace {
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
bool tilt_run(TiltMonitor& m, const Lean& d, const Eigen::Quaterniond& rigid, double seconds,
              double& t) {
  for (double end = t + seconds; t < end; t += 0.005)
    if (m.update(tilt_input(d, rigid, t))) return true;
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
  TiltMonitor m;
  m.set_offset(Tilt{floor.mocap.roll - floor.navdata.roll, floor.mocap.pitch - floor.navdata.pitch});
  double t = 0;
  CHECK_FALSE(tilt_run(m, Lean{5 * kDeg, -3 * kDeg, 0.5}, rigid, 3.0, t));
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
