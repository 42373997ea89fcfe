// The flight loop closed on a virtual clock (flight_loop_world.hpp): the real
// SessionCore against the real FakeDrone, every 10 ms. Nothing here reads a
// clock, so the flights are exact and fast.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "flight_loop_world.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/control/mission.hpp"
#include "quadtrack/daemon/flight_loop.hpp"
#include "quadtrack/sim/flight/flight.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using namespace std::chrono_literals;
using quadtrack::test::flight_world::make_controller;
using quadtrack::test::flight_world::test_config;
using quadtrack::test::flight_world::World;

TEST_CASE("flight loop: autostart takes off - flies the square - lands") {
  World w(true);
  double sum_d2 = 0;
  int mission_ticks = 0, moving_commands = 0;
  bool started = false;
  w.observe = [&](const FlightLoopOutput& o) {
    if (o.supervisor.start_mission) started = true;
    if (o.supervisor.demand == ControlDemand::kMission) {
      sum_d2 += o.control.d_m * o.control.d_m;
      ++mission_ticks;
    }
    if (!o.command.hover) ++moving_commands;
    // Never a motion command unless the supervisor lets the controller fly, or
    // the take-off's frame probe makes one of its small open-loop moves.
    if (!o.command.hover && o.supervisor.state == SupervisorState::kTakingOff) {
      REQUIRE(o.frame.probe_command);
      REQUIRE(o.command.u.cwiseAbs().maxCoeff() <=
              w.loop->frame_check().settings().probe_command);
    } else if (!o.command.hover) {
      REQUIRE((o.supervisor.demand == ControlDemand::kHold ||
               o.supervisor.demand == ControlDemand::kMission));
    }
  };
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kTakingOff; }, 10s));
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFlying; }, 10s));
  REQUIRE(w.run_until([&] { return started; }, 15s));
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanding; }, 20s));
  CHECK(w.out.supervisor.reason == TransitionReason::kMissionComplete);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanded; }, 10s));
  CHECK(w.z() < 0.05);
  // The square of side 0.5 m at 0.25 m/s takes 8 s: 800 ticks at 100 Hz.
  CHECK(mission_ticks >= 790);
  CHECK(moving_commands > mission_ticks);
  const double rms_d = std::sqrt(sum_d2 / mission_ticks);
  // The same mission flown in-process (quadtrack-sim run: controller and plant,
  // no link), from the start point: the loop, the session and the fake drone
  // must not make the tracking worse. Both fly the same plant model; what
  // differs is the link (30 ms PCMD stream, 15 Hz navdata) and the hold before
  // the start, so 10 % (+ 1 cm) is the allowance.
  auto cfg = test_config();
  cfg.set("mission.duration_s", "8");
  cfg.set("sim.flight.initial_state", "[0, 0, 1.3, 0, 0, 0]");
  auto reference = sim::FlightSimulator::from_config(cfg).run();
  INFO("RMS d over the mission: " << rms_d << " m; in-process " << reference.summary.rms_d_m);
  CHECK(rms_d <= 1.1 * reference.summary.rms_d_m + 0.01);
  CHECK(w.loop->counters().deadline_misses == 0);
}

TEST_CASE("flight loop: switching missions in flight - no failsafe and no hover tick") {
  World w(false, SupervisorSettings{}, test_config(), "square", "second");
  int failsafes = 0, hover_ticks = 0;
  bool flying = false;
  w.observe = [&](const FlightLoopOutput& o) {
    if (o.supervisor.state == SupervisorState::kFailsafe) ++failsafes;
    if (flying && o.command.hover) ++hover_ticks;
  };
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanded; }, 10s));
  w.step(SupervisorRequest::kTakeoff);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFlying; }, 10s));
  w.run_until([] { return false; }, 2s);  // holding
  flying = true;
  w.step(SupervisorRequest::kMission, false, 1);
  CHECK(std::string(w.out.mission) == "second");
  w.run_until([] { return false; }, 2s);
  CHECK(std::string(w.out.mission) == "second");
  CHECK(w.state() == SupervisorState::kFlying);
  CHECK(failsafes == 0);
  CHECK(hover_ticks == 0);
}

