// The supervisor as a truth table over its inputs (every combination of
// mocap, navdata, battery, geofence, controller verdict, operator request and
// drone state, from each state it can be in), the way PX4 tests its
// controller's validity; then sequences on a virtual clock for the grace
// periods, autostart, shutdown and emergency.
#include <catch2/catch.hpp>
#include <chrono>
#include <sstream>
#include <utility>

#include "quadtrack/config/config.hpp"
#include "quadtrack/daemon/supervisor.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using namespace std::chrono_literals;
using ardrone::FlightRequest;

namespace {

constexpr auto kTick = 10ms;

SupervisorSettings test_settings() {
  SupervisorSettings s;
  s.mocap_stale_s = 0.15;
  s.navdata_stale_s = 0.5;
  s.mocap_grace_s = 1.0;
  s.navdata_grace_s = 2.0;
  s.geofence_grace_s = 0.5;
  s.controller_grace_s = 1.5;
  s.battery_land_pct = 25;
  s.battery_takeoff_pct = 30;
  s.takeoff_timeout_s = 8.0;
  s.land_retry_s = 3.0;
  s.mission_start_radius_m = 0.15;
  s.geofence.min = {-3, -3, -0.5};
  s.geofence.max = {3, 3, 3};
  return s;
}

// Healthy inputs at the hover point (0, 0, 1).
SupervisorInput healthy(DroneState drone) {
  SupervisorInput in;
  in.link_ready = true;
  in.drone = drone;
  in.has_navdata = true;
  in.navdata_age_s = 0.02;
  in.has_pose = true;
  in.pose_age_s = 0.005;
  in.position = {0, 0, 1};
  in.battery_pct = 80;
  in.mission_start = control::Target(0, 0, 1, 0);
  return in;
}

// A supervisor on a virtual clock.
struct Bench {
  Supervisor supervisor{test_settings()};
  TimePoint now = TimePoint{} + 100s;
  SupervisorOutput out;
  int transitions = 0;

  SupervisorOutput& step(SupervisorInput in) {
    now += kTick;
    in.now = now;
    if (supervisor.update(in, out) == SupervisorResult::kTransition) ++transitions;
    return out;
  }
  void run(const SupervisorInput& in, std::chrono::milliseconds duration) {
    for (auto t = 0ms; t < duration; t += kTick) step(in);
  }
};

enum class Start { kLanded, kTakingOff, kFlyingHold, kFlyingMission, kLanding, kEmergency };
const char* name(Start s) {
  switch (s) {
    case Start::kLanded:
      return "landed";
    case Start::kTakingOff:
      return "taking_off";
    case Start::kFlyingHold:
      return "flying_hold";
    case Start::kFlyingMission:
      return "flying_mission";
    case Start::kLanding:
      return "landing";
    case Start::kEmergency:
      return "emergency";
  }
  return "?";
}

// Drives a fresh supervisor into `start` with healthy inputs only.
void reach(Bench& b, Start start) {
  b.step(healthy(DroneState::kLanded));
  REQUIRE(b.out.state == SupervisorState::kLanded);
  if (start == Start::kLanded) return;
  if (start == Start::kEmergency) {
    auto in = healthy(DroneState::kLanded);
    in.request = SupervisorRequest::kEmergency;
    b.step(in);
    b.step(healthy(DroneState::kEmergency));
    REQUIRE(b.out.state == SupervisorState::kEmergency);
    return;
  }
  auto in = healthy(DroneState::kLanded);
  in.request = SupervisorRequest::kTakeoff;
  b.step(in);
  REQUIRE(b.out.state == SupervisorState::kTakingOff);
  b.step(healthy(DroneState::kTakingOff));
  if (start == Start::kTakingOff) return;
  b.step(healthy(DroneState::kFlying));
  REQUIRE(b.out.state == SupervisorState::kFlying);
  if (start == Start::kFlyingHold) return;
  if (start == Start::kLanding) {
    in = healthy(DroneState::kFlying);
    in.request = SupervisorRequest::kLand;
    b.step(in);
    REQUIRE(b.out.state == SupervisorState::kLanding);
    b.step(healthy(DroneState::kLanding));
    return;
  }
  in = healthy(DroneState::kFlying);
  in.request = SupervisorRequest::kMission;
  b.step(in);
  b.step(healthy(DroneState::kFlying));
  REQUIRE(b.out.demand == ControlDemand::kMission);
}

struct Case {
  Start start;
  bool mocap, navdata, battery, inside, solver;
  SupervisorRequest request;
  DroneState drone;
};

struct Expect {
  SupervisorState state;
  FlightRequest flight_request;
  ControlDemand demand;
  bool refused = false;
};

Expect expected_before_reset(const Case& c);

// The expected outcome of one tick, written from the rules in supervisor.hpp:
// a reset outside emergency is refused too (not_in_emergency), unless the
// drone's own emergency takes the supervisor there on this tick.
Expect expected(const Case& c) {
  Expect e = expected_before_reset(c);
  if (c.request == SupervisorRequest::kReset && c.start != Start::kEmergency &&
      c.drone != DroneState::kEmergency)
    e.refused = true;
  return e;
}

Expect expected_before_reset(const Case& c) {
  using S = SupervisorState;
  using D = ControlDemand;
  using R = SupervisorRequest;
  const bool fault = !c.mocap || !c.navdata || !c.inside || !c.solver;
  if (c.start != Start::kEmergency && c.request == R::kEmergency)
    return {S::kEmergency, FlightRequest::kEmergency, D::kIdle};
  if (c.start != Start::kEmergency && c.drone == DroneState::kEmergency)
    return {S::kEmergency, FlightRequest::kNone, D::kIdle};
  switch (c.start) {
    case Start::kLanded: {
      if (c.drone == DroneState::kFlying || c.drone == DroneState::kTakingOff) {
        if (!c.battery) return {S::kLanding, FlightRequest::kLand, D::kHover};
        if (fault) return {S::kFailsafe, FlightRequest::kNone, D::kHover};
        return {S::kFlying, FlightRequest::kNone, D::kHold};
      }
      // Only a take-off takes off: a mission or a hold on the ground is refused.
      const bool wants = c.request == R::kTakeoff;
      if (wants && c.mocap && c.navdata && c.battery && c.inside && c.drone == DroneState::kLanded)
        return {S::kTakingOff, FlightRequest::kTakeoff, D::kHover};
      return {S::kLanded, FlightRequest::kNone, D::kIdle,
              wants || c.request == R::kHold || c.request == R::kMission};
    }
    case Start::kTakingOff:
      if (c.request == R::kLand || !c.battery)  // landing: a request to fly is refused
        return {S::kLanding, FlightRequest::kLand, D::kHover,
                c.request == R::kTakeoff || c.request == R::kHold || c.request == R::kMission};
      if (c.drone == DroneState::kFlying) {
        if (fault) return {S::kFailsafe, FlightRequest::kNone, D::kHover};
        return {S::kFlying, FlightRequest::kNone, D::kHold};
      }
      return {S::kTakingOff, FlightRequest::kNone, D::kHover};
    case Start::kFlyingHold:
    case Start::kFlyingMission: {
      if (c.request == R::kLand) return {S::kLanding, FlightRequest::kLand, D::kHover};
      if (c.drone == DroneState::kLanded) return {S::kLanded, FlightRequest::kNone, D::kIdle};
      if (c.drone == DroneState::kLanding || !c.battery)
        return {S::kLanding, FlightRequest::kLand, D::kHover};
      if (fault)
        return {S::kFailsafe, FlightRequest::kNone, D::kHover,
                c.request == R::kHold || c.request == R::kMission || c.request == R::kTakeoff};
      // A mission goes on only while the drone reports flying.
      const D keep = c.start == Start::kFlyingMission && c.drone == DroneState::kFlying
                         ? D::kMission
                         : D::kHold;
      if (c.request == R::kHold) return {S::kFlying, FlightRequest::kNone, D::kHold};
      if (c.request == R::kMission)  // restarts from its start point (a hold there first)
        return {S::kFlying, FlightRequest::kNone, D::kHold, c.drone != DroneState::kFlying};
      return {S::kFlying, FlightRequest::kNone, keep, c.request == R::kTakeoff};
    }
    case Start::kLanding: {
      const bool flight_request =
          c.request == R::kTakeoff || c.request == R::kHold || c.request == R::kMission;
      if (c.drone == DroneState::kLanded)
        return {S::kLanded, FlightRequest::kNone, D::kIdle, flight_request};
      return {S::kLanding, FlightRequest::kNone, D::kHover, flight_request};
    }
    case Start::kEmergency: {
      const bool flight_request =
          c.request == R::kTakeoff || c.request == R::kHold || c.request == R::kMission;
      if (c.request == R::kReset && c.drone == DroneState::kLanded)
        return {S::kLanded, FlightRequest::kNone, D::kIdle};
      if (c.request == R::kReset && c.drone == DroneState::kEmergency)
        return {S::kEmergency, FlightRequest::kClearEmergency, D::kIdle};
      return {S::kEmergency, FlightRequest::kNone, D::kIdle, flight_request};
    }
  }
  return {};
}

SupervisorInput inputs(const Case& c) {
  SupervisorInput in = healthy(c.drone);
  if (!c.mocap) in.pose_age_s = 0.4;
  if (!c.navdata) in.navdata_age_s = 1.0;
  if (!c.battery) in.battery_pct = 10;
  if (!c.inside) in.position = {4, 0, 1};
  if (!c.solver) in.controller = ControllerVerdict::kSolverFault;
  in.request = c.request;
  return in;
}

std::string describe(const Case& c) {
  std::ostringstream s;
  s << "from " << name(c.start) << ": mocap " << (c.mocap ? "ok" : "stale") << ", navdata "
    << (c.navdata ? "ok" : "stale") << ", battery " << (c.battery ? "ok" : "low") << ", "
    << (c.inside ? "inside" : "outside") << ", solver " << (c.solver ? "ok" : "fault")
    << ", request " << to_string(c.request) << ", drone " << to_string(c.drone);
  return s.str();
}

}  // namespace

