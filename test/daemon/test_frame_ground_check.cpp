// The ground check before take-off, driven with made-up readings (not the
// simulator): a level drone on the floor passes, each wrong frame is named.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>

#include "quadtrack/daemon/frame_ground_check.hpp"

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