TEST_CASE("flight loop: mocap lost in flight hovers - then lands after the grace period") {
  SupervisorSettings sup;
  sup.mocap_grace_s = 1.0;
  World w(false, sup);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanded; }, 10s));
  w.step(SupervisorRequest::kTakeoff);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFlying; }, 10s));
  w.run_until([] { return false; }, 500ms);
  CHECK_FALSE(w.out.command.hover);  // holding under the controller
  w.mocap_on = false;
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFailsafe; }, 1s));
  CHECK(w.out.supervisor.fault == TransitionReason::kMocapStale);
  CHECK(w.out.command.hover);
  CHECK(w.loop->counters().deadline_ticks > 0);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanding; }, 2s));
  CHECK(w.out.supervisor.reason == TransitionReason::kMocapStale);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanded; }, 10s));
  CHECK(w.z() < 0.05);
}

TEST_CASE("flight loop: corrupted poses are refused - neither fresh nor a position") {
  World w(false);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanded; }, 10s));
  w.step(SupervisorRequest::kTakeoff);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFlying; }, 10s));
  int failsafes = 0, corrupted = 0;
  w.observe = [&](const FlightLoopOutput& o) {
    if (o.supervisor.state != SupervisorState::kFlying) ++failsafes;
  };
  // One pose in ten 5 m off: outside the geofence (3 m), had it been believed.
  w.tamper = [&](mocap::TrackedPose& p) {
    if (w.sequence % 10 == 0) {
      p.position[0] += 5.0;
      ++corrupted;
    }
  };
  w.run_until([] { return false; }, 3s);
  CHECK(failsafes == 0);
  CHECK(w.state() == SupervisorState::kFlying);
  CHECK(corrupted >= 29);
  CHECK(w.loop->counters().poses_refused == static_cast<std::uint64_t>(corrupted));
  CHECK(w.loop->counters().pose_relocations == 0);
  // Every pose corrupted: the refused ones do not keep the mocap fresh.
  w.tamper = [&](mocap::TrackedPose& p) { p.position[1] += 2.0 + 0.5 * (w.sequence % 2); };
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFailsafe; }, 1s));
  CHECK(w.out.supervisor.fault == TransitionReason::kMocapStale);
  CHECK(w.out.pose_age_s > 0.1);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanding; }, 3s));
  CHECK(w.out.supervisor.reason == TransitionReason::kMocapStale);
}

TEST_CASE(
    "flight loop: the body re-identified elsewhere in flight - hover - land - then re-located") {
  World w(false);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanded; }, 10s));
  w.step(SupervisorRequest::kTakeoff);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFlying; }, 10s));
  w.run_until([] { return false; }, 500ms);
  // From now on the mocap reports it 1.5 m to the side, consistently.
  w.tamper = [](mocap::TrackedPose& p) { p.position[1] += 1.5; };
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFailsafe; }, 1s));
  CHECK(w.out.supervisor.fault == TransitionReason::kMocapStale);
  CHECK(w.loop->counters().pose_relocations == 0);
  // The failsafe lands before the gate takes the new place (relocate_s 2 s).
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanding; }, 3s));
  CHECK(w.out.supervisor.reason == TransitionReason::kMocapStale);
  CHECK(w.loop->counters().pose_relocations == 0);
  // Not stuck for ever: the consistent poses are taken in the end.
  REQUIRE(w.run_until([&] { return w.loop->counters().pose_relocations == 1; }, 3s));
  w.step();
  CHECK(w.out.pose_age_s < 0.02);
}