TEST_CASE("supervisor truth table: every combination of inputs from every state") {
  const Start starts[] = {Start::kLanded,        Start::kTakingOff, Start::kFlyingHold,
                          Start::kFlyingMission, Start::kLanding,   Start::kEmergency};
  const SupervisorRequest requests[] = {SupervisorRequest::kNone,    SupervisorRequest::kTakeoff,
                                        SupervisorRequest::kLand,    SupervisorRequest::kHold,
                                        SupervisorRequest::kMission, SupervisorRequest::kEmergency,
                                        SupervisorRequest::kReset};
  const DroneState drones[] = {DroneState::kLanded, DroneState::kTakingOff, DroneState::kFlying,
                               DroneState::kLanding, DroneState::kEmergency};
  int cases = 0, mismatches = 0;
  for (const Start start : starts)
    for (int bits = 0; bits < 32; ++bits)
      for (const SupervisorRequest request : requests)
        for (const DroneState drone : drones) {
          const Case c{start,           (bits & 1) != 0,  (bits & 2) != 0, (bits & 4) != 0,
                       (bits & 8) != 0, (bits & 16) != 0, request,         drone};
          Bench b;
          reach(b, start);
          const SupervisorState before = b.supervisor.state();
          const SupervisorOutput& out = b.step(inputs(c));
          const Expect e = expected(c);
          ++cases;
          const bool match = out.state == e.state && out.flight_request == e.flight_request &&
                             out.demand == e.demand && out.request_refused == e.refused;
          if (!match && ++mismatches <= 5) {
            INFO(describe(c));
            CHECK(to_string(out.state) == std::string(to_string(e.state)));
            CHECK(ardrone::to_string(out.flight_request) == ardrone::to_string(e.flight_request));
            CHECK(to_string(out.demand) == std::string(to_string(e.demand)));
            CHECK(out.request_refused == e.refused);
          }
          // Safety invariants, whatever the table says.
          const bool healthy_all = c.mocap && c.navdata && c.inside && c.solver && c.battery;
          if (out.demand == ControlDemand::kMission) {
            INFO(describe(c));
            CHECK((healthy_all && drone == DroneState::kFlying));
          }
          if (out.demand == ControlDemand::kHold) {
            INFO(describe(c));
            CHECK((c.mocap && c.inside && c.solver));
          }
          if (out.flight_request == FlightRequest::kTakeoff) {
            INFO(describe(c));
            // (the controller does not run on the ground: its verdict does not matter)
            CHECK((c.mocap && c.navdata && c.battery && c.inside && drone == DroneState::kLanded &&
                   start == Start::kLanded));
          }
          // A change of state is always reported, with the state it left.
          if (out.state != before && !(out.transition && out.from == before)) {
            INFO(describe(c));
            FAIL("state changed without a reported transition");
          }
        }
  CHECK(cases == 6 * 32 * 7 * 5);
  CHECK(mismatches == 0);
}

