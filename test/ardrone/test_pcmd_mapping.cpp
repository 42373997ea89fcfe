#include <catch2/catch.hpp>
#include <limits>
#include <string>

#include "quadtrack/ardrone/at_encoder.hpp"
#include "quadtrack/ardrone/pcmd_mapping.hpp"

using namespace quadtrack;
using namespace quadtrack::ardrone;

namespace {
model::Control control(double u_f, double u_s, double u_z, double u_psi) {
  model::Control u;
  u << u_f, u_s, u_z, u_psi;
  return u;
}
// The PCMD datagram text for u, with sequence 7.
std::string wire(const model::Control& u) {
  AtBatch batch;
  REQUIRE(batch.pcmd(7, pcmd_from_control(u)));
  return std::string(batch.view());
}
}  // namespace

// Each axis against what node-ar-drone sends for the same motion (docs/protocols/ardrone.md §3.2):
// front(0.3) -> pitch -0.3; right(0.3) -> roll +0.3; up(0.3) -> gaz +0.3;
// clockwise(0.3) -> yaw +0.3.
TEST_CASE("forward u_f pitches the nose down") {
  const Pcmd p = pcmd_from_control(control(0.3, 0, 0, 0));
  CHECK(p.flags == pcmd_flags::kProgressive);
  CHECK(p.pitch == -0.3f);
  CHECK(p.roll == 0.0f);
  CHECK(p.gaz == 0.0f);
  CHECK(p.yaw == 0.0f);
  CHECK(wire(control(0.3, 0, 0, 0)) == "AT*PCMD=7,1,0,-1097229926,0,0\r");
  CHECK(pcmd_from_control(control(-0.5, 0, 0, 0)).pitch == 0.5f);  // backward: nose up
}

TEST_CASE("sideways u_s to the left banks left (negative roll)") {
  const Pcmd left = pcmd_from_control(control(0, 0.3, 0, 0));
  CHECK(left.roll == -0.3f);
  CHECK(left.pitch == 0.0f);
  // y is left in the world frame, so moving right is u_s < 0: node's right(0.3).
  CHECK(wire(control(0, -0.3, 0, 0)) == "AT*PCMD=7,1,1050253722,0,0,0\r");
}

TEST_CASE("u_z up is positive gaz") {
  CHECK(pcmd_from_control(control(0, 0, 0.3, 0)).gaz == 0.3f);
  CHECK(wire(control(0, 0, 0.3, 0)) == "AT*PCMD=7,1,0,0,1050253722,0\r");
  CHECK(pcmd_from_control(control(0, 0, -1, 0)).gaz == -1.0f);
}

TEST_CASE("counter-clockwise u_psi is negative yaw") {
  CHECK(pcmd_from_control(control(0, 0, 0, 0.3)).yaw == -0.3f);
  // Clockwise (u_psi < 0) is node's clockwise(0.3): +0.3 in the yaw slot.
  CHECK(wire(control(0, 0, 0, -0.3)) == "AT*PCMD=7,1,0,0,0,1050253722\r");
}

TEST_CASE("the mapping clamps, refuses NaN and inverts") {
  const Pcmd clamped = pcmd_from_control(control(2, -3, 1.5, -7));
  CHECK(clamped == Pcmd{pcmd_flags::kProgressive, 1.0f, -1.0f, 1.0f, 1.0f});
  CHECK(pcmd_from_control(control(std::numeric_limits<double>::quiet_NaN(), 0, 0, 0)) ==
        Pcmd::hover());
  CHECK(pcmd_from_control(control(0, 0, std::numeric_limits<double>::infinity(), 0)).is_hover());

  const model::Control u = control(0.25, -0.5, 0.75, -1.0);
  const model::Control back = control_from_pcmd(pcmd_from_control(u));
  for (int i = 0; i < model::kControlDim; ++i) CHECK(back[i] == u[i]);  // exact in float
  const model::Control from_bad =
      control_from_pcmd(Pcmd{1, std::numeric_limits<float>::quiet_NaN(), 4.0f, -4.0f, 0});
  CHECK(from_bad[model::kUs] == 0.0);
  CHECK(from_bad[model::kUf] == -1.0);
  CHECK(from_bad[model::kUz] == -1.0);
}