TEST_CASE("flight loop: navdata lost in flight hovers - then lands") {
  SupervisorSettings sup;
  sup.navdata_grace_s = 1.0;
  World w(false, sup);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanded; }, 10s));
  w.step(SupervisorRequest::kTakeoff);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFlying; }, 10s));
  w.run_until([] { return false; }, 300ms);
  w.navdata_on = false;
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFailsafe; }, 2s));
  CHECK(w.out.supervisor.fault == TransitionReason::kNavdataLost);
  CHECK(w.out.command.hover);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanding; }, 3s));
  w.navdata_on = true;  // the landing is confirmed by navdata
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanded; }, 15s));
  CHECK(w.z() < 0.05);
}

TEST_CASE("flight loop: shutdown in flight lands and then may exit") {
  World w(false);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanded; }, 10s));
  w.step(SupervisorRequest::kTakeoff);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFlying; }, 10s));
  w.step(SupervisorRequest::kNone, true);
  CHECK(w.state() == SupervisorState::kLanding);
  CHECK_FALSE(w.out.supervisor.may_exit);
  for (int i = 0; i < 1000 && !w.out.supervisor.may_exit; ++i)
    w.step(SupervisorRequest::kNone, true);
  CHECK(w.out.supervisor.may_exit);
  CHECK(w.z() < 0.05);
}

TEST_CASE("flight loop: jitter and deadline misses from the tick times") {
  World w(false);
  ardrone::SessionStatus status;
  FlightLoopInput in;
  in.session = &status;
  FlightLoopOutput out;
  TimePoint t = TimePoint{} + 2000s;
  in.now = t;
  w.loop->update(in, out);
  CHECK(out.interval_s == 0);
  in.now = t + 12ms;
  w.loop->update(in, out);
  CHECK(out.interval_s == Approx(0.012));
  CHECK(out.jitter_s == Approx(0.002));
  CHECK_FALSE(out.deadline_miss);
  in.now = t + 12ms + 20ms;  // exactly 2 periods: not a miss
  w.loop->update(in, out);
  CHECK_FALSE(out.deadline_miss);
  in.now = t + 12ms + 20ms + 21ms;
  w.loop->update(in, out);
  CHECK(out.deadline_miss);
  CHECK(w.loop->counters().deadline_misses == 1);
  // After the daemon's slow idle deadline (on the ground without mocap) a
  // long interval is expected, not a miss.
  in.now += 100ms;
  in.after_idle_wait = true;
  w.loop->update(in, out);
  CHECK(out.interval_s == Approx(0.1));
  CHECK_FALSE(out.deadline_miss);
  CHECK(w.loop->counters().deadline_misses == 1);
  // Unknown, not a number that reads like an age (issue 24).
  CHECK(std::isnan(out.pose_age_s));
  CHECK(std::isnan(out.navdata_age_s));
  CHECK(std::isnan(out.battery_pct));
}

TEST_CASE("flight loop: timing figures from when ticks started - control from their time") {
  World w(false);
  ardrone::SessionStatus status;
  FlightLoopInput in;
  in.session = &status;
  FlightLoopOutput out;
  const TimePoint t = TimePoint{} + 2000s;
  in.now = t;
  in.started = t + 1ms;
  w.loop->update(in, out);
  in.now = t + 10ms;            // a pose's receive time, say
  in.started = t + 1ms + 25ms;  // the handler ran late: a miss by the clock, not by `now`
  w.loop->update(in, out);
  CHECK(out.interval_s == Approx(0.025));
  CHECK(out.jitter_s == Approx(0.015));
  CHECK(out.deadline_miss);
  CHECK(out.control.t == Approx(seconds_since(w.loop->origin(), t + 10ms)));
}