TEST_CASE("supervisor: each transition is reported once with its reason") {
  Bench b;
  b.step(healthy(DroneState::kLanded));
  CHECK(b.out.transition);
  CHECK(b.out.from == SupervisorState::kInit);
  CHECK(b.out.reason == TransitionReason::kLinkUp);
  b.run(healthy(DroneState::kLanded), 500ms);
  CHECK(b.transitions == 1);

  auto in = healthy(DroneState::kLanded);
  in.request = SupervisorRequest::kTakeoff;
  b.step(in);
  CHECK(b.out.reason == TransitionReason::kOperatorTakeoff);
  b.run(healthy(DroneState::kTakingOff), 1s);
  b.run(healthy(DroneState::kFlying), 1s);
  CHECK(b.transitions == 3);
  auto stale = healthy(DroneState::kFlying);
  stale.pose_age_s = 0.3;
  b.run(stale, 500ms);
  CHECK(b.transitions == 4);
  CHECK(b.out.state == SupervisorState::kFailsafe);
  CHECK(b.out.fault == TransitionReason::kMocapStale);
}

TEST_CASE("supervisor: not flying until the link is up and navdata has come") {
  Bench b;
  auto in = healthy(DroneState::kLanded);
  in.link_ready = false;
  in.request = SupervisorRequest::kTakeoff;
  b.run(in, 300ms);
  CHECK(b.out.state == SupervisorState::kInit);
  CHECK(b.out.flight_request == FlightRequest::kNone);
  in.link_ready = true;
  in.has_navdata = false;
  b.run(in, 300ms);
  CHECK(b.out.state == SupervisorState::kInit);
}

TEST_CASE("supervisor: found airborne at start it holds where the drone is") {
  Bench b;
  auto in = healthy(DroneState::kFlying);
  in.position = {1, 2, 1.2};
  in.yaw_rad = 0.3;
  b.step(in);
  CHECK(b.out.state == SupervisorState::kFlying);
  CHECK(b.out.demand == ControlDemand::kHold);
  CHECK(b.out.hold_target(0) == 1);
  CHECK(b.out.hold_target(1) == 2);
  CHECK(b.out.hold_target(3) == Approx(0.3));
}

namespace {
// Flying and holding, at tick `b.now`.
void fly(Bench& b) {
  reach(b, Start::kFlyingHold);
  b.run(healthy(DroneState::kFlying), 200ms);
}
// Runs `in` until the supervisor leaves failsafe; returns how long it hovered.
std::chrono::milliseconds hover_time(Bench& b, const SupervisorInput& in) {
  auto t = 0ms;
  b.step(in);
  REQUIRE(b.out.state == SupervisorState::kFailsafe);
  REQUIRE(b.out.demand == ControlDemand::kHover);
  while (b.out.state == SupervisorState::kFailsafe && t < 30s) {
    b.step(in);
    t += kTick;
  }
  return t;
}
}  // namespace

TEST_CASE("supervisor: mocap stale hovers - then lands after its grace period") {
  Bench b;
  fly(b);
  auto in = healthy(DroneState::kFlying);
  in.pose_age_s = 0.2;
  const auto hovered = hover_time(b, in);
  CHECK(b.out.state == SupervisorState::kLanding);
  CHECK(b.out.flight_request == FlightRequest::kLand);
  CHECK(b.out.reason == TransitionReason::kMocapStale);
  CHECK(hovered == 1000ms);  // mocap_grace_s, to the tick
}

TEST_CASE("supervisor: mocap back within its grace period holds - no landing") {
  Bench b;
  fly(b);
  auto in = healthy(DroneState::kFlying);
  in.pose_age_s = 0.2;
  b.run(in, 900ms);
  CHECK(b.out.state == SupervisorState::kFailsafe);
  auto back = healthy(DroneState::kFlying);
  back.position = {0.5, 0.1, 1.1};
  b.step(back);
  CHECK(b.out.state == SupervisorState::kFlying);
  CHECK(b.out.reason == TransitionReason::kRecovered);
  CHECK(b.out.demand == ControlDemand::kHold);
  CHECK(b.out.hold_target(0) == 0.5);
  b.run(back, 3s);
  CHECK(b.out.state == SupervisorState::kFlying);
}

TEST_CASE("supervisor: the staleness thresholds are the configured ones") {
  Bench b;
  fly(b);
  auto in = healthy(DroneState::kFlying);
  in.pose_age_s = 0.15;  // at the threshold: still fresh
  in.navdata_age_s = 0.5;
  b.step(in);
  CHECK(b.out.state == SupervisorState::kFlying);
  in.pose_age_s = 0.151;
  b.step(in);
  CHECK(b.out.state == SupervisorState::kFailsafe);
  CHECK(b.out.fault == TransitionReason::kMocapStale);
  Bench c;
  fly(c);
  in = healthy(DroneState::kFlying);
  in.navdata_age_s = 0.51;
  c.step(in);
  CHECK(c.out.fault == TransitionReason::kNavdataLost);
}

TEST_CASE("supervisor: navdata lost hovers - then lands if it persists") {
  Bench b;
  fly(b);
  auto in = healthy(DroneState::kFlying);
  in.navdata_age_s = 0.8;
  const auto hovered = hover_time(b, in);
  CHECK(b.out.state == SupervisorState::kLanding);
  CHECK(b.out.reason == TransitionReason::kNavdataLost);
  CHECK(hovered == 2000ms);
}

TEST_CASE("supervisor: outside the geofence hovers - then lands") {
  Bench b;
  fly(b);
  auto in = healthy(DroneState::kFlying);
  in.position = {0, 3.2, 1};
  const auto hovered = hover_time(b, in);
  CHECK(b.out.reason == TransitionReason::kGeofence);
  CHECK(hovered == 500ms);
}

TEST_CASE("supervisor: each controller fault hovers and recovers - a lasting one lands") {
  const std::pair<ControllerVerdict, TransitionReason> faults[] = {
      {ControllerVerdict::kSolverFault, TransitionReason::kSolverFault},
      {ControllerVerdict::kNotConverged, TransitionReason::kSolverNotConverged},
      {ControllerVerdict::kEstimateFault, TransitionReason::kEstimateFault}};
  for (const auto& [verdict, reason] : faults) {
    INFO("controller verdict " << static_cast<int>(verdict));
    Bench b;
    fly(b);
    auto in = healthy(DroneState::kFlying);
    in.controller = verdict;
    b.step(in);
    CHECK(b.out.demand == ControlDemand::kHover);
    CHECK(b.out.fault == reason);
    b.step(healthy(DroneState::kFlying));
    CHECK(b.out.demand == ControlDemand::kHold);
    const auto hovered = hover_time(b, in);
    CHECK(hovered == 1500ms);
    CHECK(b.out.reason == reason);
  }
}

