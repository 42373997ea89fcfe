// The mocap velocity the frame checks use: the slope of the positions over a window.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>

#include "quadtrack/daemon/mocap_velocity.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using std::numbers::pi;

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