TEST_CASE("flight loop: a tick handed over with an earlier time runs at the previous tick's time") {
  // After a stall the daemon can run an expired deadline tick (at its
  // deadline) before a pose that arrived earlier on the other socket. The
  // controllers, the supervisor and the flight log must not see time go back.
  World w(true);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFlying; }, 10s));
  const double t_before = w.out.control.t;
  const TimePoint deadline = w.now + 15ms;
  FlightLoopInput in;
  in.session = &w.session.status();
  in.cause = TickCause::kDeadline;
  in.now = deadline;
  w.loop->update(in, w.out);
  CHECK(w.out.now == deadline);
  CHECK(w.out.control.t > t_before);
  const double t_deadline = w.out.control.t;
  // The pose received 5 ms before that deadline, handed over after it.
  const auto& x = w.drone.vehicle().truth().state;
  in.cause = TickCause::kPose;
  in.now = deadline - 5ms;
  in.has_pose = true;
  in.pose.position = {x(model::kX), x(model::kY), x(model::kZ)};
  in.pose.yaw = x(model::kPsi);
  in.pose.receive_time = in.now;
  in.pose.sequence = ++w.sequence;
  w.loop->update(in, w.out);
  CHECK(w.out.now == deadline);
  CHECK(w.out.control.t == t_deadline);
  CHECK(w.loop->counters().late_ticks == 1);
  CHECK(w.state() == SupervisorState::kFlying);
  CHECK(w.out.result == SupervisorResult::kSteady);
  for (int k = 0; k < 4; ++k) CHECK(std::isfinite(w.out.command.u(k)));
  // In order again: nothing more is late.
  w.now = deadline;
  w.step();
  CHECK(w.out.now == w.now);
  CHECK(w.out.control.t > t_deadline);
  CHECK(w.loop->counters().late_ticks == 1);
}

TEST_CASE("flight loop: the controllers' clock starts at the first pose - nothing earlier counts") {
  // Two loops fed the same poses and navdata from the first pose on; before
  // it, one has another origin and more (deadline) ticks at other times. From
  // the first pose on they must compute bit for bit the same - what lets a
  // replay of a capture reproduce the daemon's commands.
  World a(true), b(true);
  {
    std::vector<FlightMission> missions;
    missions.push_back({"square", make_controller(a.cfg)});
    FlightLoopSettings s;
    s.autostart = true;
    a.loop = std::make_unique<FlightLoop>(s, SupervisorSettings{}, std::move(missions),
                                          a.now - 123456789ns);
  }
  a.mocap_on = b.mocap_on = false;
  for (int i = 0; i < 150; ++i) {
    a.step();
    b.step();
    FlightLoopInput extra;  // a deadline tick between two of b's
    extra.now = a.now + 3ms;
    extra.cause = TickCause::kDeadline;
    extra.session = &a.session.status();
    FlightLoopOutput ignored;
    a.loop->update(extra, ignored);
  }
  REQUIRE(a.state() == SupervisorState::kLanded);
  REQUIRE(b.state() == SupervisorState::kLanded);
  a.mocap_on = b.mocap_on = true;
  int compared = 0, moving = 0;
  for (int i = 0; i < 600; ++i) {
    a.step();
    b.step();
    INFO("tick " << i);
    REQUIRE(a.out.control.t == b.out.control.t);
    REQUIRE(a.out.command.hover == b.out.command.hover);
    for (int k = 0; k < 4; ++k) REQUIRE(a.out.command.u(k) == b.out.command.u(k));
    for (int k = 0; k < 6; ++k) REQUIRE(a.out.control.x(k) == b.out.control.x(k));
    ++compared;
    if (!a.out.command.hover) ++moving;
  }
  CHECK(compared == 600);
  CHECK(moving > 100);  // it flew under the controller, not only hovered
  CHECK(a.state() == SupervisorState::kFlying);
}