TEST_CASE("supervisor: the grace period runs from the first fault when faults alternate") {
  Bench b;
  fly(b);
  auto mocap = healthy(DroneState::kFlying);
  mocap.pose_age_s = 0.3;
  auto solver = healthy(DroneState::kFlying);
  solver.controller = ControllerVerdict::kSolverFault;
  auto t = 0ms;
  while (t < 5s) {
    b.step((t / kTick) % 2 == 0 ? mocap : solver);
    t += kTick;
    if (b.out.state == SupervisorState::kLanding) break;
  }
  CHECK(b.out.state == SupervisorState::kLanding);
  CHECK(t <= 1500ms);
}

TEST_CASE("supervisor: low battery lands at once - from flying and from failsafe") {
  Bench b;
  fly(b);
  auto in = healthy(DroneState::kFlying);
  in.battery_pct = 24.9;
  b.step(in);
  CHECK(b.out.state == SupervisorState::kLanding);
  CHECK(b.out.reason == TransitionReason::kBatteryLow);
  CHECK(b.out.flight_request == FlightRequest::kLand);

  Bench c;
  fly(c);
  auto stale = healthy(DroneState::kFlying);
  stale.pose_age_s = 0.3;
  c.step(stale);
  CHECK(c.out.state == SupervisorState::kFailsafe);
  stale.battery_pct = 20;
  c.step(stale);
  CHECK(c.out.state == SupervisorState::kLanding);
  CHECK(c.out.reason == TransitionReason::kBatteryLow);
}

TEST_CASE("supervisor: no take-off below the take-off battery level") {
  Bench b;
  b.step(healthy(DroneState::kLanded));
  auto in = healthy(DroneState::kLanded);
  in.battery_pct = 29;
  in.request = SupervisorRequest::kTakeoff;
  b.step(in);
  CHECK(b.out.state == SupervisorState::kLanded);
  CHECK(b.out.request_refused);
  CHECK(b.out.refused_because == TransitionReason::kBatteryLow);
}

TEST_CASE("supervisor: landing repeats the land request while airborne and ends landed") {
  Bench b;
  reach(b, Start::kLanding);
  int requests = 0;
  for (auto t = 0ms; t < 7s; t += kTick) {
    b.step(healthy(DroneState::kLanding));
    if (b.out.flight_request == FlightRequest::kLand) ++requests;
  }
  CHECK(requests == 2);  // land_retry_s = 3
  b.step(healthy(DroneState::kLanded));
  CHECK(b.out.state == SupervisorState::kLanded);
  CHECK(b.out.flight_ended);
}

TEST_CASE("supervisor: a take-off that does not happen times out and lands") {
  Bench b;
  reach(b, Start::kTakingOff);
  b.run(healthy(DroneState::kLanded), 7900ms);
  CHECK(b.out.state == SupervisorState::kTakingOff);
  b.run(healthy(DroneState::kLanded), 200ms);
  CHECK(b.out.state == SupervisorState::kLanded);  // landing saw it on the ground
}

TEST_CASE("supervisor: autostart waits for health - flies the mission once - lands") {
  Bench b;
  auto in = healthy(DroneState::kLanded);
  in.autostart = true;
  in.pose_age_s = 1.0;  // mocap not yet there
  b.run(in, 500ms);
  CHECK(b.out.state == SupervisorState::kLanded);
  CHECK_FALSE(b.out.request_refused);  // autostart waits silently
  in.pose_age_s = 0.01;
  b.step(in);
  CHECK(b.out.state == SupervisorState::kTakingOff);
  CHECK(b.out.reason == TransitionReason::kAutostart);
  CHECK(b.out.flight_request == FlightRequest::kTakeoff);
  in.drone = DroneState::kFlying;
  in.position = {0, 0, 1.0};
  in.mission_start = control::Target(0, 0, 1.5, 0);
  b.run(in, 1s);
  // Holding at the mission's start point until it gets there.
  CHECK(b.out.demand == ControlDemand::kHold);
  CHECK(b.out.hold_target(2) == 1.5);
  CHECK(b.out.on_mission);
  in.position = {0.05, 0, 1.4};
  b.step(in);
  CHECK(b.out.start_mission);
  CHECK(b.out.reason == TransitionReason::kMissionStarted);
  CHECK(b.out.demand == ControlDemand::kMission);
  b.step(in);
  CHECK_FALSE(b.out.start_mission);
  in.mission_finished = true;
  b.step(in);
  CHECK(b.out.state == SupervisorState::kLanding);
  CHECK(b.out.reason == TransitionReason::kMissionComplete);
  in.drone = DroneState::kLanded;
  b.step(in);
  CHECK(b.out.state == SupervisorState::kLanded);
  CHECK(b.out.flight_ended);
  in.mission_finished = false;
  b.run(in, 1s);
  CHECK(b.out.state == SupervisorState::kLanded);  // once only
}

namespace {
// Airborne by autostart (or by an operator's take-off, then a mission request
// during it), setting out for a mission start point at (0, 0, 1.5), the drone
// held off it at `position`.
Bench approaching(bool autostart, std::array<double, 3> position, SupervisorInput& in) {
  Bench b;
  in = healthy(DroneState::kLanded);
  in.mission_start = control::Target(0, 0, 1.5, 0);
  b.step(in);  // init -> landed
  if (autostart) {
    in.autostart = true;
  } else {
    in.request = SupervisorRequest::kTakeoff;
  }
  b.step(in);
  REQUIRE(b.out.state == SupervisorState::kTakingOff);
  if (!autostart) {
    in.request = SupervisorRequest::kMission;
    b.step(in);
    REQUIRE_FALSE(b.out.request_refused);
  }
  in.request = SupervisorRequest::kNone;
  in.drone = DroneState::kFlying;
  in.position = position;
  b.step(in);
  REQUIRE(b.out.state == SupervisorState::kFlying);
  REQUIRE(b.out.on_mission);
  return b;
}
}  // namespace

