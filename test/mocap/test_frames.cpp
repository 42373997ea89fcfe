// Mocap frame -> world frame (x forward, y left, z up, yaw counter-clockwise).
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "quadtrack/config/config.hpp"
#include "quadtrack/mocap/frames.hpp"

using namespace quadtrack::mocap;

namespace {
constexpr double kPi = std::numbers::pi;

// Rotation by `angle` about a unit axis, as VRPN's (x, y, z, w).
vrpn::Quaternion about(double ax, double ay, double az, double angle) {
  const double s = std::sin(angle / 2);
  return {ax * s, ay * s, az * s, std::cos(angle / 2)};
}
vrpn::Quaternion negated(const vrpn::Quaternion& q) { return {-q[0], -q[1], -q[2], -q[3]}; }
}  // namespace

TEST_CASE(
    "Z-up: positions pass through and yaw is the rotation about z for both quaternion signs") {
  const FrameConverter converter;
  for (const double yaw : {0.0, 0.3, 1.5, 3.0, -2.0, -3.1}) {
    for (const bool flip : {false, true}) {
      const auto q = about(0, 0, 1, yaw);
      WorldPose pose;
      REQUIRE(converter.to_world({1.5, -2.0, 0.75}, flip ? negated(q) : q, pose));
      INFO("yaw " << yaw << (flip ? " (negated quaternion)" : ""));
      CHECK(pose.yaw == Approx(yaw).margin(1e-12));
      CHECK(pose.position.isApprox(Eigen::Vector3d(1.5, -2.0, 0.75)));
      CHECK(pose.orientation.w() >= 0);
    }
  }
  // Past pi (capture b's qw < 0 after yaw > pi): wraps into (-pi, pi].
  WorldPose pose;
  REQUIRE(converter.to_world({0, 0, 0}, about(0, 0, 1, 4.0), pose));
  CHECK(pose.yaw == Approx(4.0 - 2 * kPi).margin(1e-12));
  REQUIRE(converter.to_world({0, 0, 0}, about(0, 0, 1, kPi), pose));
  CHECK(pose.yaw == Approx(kPi).margin(1e-12));
  // Yaw under roll and pitch: the heading of the body x axis.
  const Eigen::Quaterniond tilted = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX());
  CHECK(yaw_from_quaternion(tilted) == Approx(0.7).margin(1e-12));
  CHECK(yaw_from_quaternion(Eigen::Quaterniond(-tilted.coeffs())) == Approx(0.7).margin(1e-12));
  CHECK(yaw_from_quaternion(Eigen::Quaterniond(2 * tilted.coeffs())) == Approx(0.7).margin(1e-12));
}

TEST_CASE("the capture's quaternion qz = sin(yaw/2) gives the trajectory's yaw") {
  // a_trajectory.csv row 55: yaw = 0.25 rad/s * 0.55 s.
  WorldPose pose;
  REQUIRE(FrameConverter().to_world({0.11000000000000001, 0, 1.5},
                                    {0, 0, 0.068695854269097412, 0.99763764945306621}, pose));
  CHECK(pose.yaw == Approx(0.1375).margin(1e-15));
}

TEST_CASE("Y-up: mocap y becomes up and a turn about mocap y is a counter-clockwise yaw") {
  FrameSettings settings;
  settings.up_axis = UpAxis::kY;
  const FrameConverter converter(settings);
  WorldPose pose;
  REQUIRE(converter.to_world({1, 2, 3}, {0, 0, 0, 1}, pose));
  CHECK(pose.position.isApprox(Eigen::Vector3d(1, -3, 2)));  // (x, -z, y)
  CHECK(pose.yaw == Approx(0).margin(1e-12));
  CHECK(pose.orientation.angularDistance(Eigen::Quaterniond::Identity()) < 1e-12);
  for (const double yaw : {0.4, -1.2, 2.9}) {
    for (const bool flip : {false, true}) {
      const auto q = about(0, 1, 0, yaw);
      REQUIRE(converter.to_world({0, 1.2, 0}, flip ? negated(q) : q, pose));
      CHECK(pose.yaw == Approx(yaw).margin(1e-12));
      CHECK(pose.position.z() == Approx(1.2));
      // The body's x axis stays level.
      CHECK((pose.orientation * Eigen::Vector3d::UnitX()).z() == Approx(0).margin(1e-12));
    }
  }
  // Mocap z points towards world -y.
  CHECK(converter.vector_to_world({0, 0, 1}).isApprox(Eigen::Vector3d(0, -1, 0)));
}