TEST_CASE("flight loop: follow - starts where the drone is - follows - target lost - lands") {
  auto c = test_config();
  c.set("mission.type", "follow");
  c.set("mission.follow.offset_m", "[0, 0, 1.0]");
  c.set("mission.follow.lost_grace_s", "1.5");
  World w(true, SupervisorSettings{}, c, "follow");
  // The target drives along +x at 0.2 m/s for 12 s, then its poses stop.
  bool target_on = true;
  w.target = [&](double t) -> std::optional<control::Target> {
    if (!target_on) return std::nullopt;
    return control::Target(-1.0 + 0.2 * std::min(t, 1e9), 0.5, 0.0, 0.0);
  };
  std::vector<control::FollowEvent> events;
  std::vector<control::Target> references, estimates;
  w.observe = [&](const FlightLoopOutput& o) {
    REQUIRE(o.follow);
    for (int i = 0; i < o.follow_status.event_count; ++i)
      events.push_back(o.follow_status.events[static_cast<std::size_t>(i)]);
    if (o.control.mode == control::ControlMode::kMission) {
      references.push_back(o.control.reference.w);
      estimates.push_back(o.control.x.head<4>());
    }
  };
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFlying; }, 20s));
  // Airborne at the take-off height: the mission starts at once, where the drone is.
  REQUIRE(w.run_until([&] { return w.out.supervisor.on_mission && !references.empty(); }, 2s));
  // The first reference is the controller's estimate of the drone: no jump.
  CHECK((references.front() - estimates.front()).head<3>().norm() < 1e-3);
  CHECK((references.front().head<3>() - w.drone.vehicle().truth().state.head<3>()).norm() < 0.1);
  REQUIRE_FALSE(events.empty());
  CHECK(events.front().reason == control::FollowReason::kStarted);
  CHECK(w.out.follow_status.state == control::FollowState::kTracking);
  // Following: 10 s later within 0.2 m of the offset target (the paper's controller lags).
  w.run_until([] { return false; }, 10s);
  const auto& x = w.drone.vehicle().truth().state;
  const control::Target t = *w.target(w.seconds());
  CHECK((x.head<3>() - Eigen::Vector3d(t(0), t(1), 1.0)).norm() < 0.3);
  CHECK(w.out.follow_status.target_speed_mps == Approx(0.2).margin(0.02));
  CHECK(w.out.follow_status.target_age_s < 0.02);
  // Target lost: hold, then land (target_lost) lost_grace_s after the hold.
  target_on = false;
  REQUIRE(
      w.run_until([&] { return w.out.follow_status.state == control::FollowState::kHolding; }, 1s));
  const Eigen::Vector3d held = w.out.control.reference.w.head<3>();
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanding; }, 3s));
  CHECK(w.out.supervisor.reason == TransitionReason::kTargetLost);
  CHECK((w.out.control.reference.w.head<3>() - held).norm() < 0.05);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanded; }, 10s));
  bool stale = false, lost = false;
  for (const auto& e : events) {
    stale = stale || e.reason == control::FollowReason::kTargetStale;
    lost = lost || e.reason == control::FollowReason::kTargetLost;
  }
  CHECK(stale);
  CHECK(lost);
}

TEST_CASE("flight loop: follow - the target back within the grace period resumes") {
  auto c = test_config();
  c.set("mission.type", "follow");
  c.set("mission.follow.offset_m", "[0, 0, 1.0]");
  c.set("mission.follow.lost_grace_s", "3");
  World w(true, SupervisorSettings{}, c, "follow");
  double dark_from = 1e9, dark_until = 1e9;
  w.target = [&](double t) -> std::optional<control::Target> {
    if (t >= dark_from && t < dark_until) return std::nullopt;
    return control::Target(0.3, 0.0, 0.0, 0.0);
  };
  REQUIRE(w.run_until([&] { return w.out.supervisor.demand == ControlDemand::kMission; }, 20s));
  dark_from = w.seconds() + 2.0;
  dark_until = dark_from + 1.0;
  REQUIRE(
      w.run_until([&] { return w.out.follow_status.state == control::FollowState::kHolding; }, 5s));
  REQUIRE(w.run_until([&] { return w.out.follow_status.state == control::FollowState::kTracking; },
                      5s));
  w.run_until([] { return false; }, 5s);
  CHECK(w.state() == SupervisorState::kFlying);
  CHECK(w.out.supervisor.demand == ControlDemand::kMission);
  CHECK(w.out.follow_status.events_total >= 3);  // started, stale, back
}