TEST_CASE(
    "supervisor: short of the start point - the mission starts after its time-out within the wide "
    "radius") {
  SupervisorInput in;
  // A steady wind holds it 0.3 m off (beyond the 0.15 m radius, within 0.5 m).
  Bench b = approaching(true, {0.3, 0, 1.5}, in);
  const auto timeout = std::chrono::milliseconds(
      static_cast<int>(b.supervisor.settings().mission_start_timeout_s * 1000));
  b.run(in, timeout - 50ms);
  CHECK(b.out.demand == ControlDemand::kHold);  // still on its way
  CHECK_FALSE(b.out.start_mission);
  CHECK(b.out.on_mission);
  b.run(in, 100ms);
  CHECK(b.out.state == SupervisorState::kFlying);
  CHECK(b.out.demand == ControlDemand::kMission);
  CHECK(b.out.on_mission);
  // Reported once, with its own reason.
  b.transitions = 0;
  b.run(in, 1s);
  CHECK(b.transitions == 0);
  CHECK(b.out.demand == ControlDemand::kMission);
}

TEST_CASE("supervisor: within the start radius but still climbing - the mission waits until slow") {
  const bool has_velocity = GENERATE(true, false);
  INFO((has_velocity ? "navdata velocity" : "no navdata velocity"));
  Bench b;
  SupervisorInput in = healthy(DroneState::kLanded);
  in.mission_start = control::Target(0, 0, 1.5, 0);
  // Climbing through the start point: 0.1 m below it at 0.3 m/s (issue 19).
  in.has_velocity = has_velocity;
  in.velocity = {0.0, 0.0, 0.3};
  b.step(in);
  in.autostart = true;
  b.step(in);
  REQUIRE(b.out.state == SupervisorState::kTakingOff);
  in.drone = DroneState::kFlying;
  in.position = {0, 0, 1.4};
  int started = 0;
  for (int i = 0; i < 200; ++i) started += b.step(in).start_mission ? 1 : 0;  // 2 s
  if (!has_velocity) {
    // Without navdata's velocity the distance alone decides (as before).
    CHECK(started == 1);
    return;
  }
  CHECK(started == 0);
  CHECK(b.out.demand == ControlDemand::kHold);
  CHECK(b.out.on_mission);
  in.velocity = {0.08, 0.0, -0.05};  // settled: 0.094 m/s, under the 0.1 m/s default
  in.position = {0, 0, 1.48};
  b.step(in);
  CHECK(b.out.start_mission);
  CHECK(b.out.reason == TransitionReason::kMissionStarted);
  CHECK(b.out.demand == ControlDemand::kMission);
  const auto config = config::Config::from_string("supervisor: {mission_start_speed_m_s: 0.05}");
  CHECK(SupervisorSettings::from_config(config).mission_start_speed_m_s == 0.05);
}

TEST_CASE("supervisor: the wide start is reported as mission_started_wide") {
  SupervisorInput in;
  Bench b = approaching(false, {0, 0.4, 1.5}, in);
  TransitionReason started = TransitionReason::kNone;
  for (int i = 0; i < 4000 && started == TransitionReason::kNone; ++i) {
    b.step(in);
    if (b.out.start_mission) started = b.out.reason;
  }
  CHECK(started == TransitionReason::kMissionStartedWide);
  CHECK(std::string(to_string(started)) == "mission_started_wide");
}

TEST_CASE(
    "supervisor: farther off than the wide radius - an operator's flight holds - autostart lands") {
  const bool autostart = GENERATE(false, true);
  INFO((autostart ? "autostart" : "operator"));
  SupervisorInput in;
  Bench b = approaching(autostart, {0.8, 0, 1.5}, in);
  TransitionReason reason = TransitionReason::kNone;
  for (int i = 0; i < 4000 && reason == TransitionReason::kNone; ++i) {
    b.step(in);
    if (b.out.transition) reason = b.out.reason;
  }
  CHECK(reason == TransitionReason::kMissionStartTimeout);
  CHECK_FALSE(b.out.start_mission);
  CHECK_FALSE(b.out.on_mission);
  if (autostart) {
    CHECK(b.out.state == SupervisorState::kLanding);
    CHECK(b.out.flight_request == FlightRequest::kLand);
  } else {
    CHECK(b.out.state == SupervisorState::kFlying);
    CHECK(b.out.demand == ControlDemand::kHold);
    CHECK(b.out.hold_target(2) == 1.5);  // still at the start point, waiting for the operator
    b.run(in, 5s);
    CHECK(b.out.demand == ControlDemand::kHold);
  }
}

TEST_CASE("supervisor: the start time-out counts from each new approach") {
  SupervisorInput in;
  Bench b = approaching(false, {0.8, 0, 1.5}, in);
  const auto timeout = std::chrono::milliseconds(
      static_cast<int>(b.supervisor.settings().mission_start_timeout_s * 1000));
  b.run(in, timeout - 1s);
  in.request = SupervisorRequest::kMission;  // the operator asks again: a new approach
  b.step(in);
  in.request = SupervisorRequest::kNone;
  b.run(in, 2s);
  CHECK(b.out.on_mission);  // not timed out: 2 s into the new approach
  CHECK(b.out.demand == ControlDemand::kHold);
}

TEST_CASE("supervisor: the start time-out and wide radius come from config and are checked") {
  auto c = config::Config::from_string(
      "supervisor: {mission_start_timeout_ms: 5000, mission_start_wide_radius_m: 0.4}");
  const SupervisorSettings s = SupervisorSettings::from_config(c);
  CHECK(s.mission_start_timeout_s == Approx(5.0));
  CHECK(s.mission_start_wide_radius_m == 0.4);
  auto bad = config::Config::from_string(
      "supervisor: {mission_start_radius_m: 0.3, mission_start_wide_radius_m: 0.2}");
  CHECK_THROWS_WITH(SupervisorSettings::from_config(bad),
                    Catch::Contains("supervisor.mission_start_wide_radius_m"));
  auto zero = config::Config::from_string("supervisor: {mission_start_timeout_ms: 0}");
  CHECK_THROWS_WITH(SupervisorSettings::from_config(zero),
                    Catch::Contains("supervisor.mission_start_timeout_ms"));
}

TEST_CASE("supervisor: a mission asked for during the take-off flies once airborne") {
  Bench b;
  auto in = healthy(DroneState::kLanded);
  in.mission_start = control::Target(0, 0, 1.5, 0);
  b.step(in);
  in.request = SupervisorRequest::kTakeoff;
  b.step(in);
  REQUIRE(b.out.state == SupervisorState::kTakingOff);
  in.request = SupervisorRequest::kMission;
  b.step(in);
  CHECK_FALSE(b.out.request_refused);  // accepted: not dropped
  CHECK(b.out.on_mission);
  in.request = SupervisorRequest::kNone;
  in.drone = DroneState::kFlying;
  b.step(in);
  REQUIRE(b.out.state == SupervisorState::kFlying);
  CHECK(b.out.on_mission);
  b.step(in);
  CHECK(b.out.hold_target(2) == 1.5);  // on its way to the start point
  in.position = {0, 0, 1.5};
  b.step(in);
  CHECK(b.out.start_mission);
  CHECK(b.out.reason == TransitionReason::kMissionStarted);
}