TEST_CASE("a fixed rotation and offset place the mocap frame in the world") {
  FrameSettings settings;
  settings.rotation_rpy_rad = Eigen::Vector3d(0, 0, kPi / 2);  // mocap x points to world y
  settings.offset_m = Eigen::Vector3d(10, 20, 0.5);
  const FrameConverter converter(settings);
  WorldPose pose;
  REQUIRE(converter.to_world({1, 0, 0}, {0, 0, 0, 1}, pose));
  CHECK(pose.position.isApprox(Eigen::Vector3d(10, 21, 0.5)));
  CHECK(pose.yaw == Approx(kPi / 2).margin(1e-12));
  REQUIRE(converter.to_world({0, 0, 0}, about(0, 0, 1, 0.5), pose));
  CHECK(pose.yaw == Approx(kPi / 2 + 0.5).margin(1e-12));
  CHECK(converter.vector_to_world({2, 0, 0}).isApprox(Eigen::Vector3d(0, 2, 0)));

  // With Y-up: first the up-axis change, then the fixed rotation.
  settings.up_axis = UpAxis::kY;
  settings.offset_m.setZero();
  const FrameConverter y_up(settings);
  REQUIRE(y_up.to_world({1, 2, 3}, about(0, 1, 0, 0.25), pose));
  CHECK(pose.position.isApprox(Eigen::Vector3d(3, 1, 2)));  // Rz(90) * (1, -3, 2)
  CHECK(pose.yaw == Approx(kPi / 2 + 0.25).margin(1e-12));
}

TEST_CASE("unusable quaternions are refused and unnormalised ones normalised") {
  const FrameConverter converter;
  WorldPose pose;
  pose.yaw = 42;
  CHECK_FALSE(converter.to_world({0, 0, 0}, {0, 0, 0, 0}, pose));
  CHECK_FALSE(converter.to_world({0, 0, 0}, {0, 0, 1e-9, 0}, pose));
  CHECK_FALSE(converter.to_world({0, 0, 0}, {0, 0, std::nan(""), 1}, pose));
  CHECK_FALSE(converter.to_world({INFINITY, 0, 0}, {0, 0, 0, 1}, pose));
  // A coordinate no tracking volume has: a corrupted exponent, not a position.
  CHECK_FALSE(converter.to_world({0, 1e300, 0}, {0, 0, 0, 1}, pose));
  CHECK_FALSE(converter.to_world({0, 0, -2e4}, {0, 0, 0, 1}, pose));
  CHECK(pose.yaw == 42);  // untouched
  CHECK(converter.to_world({9999, -9999, 0}, {0, 0, 0, 1}, pose));
  const auto q = about(0, 0, 1, 1.0);
  REQUIRE(converter.to_world({0, 0, 0}, {3 * q[0], 3 * q[1], 3 * q[2], 3 * q[3]}, pose));
  CHECK(pose.yaw == Approx(1.0).margin(1e-12));
  CHECK(pose.orientation.norm() == Approx(1.0).margin(1e-15));
}

TEST_CASE("frame settings come from config and bad values name the key") {
  const auto config = quadtrack::config::Config::from_string(
      "mocap:\n  frame:\n    up_axis: y\n    rotation_rpy_deg: [0, 0, 90]\n    offset_m: [1, 2, "
      "3]\n");
  const auto settings = FrameSettings::from_config(config, "mocap.frame");
  CHECK(settings.up_axis == UpAxis::kY);
  CHECK(settings.rotation_rpy_rad.z() == Approx(kPi / 2));
  CHECK(settings.offset_m == Eigen::Vector3d(1, 2, 3));
  const auto defaults = FrameSettings::from_config(quadtrack::config::Config(), "mocap.frame");
  CHECK(defaults.up_axis == UpAxis::kZ);
  CHECK(defaults.offset_m == Eigen::Vector3d::Zero());

  const auto bad_axis = quadtrack::config::Config::from_string("mocap: {frame: {up_axis: x}}");
  CHECK_THROWS_WITH(FrameSettings::from_config(bad_axis, "mocap.frame"),
                    Catch::Contains("mocap.frame.up_axis"));
  const auto bad_angle =
      quadtrack::config::Config::from_string("mocap: {frame: {rotation_rpy_deg: [0, 0, 400]}}");
  CHECK_THROWS_WITH(FrameSettings::from_config(bad_angle, "mocap.frame"),
                    Catch::Contains("mocap.frame.rotation_rpy_deg"));
  const auto short_offset =
      quadtrack::config::Config::from_string("mocap: {frame: {offset_m: [1, 2]}}");
  CHECK_THROWS_WITH(FrameSettings::from_config(short_offset, "mocap.frame"),
                    Catch::Contains("mocap.frame.offset_m"));
}
