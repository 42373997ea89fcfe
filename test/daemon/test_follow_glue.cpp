// The daemon's side of the follow mission: the target resolved among the
// extra trackers, its poses adapted, the supervisor landing when it is lost,
// and the events described for the log.
#include <catch2/catch.hpp>
#include <chrono>
#include <cstring>

#include "quadtrack/config/config.hpp"
#include "quadtrack/daemon/adapters.hpp"
#include "quadtrack/daemon/app/daemon_settings.hpp"
#include "quadtrack/daemon/flight_loop.hpp"
#include "quadtrack/daemon/supervisor.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using namespace std::chrono_literals;

namespace {
config::Config follow_config() {
  auto c = config::Config::from_file(QUADTRACK_SOURCE_DIR "/config/sim.yaml");
  c.set("mission.type", "follow");
  c.set("mission.follow.tracker", "robot");
  c.set("mocap.extra_trackers", "[wand, {name: robot, sensor: 0}]");
  return c;
}

// Every input healthy, the drone flying (the supervisor adopts it: hold).
SupervisorInput healthy_airborne() {
  SupervisorInput in;
  in.now = TimePoint{} + 100s;
  in.link_ready = in.has_navdata = in.has_pose = true;
  in.drone = DroneState::kFlying;
  return in;
}
}  // namespace

TEST_CASE("follow glue: the target is found among mocap.extra_trackers by name") {
  auto c = follow_config();
  c.set("missions.wand.type", "follow");
  c.set("missions.wand.follow.tracker", "wand");
  c.set("missions.small.type", "hover");
  const auto s = DaemonSettings::from_config(c);
  REQUIRE(s.missions.size() == 3);
  CHECK(s.missions[0].name == "follow");
  CHECK(s.missions[0].target == 2);  // subscription 0 is the drone, 1 the wand, 2 the robot
  for (const auto& m : s.missions) {
    if (m.name == "wand") CHECK(m.target == 1);
    if (m.name == "small") CHECK(m.target == 0);
  }
  const auto loop = make_flight_loop(s, TimePoint{});
  CHECK(loop->mission_count() == 3);
  CHECK(loop->find_mission("follow") == 0);
}

TEST_CASE("follow glue: a target that is not an extra tracker is a config error naming the key") {
  auto c = follow_config();
  c.set("mission.follow.tracker", "robto");
  CHECK_THROWS_WITH(
      DaemonSettings::from_config(c),
      Catch::StartsWith("mission.follow.tracker: 'robto' is not in mocap.extra_trackers"));
  auto d = follow_config();
  d.set("mission.follow.tracker", "drone1");  // the drone's own body is not a target
  CHECK_THROWS_WITH(DaemonSettings::from_config(d), Catch::StartsWith("mission.follow.tracker"));
  auto e = follow_config();
  e.set("missions.far.type", "follow");
  e.set("missions.far.follow.tracker", "t9");
  e.set("mocap.extra_trackers", "[robot, t1, t2, t3, t4, t5, t6, t7, t8, t9]");
  CHECK_THROWS_WITH(DaemonSettings::from_config(e),
                    Catch::StartsWith("missions.far.follow.tracker"));
}

TEST_CASE("follow glue: a target pose is observed at its receive time since the origin") {
  mocap::TrackedPose p;
  p.position = {1, -2, 0.5};
  p.yaw = 0.75;
  const TimePoint origin = TimePoint{} + 10s;
  p.receive_time = origin + 1500ms;
  const auto o = target_observation(p, origin);
  CHECK(o.t_s == Approx(1.5));
  CHECK(o.pose == control::Target(1, -2, 0.5, 0.75));
}

TEST_CASE("follow glue: the supervisor lands when the mission aborts") {
  Supervisor sup;
  SupervisorInput in = healthy_airborne();
  SupervisorOutput out;
  sup.update(in, out);  // init -> flying (found airborne): hold
  REQUIRE(out.state == SupervisorState::kFlying);
  in.request = SupervisorRequest::kMission;
  in.now += 10ms;
  sup.update(in, out);
  in.request = SupervisorRequest::kNone;
  in.now += 10ms;
  sup.update(in, out);  // at the start point (the origin): the mission runs
  REQUIRE(out.demand == ControlDemand::kMission);
  in.mission_aborted = true;
  in.now += 10ms;
  CHECK(sup.update(in, out) == SupervisorResult::kTransition);
  CHECK(out.state == SupervisorState::kLanding);
  CHECK(out.reason == TransitionReason::kTargetLost);
  CHECK(std::string(to_string(out.reason)) == "target_lost");
  CHECK(out.flight_request == ardrone::FlightRequest::kLand);
}

TEST_CASE("follow glue: an abort outside a mission is ignored") {
  Supervisor sup;
  SupervisorInput in = healthy_airborne();
  SupervisorOutput out;
  sup.update(in, out);
  in.mission_aborted = true;  // holding: not on the mission
  in.now += 10ms;
  sup.update(in, out);
  CHECK(out.state == SupervisorState::kFlying);
  CHECK(out.demand == ControlDemand::kHold);
}

TEST_CASE("follow glue: events are described as from -> to: reason") {
  char text[64];
  control::FollowEvent e{control::FollowState::kTracking, control::FollowState::kHolding,
                         control::FollowReason::kTargetStale, 1.0};
  CHECK(describe(e, text, sizeof text) == std::strlen("tracking -> holding: target_stale"));
  CHECK(std::string(text) == "tracking -> holding: target_stale");
  e.from = e.to = control::FollowState::kTracking;
  e.reason = control::FollowReason::kFenceReached;
  describe(e, text, sizeof text);
  CHECK(std::string(text) == "tracking: fence_reached");
  char small[8];
  CHECK(describe(e, small, sizeof small) == 7);
  CHECK(std::string(small) == "trackin");
}