TEST_CASE("supervisor: a hold asked for during the take-off cancels the mission") {
  Bench b;
  auto in = healthy(DroneState::kLanded);
  b.step(in);
  in.request = SupervisorRequest::kTakeoff;
  b.step(in);
  REQUIRE(b.out.state == SupervisorState::kTakingOff);
  in.request = SupervisorRequest::kMission;  // fly the mission once airborne
  b.step(in);
  REQUIRE(b.out.on_mission);
  in.request = SupervisorRequest::kHold;
  b.step(in);
  CHECK_FALSE(b.out.request_refused);
  CHECK_FALSE(b.out.on_mission);
  in.request = SupervisorRequest::kNone;
  in.drone = DroneState::kFlying;
  b.run(in, 1s);
  CHECK(b.out.state == SupervisorState::kFlying);
  CHECK(b.out.demand == ControlDemand::kHold);
  CHECK_FALSE(b.out.on_mission);
}

TEST_CASE(
    "supervisor: flight requests get a verdict in init and while a take-off turns into a landing") {
  Bench b;
  auto in = healthy(DroneState::kLanded);
  in.link_ready = false;  // init: no link yet, no navdata
  in.has_navdata = false;
  for (const auto r :
       {SupervisorRequest::kTakeoff, SupervisorRequest::kHold, SupervisorRequest::kMission}) {
    in.request = r;
    b.step(in);
    CHECK(b.out.state == SupervisorState::kInit);
    CHECK(b.out.request_refused);
    CHECK(b.out.refused_because == TransitionReason::kNavdataLost);
  }
  in.request = SupervisorRequest::kNone;
  in.link_ready = true;
  in.has_navdata = true;
  b.step(in);
  in.request = SupervisorRequest::kTakeoff;
  b.step(in);
  REQUIRE(b.out.state == SupervisorState::kTakingOff);
  in.request = SupervisorRequest::kMission;
  in.shutdown = true;  // SIGTERM on the same tick: landing, the mission is refused
  b.step(in);
  CHECK(b.out.state == SupervisorState::kLanding);
  CHECK(b.out.request_refused);
  CHECK(b.out.refused_because == TransitionReason::kShutdown);
}

TEST_CASE("supervisor: autostart flight that recovers from a fault lands") {
  Bench b;
  auto in = healthy(DroneState::kLanded);
  in.autostart = true;
  b.step(in);
  b.step(in);
  in.drone = DroneState::kFlying;
  b.run(in, 200ms);
  CHECK(b.out.demand == ControlDemand::kMission);
  auto stale = in;
  stale.pose_age_s = 0.3;
  b.run(stale, 300ms);
  CHECK(b.out.state == SupervisorState::kFailsafe);
  b.step(in);
  CHECK(b.out.state == SupervisorState::kLanding);
}

TEST_CASE("supervisor: resume_mission - a brief fault resumes the mission - a lasting one lands") {
  SupervisorSettings settings = test_settings();
  settings.resume_mission = true;
  for (const bool autostart : {true, false}) {
    INFO((autostart ? "autostart" : "operator"));
    Bench b;
    b.supervisor = Supervisor(settings);
    auto in = healthy(DroneState::kLanded);
    in.autostart = autostart;
    if (!autostart) in.request = SupervisorRequest::kMission;
    b.step(in);
    in.request = SupervisorRequest::kNone;
    if (!autostart) {
      in.request = SupervisorRequest::kTakeoff;
      b.step(in);
      in.request = SupervisorRequest::kNone;
    }
    b.step(in);
    in.drone = DroneState::kFlying;
    b.run(in, 100ms);
    if (!autostart) {
      in.request = SupervisorRequest::kMission;
      b.step(in);
      in.request = SupervisorRequest::kNone;
      b.run(in, 100ms);
    }
    REQUIRE(b.out.demand == ControlDemand::kMission);
    auto stale = in;
    stale.pose_age_s = 0.3;
    b.run(stale, 500ms);
    CHECK(b.out.state == SupervisorState::kFailsafe);
    CHECK(b.out.demand == ControlDemand::kHover);
    // Navdata says nothing about the drone yet (bootstrap): still hovering.
    auto unknown = in;
    unknown.drone = DroneState::kUnknown;
    b.run(unknown, 100ms);
    CHECK(b.out.state == SupervisorState::kFailsafe);
    b.step(in);
    CHECK(b.out.state == SupervisorState::kFlying);
    CHECK(b.out.reason == TransitionReason::kRecovered);
    CHECK(b.out.demand == ControlDemand::kMission);
    CHECK_FALSE(b.out.start_mission);  // the mission's clock is kept
    // A fault beyond its grace period lands, as without resume_mission.
    auto t = 0ms;
    while (b.out.state != SupervisorState::kLanding && t < 2s) {
      b.step(stale);
      t += kTick;
    }
    CHECK(b.out.state == SupervisorState::kLanding);
    CHECK(b.out.reason == TransitionReason::kMocapStale);
    CHECK(t >= 1s);
  }
}

TEST_CASE("supervisor: resume_mission - a hold is not turned into a mission") {
  SupervisorSettings settings = test_settings();
  settings.resume_mission = true;
  Bench b;
  b.supervisor = Supervisor(settings);
  fly(b);
  auto in = healthy(DroneState::kFlying);
  REQUIRE(b.out.demand == ControlDemand::kHold);
  auto stale = in;
  stale.pose_age_s = 0.3;
  b.run(stale, 300ms);
  REQUIRE(b.out.state == SupervisorState::kFailsafe);
  b.step(in);
  CHECK(b.out.state == SupervisorState::kFlying);
  CHECK(b.out.demand == ControlDemand::kHold);
}

TEST_CASE("supervisor: a mission is refused unless mocap and navdata are healthy") {
  Bench b;
  fly(b);
  auto in = healthy(DroneState::kFlying);
  in.navdata_age_s = 0.9;
  in.request = SupervisorRequest::kMission;
  b.step(in);
  CHECK(b.out.demand == ControlDemand::kHover);
  CHECK(b.out.request_refused);
  b.run(healthy(DroneState::kFlying), 100ms);
  CHECK(b.out.state == SupervisorState::kFlying);
  CHECK(b.out.demand == ControlDemand::kHold);  // not the mission
}

