// The one tick schedule (daemon/flight_core.hpp, ardrone/session/session_driver.hpp):
// the answers quadtrackd, the replay and the virtual flight carry out, each
// against figures worked out here by hand rather than against another copy
// of the schedule. The whole schedule against the fake drone is pinned by
// test/replay (test_flight_log_golden.cpp, and --diff zero).
#include <catch2/catch.hpp>
#include <chrono>
#include <memory>

#include "flight_loop_world.hpp"
#include "quadtrack/ardrone/session/session_driver.hpp"
#include "quadtrack/daemon/flight_core.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using namespace std::chrono_literals;
using quadtrack::test::flight_world::make_controller;
using quadtrack::test::flight_world::test_config;

namespace {

const TimePoint kT0 = TimePoint{} + 1000s;

ardrone::SessionSettings session_settings() {
  return ardrone::SessionSettings::from_config(test_config());
}

std::unique_ptr<FlightCore> make_core() {
  std::vector<FlightMission> missions;
  missions.push_back({"square", make_controller(test_config()), 0u});
  FlightLoopSettings s;  // 10 ms period, deadline after 1.5 periods
  auto loop = std::make_unique<FlightLoop>(s, SupervisorSettings{}, std::move(missions), kT0);
  return std::make_unique<FlightCore>(std::move(loop), session_settings());
}

mocap::TrackedPose pose_at(TimePoint t) {
  mocap::TrackedPose p;
  p.position = {0.0, 0.0, 0.0};
  p.receive_time = t;
  return p;
}

}  // namespace

TEST_CASE("session driver: latched requests reach the core emergency first - land after take-off") {
  ardrone::SessionOutput out;
  {
    ardrone::SessionDriver d(session_settings());
    d.start(kT0, out);
    d.request(ardrone::FlightRequest::kLand);
    d.request(ardrone::FlightRequest::kTakeoff);  // in the same tick: land wins
    d.tick(kT0 + 30ms, ardrone::SessionTickCause::kKeepalive, out);
    CHECK(d.status().request == ardrone::FlightRequest::kLand);
    CHECK(d.status().counters.requests_superseded == 0);
  }
  {
    ardrone::SessionDriver d(session_settings());
    d.start(kT0, out);
    d.request(ardrone::FlightRequest::kLand);
    d.request(ardrone::FlightRequest::kEmergency);
    d.tick(kT0 + 30ms, ardrone::SessionTickCause::kKeepalive, out);
    // The emergency went first, so the land of the same tick was dropped behind it.
    CHECK(d.status().request == ardrone::FlightRequest::kEmergency);
    CHECK(d.status().counters.requests_superseded == 1);
  }
  {
    ardrone::SessionDriver d(session_settings());
    CHECK(d.request(ardrone::FlightRequest::kNone) == 0);  // latches nothing
    CHECK(d.request(ardrone::FlightRequest::kTakeoff) == 1);
    CHECK(d.request(ardrone::FlightRequest::kLand) == 2);
  }
}

TEST_CASE("session driver: the keep-alive is a period after its due time - never in the past") {
  const Duration p = 30ms;
  using ardrone::SessionTickCause;
  CHECK(ardrone::next_keepalive(SessionTickCause::kKeepalive, kT0, kT0 + 2ms, p) == kT0 + 30ms);
  // A stalled thread ran it 70 ms late: the next one now, not a burst of three.
  CHECK(ardrone::next_keepalive(SessionTickCause::kKeepalive, kT0, kT0 + 70ms, p) == kT0 + 70ms);
  // A tick run at once (start, an immediate send): a period from then.
  CHECK(ardrone::next_keepalive(SessionTickCause::kAtOnce, kT0, kT0 + 7ms, p) == kT0 + 37ms);

  ardrone::SessionDriver d(session_settings());
  ardrone::SessionOutput out;
  d.start(kT0, out);
  CHECK(d.keepalive_due() == kT0 + 30ms);
  d.tick(kT0 + 31ms, SessionTickCause::kKeepalive, out);
  CHECK(d.keepalive_due() == kT0 + 60ms);
}

TEST_CASE("flight core: deadlines count from the session's first datagram - then from each tick") {
  auto core = make_core();
  ardrone::SessionOutput out;
  core->start(kT0, out);
  CHECK(out.send_trigger);  // connecting: the navdata trigger first
  CHECK(!core->deadline_armed());
  core->begin_deadlines(kT0 + 1ms);
  core->begin_deadlines(kT0 + 5ms);  // armed already: no change
  REQUIRE(core->deadline_armed());
  CHECK(core->deadline() == kT0 + 16ms);  // 1.5 periods of 10 ms
  // Strictly before: at its own time a datagram goes first.
  CHECK(!core->deadline_before(kT0 + 16ms));
  CHECK(core->deadline_before(kT0 + 16ms + 1ns));

  FlightTickInput deadline_tick;
  deadline_tick.cause = TickCause::kDeadline;
  const FlightLoopOutput& a = core->tick(deadline_tick);
  CHECK(a.now == kT0 + 16ms);  // the deadline's time, not the handler's
  CHECK(!core->input().has_pose);
  // On the ground with no pose yet: the slow idle deadline, from the tick.
  CHECK(core->idle_wait());
  CHECK(core->deadline() == kT0 + 16ms + kIdleDeadline);

  // A pose ticks at its receive time and brings the 10 ms schedule back.
  const mocap::TrackedPose p = pose_at(kT0 + 40ms);
  FlightTickInput pose_tick;
  pose_tick.pose = &p;
  pose_tick.started = kT0 + 41ms;  // the timing figures only
  const FlightLoopOutput& b = core->tick(pose_tick);
  CHECK(b.now == kT0 + 40ms);
  CHECK(core->input().has_pose);
  CHECK(!core->idle_wait());
  CHECK(core->deadline() == kT0 + 55ms);
  // A pose handed over late (read after a later one): the tick runs at the
  // later time, and so does the deadline it arms - never one in the past.
  const mocap::TrackedPose late = pose_at(kT0 + 35ms);
  pose_tick.pose = &late;
  CHECK(core->tick(pose_tick).now == kT0 + 40ms);
  CHECK(core->loop().counters().late_ticks == 1);
  CHECK(core->deadline() == kT0 + 55ms);
  // Not flying: the command waits for the keep-alive, which is due as the start armed it.
  CHECK(!core->hand_over(kT0 + 41ms));
  CHECK(core->keepalive_due() == kT0 + 30ms);
}

TEST_CASE("flight core: an extra tracker's pose goes with the next tick only") {
  auto core = make_core();
  ardrone::SessionOutput out;
  core->start(kT0, out);
  core->begin_deadlines(kT0);
  core->on_extra_pose(0, pose_at(kT0));                      // not an extra tracker
  core->on_extra_pose(kMaxExtraTrackers + 1, pose_at(kT0));  // beyond them
  core->on_extra_pose(2, pose_at(kT0 + 1ms));
  bool seen = false;
  for (std::size_t i = 0; i < kMaxExtraTrackers; ++i) seen = seen || core->input().has_extra[i];
  CHECK(seen);
  CHECK(core->input().has_extra[1]);
  CHECK(!core->input().has_extra[0]);
  FlightTickInput tick;
  tick.cause = TickCause::kDeadline;
  core->tick(tick);
  // Taken by that tick (the flight loop saw it), then cleared for the next.
  CHECK(!core->input().has_extra[1]);
}
