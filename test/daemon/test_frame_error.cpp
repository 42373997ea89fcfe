// The simulator's mocap setup mistakes (sim/mocap/frame_error.hpp): each one maps
// the true pose as a lab's misconfigured mocap would report it.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "quadtrack/sim/mocap/frame_error.hpp"
#include "quadtrack/sim/mocap/vrpn_server_frame.hpp"

using namespace quadtrack;
using sim::FrameError;
using std::numbers::pi;

namespace {

mocap::WorldPose apply(FrameError e, const mocap::WorldPose& truth, double t = 1.0) {
  sim::FrameErrorSettings s;
  s.error = e;
  sim::FrameErrorModel model(s);
  return model.apply(truth, t);
}

// The body-frame velocity a client computes from the reported poses of a body
// moving with body velocity v_b (x forward, y left) at heading psi.
Eigen::Vector2d seen_body_velocity(FrameError e, double psi, const Eigen::Vector2d& vb) {
  const Eigen::Vector3d p0(0.3, -0.2, 1.0);
  const Eigen::Vector2d vw = Eigen::Rotation2Dd(psi) * vb;
  const double dt = 0.01;
  const auto a = apply(e, sim::level_pose(p0, psi));
  const auto b = apply(e, sim::level_pose(p0 + dt * Eigen::Vector3d(vw.x(), vw.y(), 0), psi));
  const Eigen::Vector2d seen_world = (b.position - a.position).head<2>() / dt;
  return Eigen::Rotation2Dd(-a.yaw) * seen_world;
}

}  // namespace

TEST_CASE("frame errors: every name parses back to its error") {
  for (std::size_t i = 0; i < sim::kFrameErrorCount; ++i) {
    const auto e = static_cast<FrameError>(i);
    REQUIRE(sim::frame_error_from_string(sim::to_string(e)) == e);
  }
  CHECK_FALSE(sim::frame_error_from_string("yaw90"));
}

TEST_CASE("frame errors: none is the truth - and each error changes what a client sees") {
  const auto truth = sim::level_pose(Eigen::Vector3d(0.4, 0.7, 1.2), 0.3);
  const auto same = apply(FrameError::kNone, truth);
  CHECK(same.position.isApprox(truth.position));
  CHECK(same.yaw == Approx(truth.yaw));
  const Eigen::Vector2d vb(0.5, 0.0);
  const double psi = 0.7;
  // Right frame: the body velocity is seen as it is.
  CHECK(seen_body_velocity(FrameError::kNone, psi, vb).isApprox(vb, 1e-6));
  // yaw_90: the position is right, the heading 90 deg off: forward is seen as -y.
  const auto y90 = apply(FrameError::kYaw90, truth);
  CHECK(y90.position.isApprox(truth.position));
  CHECK(std::remainder(y90.yaw - truth.yaw, 2 * pi) == Approx(pi / 2));
  const Eigen::Vector2d s90 = seen_body_velocity(FrameError::kYaw90, psi, vb);
  CHECK(s90.x() == Approx(0).margin(1e-6));
  CHECK(s90.y() == Approx(-0.5).margin(1e-6));
  // yaw_180: forward is seen as back.
  CHECK(seen_body_velocity(FrameError::kYaw180, psi, vb).isApprox(-vb, 1e-6));
  // swap_xy: x and y exchanged (positions and the body's axes): forward seen as left.
  const auto sw = apply(FrameError::kSwapXy, truth);
  CHECK(sw.position.x() == Approx(truth.position.y()));
  CHECK(sw.position.y() == Approx(truth.position.x()));
  CHECK(seen_body_velocity(FrameError::kSwapXy, psi, vb).isApprox(Eigen::Vector2d(0, 0.5), 1e-6));
  // mirror_x: forward seen as back, left as left (a reflection, whatever the heading).
  CHECK(apply(FrameError::kMirrorX, truth).position.x() == Approx(-truth.position.x()));
  CHECK(seen_body_velocity(FrameError::kMirrorX, psi, vb).isApprox(-vb, 1e-6));
  CHECK(seen_body_velocity(FrameError::kMirrorX, psi, Eigen::Vector2d(0, 0.5))
            .isApprox(Eigen::Vector2d(0, 0.5), 1e-6));
  // y_up: world z is read as y, world y as -z; the heading (about the stream's
  // y) is read as a pitch: a level body at heading 0 looks level.
  const auto up = apply(FrameError::kYUp, truth);
  CHECK(up.position.z() == Approx(-truth.position.y()));
  CHECK(up.position.y() == Approx(truth.position.z()));
  const Eigen::Vector3d body_z = up.orientation * Eigen::Vector3d::UnitZ();
  CHECK(std::acos(body_z.z()) == Approx(truth.yaw));
  const auto up0 = apply(FrameError::kYUp, sim::level_pose(Eigen::Vector3d(0.4, 0, 0), 0.0));
  CHECK((up0.orientation * Eigen::Vector3d::UnitZ()).z() == Approx(1.0));
  // tilt_10: 10 deg of roll on a level body, the position right.
  const auto tilted = apply(FrameError::kTilt10, truth);
  CHECK(tilted.position.isApprox(truth.position));
  const double tilt = std::acos((tilted.orientation * Eigen::Vector3d::UnitZ()).z());
  CHECK(tilt == Approx(10.0 * pi / 180.0));
}

TEST_CASE("frame errors: swap_body follows another object from its time on") {
  sim::FrameErrorSettings s;
  s.error = FrameError::kSwapBody;
  s.at_s = 5.0;
  s.offset_m = Eigen::Vector3d(0.05, 0.05, 0.0);
  sim::FrameErrorModel model(s);
  const auto at = [](double x) { return sim::level_pose(Eigen::Vector3d(x, 0, 1), 0.0); };
  CHECK(model.apply(at(0.0), -1.0).position.x() == Approx(0.0));  // not yet taken off
  CHECK(model.apply(at(0.1), 4.9).position.x() == Approx(0.1));
  CHECK_FALSE(model.swapped());
  const auto first = model.apply(at(0.2), 5.0);
  CHECK(model.swapped());
  CHECK(first.position.x() == Approx(0.25));
  CHECK(first.position.y() == Approx(0.05));
  // The other object stays where it rests while the drone moves on.
  CHECK(model.apply(at(1.0), 6.0).position.x() == Approx(0.25));
}