TEST_CASE("supervisor: shutdown in flight lands - then may exit - on the ground at once") {
  Bench b;
  fly(b);
  auto in = healthy(DroneState::kFlying);
  in.shutdown = true;
  b.step(in);
  CHECK(b.out.state == SupervisorState::kLanding);
  CHECK(b.out.reason == TransitionReason::kShutdown);
  CHECK_FALSE(b.out.may_exit);
  in.drone = DroneState::kLanding;
  b.run(in, 1s);
  CHECK_FALSE(b.out.may_exit);
  in.drone = DroneState::kLanded;
  b.step(in);
  CHECK(b.out.may_exit);

  Bench c;
  c.step(healthy(DroneState::kLanded));
  auto ground = healthy(DroneState::kLanded);
  ground.shutdown = true;
  ground.autostart = true;
  c.step(ground);
  CHECK(c.out.may_exit);
  CHECK(c.out.flight_request == FlightRequest::kNone);
}

TEST_CASE("supervisor: emergency from any state - reset clears it and returns to landed") {
  Bench b;
  fly(b);
  auto in = healthy(DroneState::kFlying);
  in.request = SupervisorRequest::kEmergency;
  b.step(in);
  CHECK(b.out.state == SupervisorState::kEmergency);
  CHECK(b.out.flight_request == FlightRequest::kEmergency);
  b.run(healthy(DroneState::kEmergency), 200ms);
  auto reset = healthy(DroneState::kEmergency);
  reset.request = SupervisorRequest::kReset;
  b.step(reset);
  CHECK(b.out.flight_request == FlightRequest::kClearEmergency);
  CHECK(b.out.state == SupervisorState::kEmergency);
  b.step(healthy(DroneState::kLanded));
  CHECK(b.out.state == SupervisorState::kLanded);
  CHECK(b.out.reason == TransitionReason::kOperatorReset);
}

// ---- Replies that mean what they say (issues 24 and 25) ----------------------

TEST_CASE("supervisor: a mission on the ground is refused - never a take-off") {
  Bench b;
  b.step(healthy(DroneState::kLanded));
  for (const auto r : {SupervisorRequest::kMission, SupervisorRequest::kHold}) {
    auto in = healthy(DroneState::kLanded);
    in.request = r;
    b.step(in);
    CHECK(b.out.state == SupervisorState::kLanded);
    CHECK(b.out.flight_request == FlightRequest::kNone);
    CHECK(b.out.request_refused);
    CHECK(b.out.refused_because == TransitionReason::kNotFlying);
  }
}

TEST_CASE("supervisor: reset outside emergency is refused as not_in_emergency") {
  for (const Start start : {Start::kLanded, Start::kFlyingHold, Start::kLanding}) {
    INFO(name(start));
    Bench b;
    reach(b, start);
    const DroneState drone = start == Start::kLanded    ? DroneState::kLanded
                             : start == Start::kLanding ? DroneState::kLanding
                                                        : DroneState::kFlying;
    auto in = healthy(drone);
    in.request = SupervisorRequest::kReset;
    b.step(in);
    CHECK(b.out.request_refused);
    CHECK(b.out.refused_because == TransitionReason::kNotInEmergency);
    CHECK(b.out.flight_request == FlightRequest::kNone);
  }
}

TEST_CASE("supervisor: land on the ground is in effect - not accepted - and sends nothing") {
  Bench b;
  b.step(healthy(DroneState::kLanded));
  auto in = healthy(DroneState::kLanded);
  in.request = SupervisorRequest::kLand;
  b.step(in);
  CHECK_FALSE(b.out.request_refused);
  CHECK(b.out.request_in_effect);
  CHECK(b.out.request_note == TransitionReason::kDroneLanded);
  CHECK(b.out.flight_request == FlightRequest::kNone);
}

TEST_CASE("supervisor: land before the link is up is pending - and lands a drone found airborne") {
  Bench b;
  auto in = healthy(DroneState::kFlying);
  in.link_ready = false;
  in.has_navdata = false;
  in.request = SupervisorRequest::kLand;
  b.step(in);
  CHECK(b.out.state == SupervisorState::kInit);
  CHECK(b.out.request_pending);
  CHECK(b.out.request_note == TransitionReason::kNavdataLost);
  CHECK(b.out.flight_request == FlightRequest::kLand);  // the session keeps it
  b.step(healthy(DroneState::kFlying));
  CHECK(b.out.state == SupervisorState::kLanding);
  CHECK(b.out.reason == TransitionReason::kOperatorLand);
}

TEST_CASE("supervisor: take-off refused with the link's real cause") {
  Bench b;
  b.step(healthy(DroneState::kLanded));
  REQUIRE(b.out.state == SupervisorState::kLanded);
  auto in = healthy(DroneState::kLanded);
  in.request = SupervisorRequest::kTakeoff;
  in.link_ready = false;
  in.config_failed = true;  // navdata arrives: it is not navdata_lost
  b.step(in);
  CHECK(b.out.request_refused);
  CHECK(b.out.refused_because == TransitionReason::kConfigNotAcknowledged);
  CHECK(b.out.flight_request == FlightRequest::kNone);
  in.config_failed = false;  // reconnecting
  b.step(in);
  CHECK(b.out.refused_because == TransitionReason::kLinkRecovering);
  CHECK(b.out.flight_request == FlightRequest::kNone);
  // In init the same causes are named.
  Bench c;
  in.request = SupervisorRequest::kTakeoff;
  in.config_failed = true;
  c.step(in);
  CHECK(c.out.state == SupervisorState::kInit);
  CHECK(c.out.refused_because == TransitionReason::kConfigNotAcknowledged);
}

TEST_CASE("supervisor: airborne on a link that cannot carry motion - failsafe link_recovering") {
  Bench b;
  reach(b, Start::kFlyingHold);
  auto in = healthy(DroneState::kFlying);
  in.link_ready = false;  // navdata on time, the session reconfiguring
  b.step(in);
  CHECK(b.out.state == SupervisorState::kFailsafe);
  CHECK(b.out.fault == TransitionReason::kLinkRecovering);
  CHECK(b.out.demand == ControlDemand::kHover);
  in.request = SupervisorRequest::kHold;
  b.step(in);
  CHECK(b.out.request_refused);
  CHECK(b.out.refused_because == TransitionReason::kLinkRecovering);
  in.request = SupervisorRequest::kNone;
  b.step(healthy(DroneState::kFlying));  // control is back
  CHECK(b.out.state == SupervisorState::kFlying);
  CHECK(b.out.reason == TransitionReason::kRecovered);
  // Not back within navdata_grace_s: it lands.
  b.step(in);
  REQUIRE(b.out.state == SupervisorState::kFailsafe);
  TransitionReason landed_because = TransitionReason::kNone;
  for (int i = 0; i < 300 && b.out.state != SupervisorState::kLanding; ++i) {
    b.step(in);
    landed_because = b.out.reason;
  }
  CHECK(b.out.state == SupervisorState::kLanding);
  CHECK(landed_because == TransitionReason::kLinkRecovering);
}

