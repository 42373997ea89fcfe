// The seams: pose, navdata velocity (mm/s, vy to the right), drone state and
// the command, including the PCMD signs the session finally sends.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <limits>

#include "quadtrack/ardrone/pcmd_mapping.hpp"
#include "quadtrack/daemon/adapters.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using namespace std::chrono_literals;

TEST_CASE("adapters: a mocap pose is measured at its receive time since the origin") {
  const TimePoint origin = TimePoint{} + 1000s;
  mocap::TrackedPose pose;
  pose.position = {1.5, -0.25, 1.2};
  pose.yaw = 0.7;
  pose.receive_time = origin + 2500ms;
  const auto m = pose_measurement(pose, origin);
  CHECK(m.t_s == Approx(2.5));
  CHECK(m.x == 1.5);
  CHECK(m.y == -0.25);
  CHECK(m.z == 1.2);
  CHECK(m.psi == 0.7);
  pose.receive_time = origin - 10ms;  // before the origin: negative, not wrapped
  CHECK(pose_measurement(pose, origin).t_s == Approx(-0.01));
}

TEST_CASE("adapters: navdata velocity is mm/s with vy to the right") {
  const TimePoint origin = TimePoint{} + 5s;
  ardrone::NavdataDemo demo;
  demo.vx_mm_s = 250.0f;   // forward
  demo.vy_mm_s = -100.0f;  // to the left
  const auto v = velocity_measurement(demo, origin + 40ms, origin);
  CHECK(v.t_s == Approx(0.04));
  CHECK(v.vx_V == Approx(0.25));
  CHECK(v.vy_V == Approx(0.10));  // controller frame: left is positive
}

TEST_CASE("adapters: drone state from ctrl_state and the emergency bit") {
  ardrone::Navdata n;
  CHECK(drone_state(false, n) == DroneState::kUnknown);
  CHECK(drone_state(true, n) == DroneState::kUnknown);  // no demo block
  n.has_demo = true;
  using ardrone::CtrlState;
  const std::pair<CtrlState, DroneState> table[] = {
      {CtrlState::kDefault, DroneState::kLanded},      {CtrlState::kInit, DroneState::kLanded},
      {CtrlState::kLanded, DroneState::kLanded},       {CtrlState::kFlying, DroneState::kFlying},
      {CtrlState::kHovering, DroneState::kFlying},     {CtrlState::kTest, DroneState::kUnknown},
      {CtrlState::kTakingOff, DroneState::kTakingOff}, {CtrlState::kGotoFix, DroneState::kFlying},
      {CtrlState::kLanding, DroneState::kLanding},     {CtrlState::kLooping, DroneState::kFlying},
  };
  for (const auto& [ctrl, expected] : table) {
    n.demo.ctrl_state = ardrone::make_ctrl_state(ctrl, 0);
    INFO(ardrone::ctrl_state_name(static_cast<std::uint16_t>(ctrl)));
    CHECK(drone_state(true, n) == expected);
  }
  n.demo.ctrl_state = ardrone::make_ctrl_state(CtrlState::kFlying);
  n.state = ardrone::state_bits::kEmergency;
  CHECK(drone_state(true, n) == DroneState::kEmergency);
  n.demo.ctrl_state = 42u << 16;
  n.state = 0;
  CHECK(drone_state(true, n) == DroneState::kUnknown);
}

namespace {
control::ControllerOutput flying_output(const model::Control& u) {
  control::ControllerOutput c;
  c.mode = control::ControlMode::kMission;
  c.result = control::ControlResult::kOk;
  c.u = u;
  return c;
}
SupervisorOutput demanding(ControlDemand demand) {
  SupervisorOutput s;
  s.demand = demand;
  return s;
}
}  // namespace

TEST_CASE("adapters: the command carries u only while the supervisor lets it fly") {
  const model::Control u(0.3, -0.2, 0.1, 0.05);
  for (const auto demand : {ControlDemand::kIdle, ControlDemand::kHover}) {
    const auto cmd = session_command(flying_output(u), demanding(demand));
    CHECK(cmd.hover);
  }
  for (const auto demand : {ControlDemand::kHold, ControlDemand::kMission}) {
    const auto cmd = session_command(flying_output(u), demanding(demand));
    CHECK_FALSE(cmd.hover);
    CHECK(cmd.u == u);
  }
  // A controller fault or hover mode, or a non-finite u, hovers whatever the supervisor says.
  auto faulty = flying_output(u);
  faulty.result = control::ControlResult::kSolverFault;
  CHECK(session_command(faulty, demanding(ControlDemand::kMission)).hover);
  auto hover = flying_output(u);
  hover.mode = control::ControlMode::kHover;
  CHECK(session_command(hover, demanding(ControlDemand::kMission)).hover);
  auto idle = flying_output(u);
  idle.mode = control::ControlMode::kIdle;
  CHECK(session_command(idle, demanding(ControlDemand::kHold)).hover);
  auto nan = flying_output(model::Control(std::numeric_limits<double>::quiet_NaN(), 0, 0, 0));
  CHECK(session_command(nan, demanding(ControlDemand::kMission)).hover);
}

TEST_CASE("adapters: forward and left in the controller are nose-down and left bank on PCMD") {
  const auto cmd = session_command(flying_output(model::Control(0.5, 0.4, 0.3, 0.2)),
                                   demanding(ControlDemand::kMission));
  const ardrone::Pcmd pcmd = ardrone::pcmd_from_control(cmd.u);
  CHECK_FALSE(pcmd.is_hover());
  CHECK(pcmd.pitch == Approx(-0.5));  // nose down: forward
  CHECK(pcmd.roll == Approx(-0.4));   // bank left: +y
  CHECK(pcmd.gaz == Approx(0.3));
  CHECK(pcmd.yaw == Approx(-0.2));  // counter-clockwise
}

TEST_CASE("adapters: the controller verdict names its fault") {
  control::ControllerOutput c;
  c.result = control::ControlResult::kIdle;
  CHECK(controller_verdict(c) == ControllerVerdict::kOk);
  c.result = control::ControlResult::kOk;
  CHECK(controller_verdict(c) == ControllerVerdict::kOk);
  c.result = control::ControlResult::kSolverFault;
  CHECK(controller_verdict(c) == ControllerVerdict::kSolverFault);
  c.result = control::ControlResult::kSolverNotConverged;
  CHECK(controller_verdict(c) == ControllerVerdict::kNotConverged);
  c.result = control::ControlResult::kEstimateFault;
  CHECK(controller_verdict(c) == ControllerVerdict::kEstimateFault);
}
