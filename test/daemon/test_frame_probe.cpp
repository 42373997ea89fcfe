// The probe right after the take-off, driven with made-up readings (not the
// simulator): a right frame passes, each wrong one is named.
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>

#include "quadtrack/daemon/frame_probe.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using std::numbers::pi;

namespace {
constexpr double kDeg = pi / 180.0;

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