TEST_CASE("supervisor: autostart that may not take off says why") {
  Bench b;
  auto in = healthy(DroneState::kLanded);
  in.autostart = true;
  in.battery_pct = 10;
  b.step(in);
  b.step(in);
  CHECK(b.out.state == SupervisorState::kLanded);
  CHECK(b.out.autostart_waiting == TransitionReason::kBatteryLow);
  CHECK_FALSE(b.out.request_refused);  // nobody asked: nothing to refuse
  in.battery_pct = 80;
  in.pose_age_s = 1.0;
  b.step(in);
  CHECK(b.out.autostart_waiting == TransitionReason::kMocapStale);
  in.pose_age_s = 0.005;
  b.step(in);
  CHECK(b.out.autostart_waiting == TransitionReason::kNone);
  CHECK(b.out.state == SupervisorState::kTakingOff);
}

// --- the mocap-frame checks' hooks and the predicted geofence (issue 20) ---------

namespace {

// A supervisor with its own settings, from landed.
struct SettingsBench {
  SupervisorSettings settings;
  Supervisor supervisor{settings};
  TimePoint now = TimePoint{} + 100s;
  SupervisorOutput out;
  explicit SettingsBench(const SupervisorSettings& s = {}) : settings(s), supervisor(s) {}
  SupervisorOutput& step(SupervisorInput in) {
    now += 10ms;
    in.now = now;
    supervisor.update(in, out);
    return out;
  }
  void take_off() {
    step(healthy(DroneState::kLanded));
    auto in = healthy(DroneState::kLanded);
    in.request = SupervisorRequest::kTakeoff;
    step(in);
    REQUIRE(out.state == SupervisorState::kTakingOff);
  }
};

}  // namespace

TEST_CASE("supervisor frame: a ground finding refuses the take-off - a right frame takes off") {
  SettingsBench b;
  b.step(healthy(DroneState::kLanded));
  auto in = healthy(DroneState::kLanded);
  in.frame_ground_ok = false;
  in.request = SupervisorRequest::kTakeoff;
  b.step(in);
  CHECK(b.out.request_refused);
  CHECK(b.out.refused_because == TransitionReason::kFrameGround);
  CHECK(b.out.flight_request == ardrone::FlightRequest::kNone);
  CHECK(b.out.state == SupervisorState::kLanded);
  // Autostart waits on it too, then flies once the frame agrees.
  in.request = SupervisorRequest::kNone;
  in.autostart = true;
  b.step(in);
  CHECK(b.out.flight_request == ardrone::FlightRequest::kNone);
  in.frame_ground_ok = true;
  b.step(in);
  CHECK(b.out.flight_request == ardrone::FlightRequest::kTakeoff);
}

TEST_CASE("supervisor frame: the probe holds the take-off until it passes") {
  SettingsBench b;
  b.take_off();
  auto in = healthy(DroneState::kFlying);
  in.frame_probe_done = false;
  for (int i = 0; i < 300; ++i) {
    b.step(in);
    REQUIRE(b.out.state == SupervisorState::kTakingOff);
    REQUIRE(b.out.demand == ControlDemand::kHover);  // never the controller
  }
  in.frame_probe_done = true;
  b.step(in);
  CHECK(b.out.state == SupervisorState::kFlying);
  CHECK(b.out.reason == TransitionReason::kDroneAirborne);
}

TEST_CASE("supervisor frame: a failed probe lands at once") {
  SettingsBench b;
  b.take_off();
  auto in = healthy(DroneState::kFlying);
  in.frame_probe_done = false;
  b.step(in);
  in.frame_probe_failed = true;
  b.step(in);
  CHECK(b.out.state == SupervisorState::kLanding);
  CHECK(b.out.reason == TransitionReason::kFrameProbe);
  CHECK(b.out.flight_request == ardrone::FlightRequest::kLand);
}

TEST_CASE("supervisor frame: a mismatch in flight hovers - then lands after its grace") {
  SupervisorSettings s;
  s.frame_mismatch_grace_s = 1.0;
  SettingsBench b(s);
  b.take_off();
  b.step(healthy(DroneState::kFlying));
  REQUIRE(b.out.state == SupervisorState::kFlying);
  auto in = healthy(DroneState::kFlying);
  in.frame_mismatch = true;
  b.step(in);
  CHECK(b.out.state == SupervisorState::kFailsafe);
  CHECK(b.out.reason == TransitionReason::kFrameMismatch);
  CHECK(b.out.demand == ControlDemand::kHover);
  for (int i = 0; i < 98; ++i) {
    b.step(in);
    REQUIRE(b.out.state == SupervisorState::kFailsafe);
  }
  for (int i = 0; i < 3 && b.out.state == SupervisorState::kFailsafe; ++i) b.step(in);
  CHECK(b.out.state == SupervisorState::kLanding);
  CHECK(b.out.reason == TransitionReason::kFrameMismatch);
}

TEST_CASE("supervisor frame: the geofence acts on the predicted position") {
  SupervisorSettings s;
  s.geofence.max = {3, 3, 3};
  s.geofence.braking_time_s = 0.5;
  SettingsBench b(s);
  b.take_off();
  b.step(healthy(DroneState::kFlying));
  auto in = healthy(DroneState::kFlying);
  in.position = {2.0, 0, 1};
  in.has_mocap_velocity = true;
  in.mocap_velocity = {-3.0, 0, 0};  // heading in: fine
  b.step(in);
  CHECK(b.out.state == SupervisorState::kFlying);
  in.mocap_velocity = {1.9, 0, 0};  // stops at 2.95 m
  b.step(in);
  CHECK(b.out.state == SupervisorState::kFlying);
  in.has_mocap_velocity = false;  // unknown: the position alone
  in.mocap_velocity = {3.0, 0, 0};
  b.step(in);
  CHECK(b.out.state == SupervisorState::kFlying);
  in.has_mocap_velocity = true;  // 2 + 3 x 0.5 = 3.5 m: beyond the fence while still inside it
  b.step(in);
  CHECK(b.out.state == SupervisorState::kFailsafe);
  CHECK(b.out.reason == TransitionReason::kGeofence);
}
