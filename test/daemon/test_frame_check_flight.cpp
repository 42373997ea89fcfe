// The mocap-frame checks in the closed loop: the real flight loop, session and
// fake drone on a virtual clock (flight_loop_world.hpp), the mocap pose passed
// through the simulator's frame errors (sim/mocap/frame_error.hpp) while the fake
// drone's navdata stays true (with sensor noise). For each class: caught where
// the issue wants it (before any motor turns, or before the drone is 0.3 m
// from its take-off point), and the same flight without the checks for the
// figures "before". Then no false alarm under noise, wind, latency and a
// drone with twice the model's gain. Figures are printed (no timed asserts:
// the clock is virtual).
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <cstdio>
#include <algorithm>
#include <deque>
#include <random>
#include <string>

#include "flight_loop_world.hpp"
#include "quadtrack/sim/mocap/frame_error.hpp"
#include "quadtrack/sim/mocap/vrpn_server_frame.hpp"

using namespace quadtrack;
using namespace quadtrack::test::flight_world;
using sim::FrameError;

namespace {

config::Config noisy_config() {
  auto c = test_config();
  c.set("sim.drone.navdata_noise.velocity_m_s", "0.03");
  c.set("sim.drone.navdata_noise.tilt_deg", "0.3");
  c.set("sim.drone.navdata_noise.altitude_m", "0.01");
  return c;
}

SupervisorSettings checks(bool on) {
  SupervisorSettings s;
  s.frame_check.ground = s.frame_check.probe = s.frame_check.monitor = on;
  return s;
}

struct Flight {
  World world;
  sim::FrameErrorModel error;
  std::mt19937_64 rng{7};
  double noise_m = 0.002;
  double placed_yaw = 0;  // added to the true heading before the error (the drone turned)
  double latency_s = 0, jitter_s = 0;
  // The rigid body's axes against the drone's (a small offset when defined).
  Eigen::Quaterniond rigid = Eigen::Quaterniond::Identity();
  std::deque<std::pair<double, mocap::WorldPose>> history;  // truth, for latency
  double takeoff_t = -1;                                    // world seconds of the take-off request
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  double max_distance = 0;
  double caught_t = -1;
  TransitionReason caught = TransitionReason::kNone;
  std::string message;
  bool refused = false;
  std::string refused_message;

  Flight(FrameError e, bool checks_on, bool autostart = true, config::Config c = noisy_config(),
         double swap_at_s = 4.0)
      : Flight(e, checks(checks_on), autostart, std::move(c), swap_at_s) {}
  Flight(FrameError e, const SupervisorSettings& supervisor, bool autostart = true,
         config::Config c = noisy_config(), double swap_at_s = 4.0)
      : world(autostart, supervisor, c, "square"), error(settings(e, swap_at_s)) {
    world.tamper = [this](mocap::TrackedPose& p) { tamper(p); };
    world.observe = [this](const FlightLoopOutput& o) { observe(o); };
  }
  static sim::FrameErrorSettings settings(FrameError e, double at_s) {
    sim::FrameErrorSettings s;
    s.error = e;
    s.at_s = at_s;
    return s;
  }
  void tamper(mocap::TrackedPose& p) {
    const double t = world.seconds();
    // The world's pose leans with the drone (flight_loop_world.hpp); turned by placed_yaw.
    mocap::WorldPose truth;
    truth.position = Eigen::Vector3d(p.position[0], p.position[1], p.position[2]);
    truth.orientation =
        Eigen::AngleAxisd(placed_yaw, Eigen::Vector3d::UnitZ()) *
        Eigen::Quaterniond(p.orientation[3], p.orientation[0], p.orientation[1], p.orientation[2]);
    truth.yaw = mocap::yaw_from_quaternion(truth.orientation);
    history.emplace_back(t, truth);
    // Latency: the pose of (t - latency +- jitter), the newest no older than that.
    const double delay = latency_s + (jitter_s > 0 ? std::uniform_real_distribution<double>(
                                                         -jitter_s, jitter_s)(rng)
                                                   : 0.0);
    while (history.size() > 1 && history[1].first <= t - delay) history.pop_front();
    mocap::WorldPose seen = history.front().second;
    seen.orientation = seen.orientation * rigid;
    seen = error.apply(seen, takeoff_t < 0 ? -1.0 : t - takeoff_t);
    std::normal_distribution<double> n(0.0, noise_m);
    p.position = {seen.position.x() + n(rng), seen.position.y() + n(rng),
                  seen.position.z() + n(rng)};
    p.orientation = {seen.orientation.x(), seen.orientation.y(), seen.orientation.z(),
                     seen.orientation.w()};
    p.yaw = seen.yaw;
  }
  void observe(const FlightLoopOutput& o) {
    const auto& x = world.drone.vehicle().truth().state;
    if (o.flight_request == ardrone::FlightRequest::kTakeoff && takeoff_t < 0) {
      takeoff_t = world.seconds();
      start = Eigen::Vector2d(x(model::kX), x(model::kY));
    }
    if (takeoff_t >= 0 && caught_t < 0)
      max_distance = std::max(max_distance, (Eigen::Vector2d(x(model::kX), x(model::kY)) - start).norm());
    if (o.supervisor.request_refused) {
      refused = true;
      refused_message = o.frame_message;
    }
    const auto r = o.supervisor.reason;
    if (o.supervisor.transition && caught_t < 0 &&
        (r == TransitionReason::kFrameProbe || r == TransitionReason::kFrameMismatch ||
         r == TransitionReason::kGeofence)) {
      caught_t = world.seconds();
      caught = r;
    }
    if (o.frame_event) message = o.frame_message;
  }
  bool landed_after_flight() const {
    return takeoff_t >= 0 && world.drone.vehicle().mode() == sim::VehicleMode::kLanded &&
           world.state() == SupervisorState::kLanded;
  }
  // Flies until landed again after a take-off, or `limit`.
  void fly(std::chrono::milliseconds limit) {
    world.run_until([&] { return landed_after_flight(); }, limit);
  }
};

const char* name(FrameError e) { return sim::to_string(e); }

}  // namespace

TEST_CASE("frame check flight: every probe class is caught before 0.3 m - landing at once") {
  for (FrameError e : {FrameError::kYaw90, FrameError::kYaw180, FrameError::kSwapXy,
                       FrameError::kMirrorX}) {
    Flight after(e, true);
    after.fly(40s);
    INFO(name(e) << ": " << after.message);
    REQUIRE(after.caught == TransitionReason::kFrameProbe);
    CHECK(after.max_distance < 0.3);
    CHECK(after.landed_after_flight());
    CHECK_THAT(after.message, Catch::Contains(e == FrameError::kSwapXy || e == FrameError::kMirrorX
                                                  ? "mirrored"
                                                  : "forward axis"));
    // Before: the same flight without the checks, 25 s or until the geofence.
    Flight before(e, false);
    before.fly(25s);
    std::printf("frame_check %-9s after: caught %s %.2f s after the take-off request, %.3f m "
                "from the take-off point | before: %s at %.2f s, %.3f m\n  %s\n",
                name(e), to_string(after.caught), after.caught_t - after.takeoff_t,
                after.max_distance,
                before.caught_t < 0 ? "nothing" : to_string(before.caught),
                before.caught_t < 0 ? 25.0 : before.caught_t - before.takeoff_t,
                before.max_distance, after.message.c_str());
    CHECK(before.max_distance > after.max_distance);
  }
}

TEST_CASE("frame check flight: tilt and Y-up are refused on the ground - before any motor turns") {
  // Y-up read as Z-up shows on the floor as a tilt that follows the heading (and
  // z = a horizontal coordinate): the drone sits turned 45 deg from the heading
  // the rigid body was defined at. At exactly that heading, on the stream's x
  // axis, it is invisible on the floor: the climb check (below) catches it.
  for (FrameError e : {FrameError::kTilt10, FrameError::kYUp}) {
    Flight f(e, true, false);
    if (e == FrameError::kYUp) f.placed_yaw = 0.8;
    f.world.run_until([&] { return f.world.state() == SupervisorState::kLanded; }, 5s);
    for (int i = 0; i < 30; ++i) f.world.step();  // a window of mocap velocity
    f.world.step(SupervisorRequest::kTakeoff);
    INFO(name(e) << ": " << f.refused_message);
    REQUIRE(f.world.out.supervisor.request_refused);
    CHECK(f.world.out.supervisor.refused_because == TransitionReason::kFrameGround);
    CHECK_THAT(f.refused_message, e == FrameError::kYUp
                                      ? Catch::Contains("up axis", Catch::CaseSensitive::No)
                                      : Catch::Contains("rigid body was defined"));
    for (int i = 0; i < 200; ++i) f.world.step();
    CHECK(f.world.drone.counters().takeoff_commands == 0);
    CHECK(f.world.drone.vehicle().mode() == sim::VehicleMode::kLanded);
    std::printf("frame_check %-9s refused on the ground: %s\n", name(e), f.refused_message.c_str());
  }
  // Autostart waits silently (nobody to answer): it never takes off either.
  Flight autostart(FrameError::kTilt10, true, true);
  autostart.world.run_until([] { return false; }, 5s);
  CHECK(autostart.world.drone.counters().takeoff_commands == 0);
}

TEST_CASE("frame check flight: with the ground check off - the climb check catches Y-up") {
  SupervisorSettings s = checks(true);
  s.frame_check.ground = false;
  World w(true, s, noisy_config(), "square");
  sim::FrameErrorModel error(Flight::settings(FrameError::kYUp, 0));
  w.tamper = [&](mocap::TrackedPose& p) {
    const auto seen = error.apply(
        sim::level_pose(Eigen::Vector3d(p.position[0], p.position[1], p.position[2]), p.yaw), 0);
    p.position = {seen.position.x(), seen.position.y(), seen.position.z()};
    p.orientation = {seen.orientation.x(), seen.orientation.y(), seen.orientation.z(),
                     seen.orientation.w()};
    p.yaw = seen.yaw;
  };
  TransitionReason landed_because = TransitionReason::kNone;
  w.observe = [&](const FlightLoopOutput& o) {
    if (o.supervisor.transition && o.supervisor.state == SupervisorState::kLanding)
      landed_because = o.supervisor.reason;
  };
  w.run_until([&] { return landed_because != TransitionReason::kNone; }, 20s);
  CHECK(landed_because == TransitionReason::kFrameProbe);
  CHECK(w.loop->frame_check().probe().finding() == ProbeFinding::kClimb);
}

TEST_CASE("frame check flight: a right frame passes the probe and flies the square") {
  Flight f(FrameError::kNone, true);
  f.fly(40s);
  CHECK(f.caught == TransitionReason::kNone);
  CHECK(f.landed_after_flight());
  CHECK(f.world.loop->frame_check().probe().state() == ProbeState::kPassed);
  std::printf("frame_check none: probe %s; monitor's largest mean innovation %.3f m/s\n",
              f.world.loop->frame_check().probe().message(),
              f.world.loop->frame_check().monitor().largest_m_s());
}

TEST_CASE("frame check flight: the monitor catches a body swap mid-mission") {
  Flight after(FrameError::kSwapBody, true, true, noisy_config(), 7.0);
  Eigen::Vector2d at_swap = Eigen::Vector2d::Zero();
  double swap_t = -1, max_from_swap = 0;
  after.world.observe = [&](const FlightLoopOutput& o) {
    after.observe(o);
    const auto& x = after.world.drone.vehicle().truth().state;
    const Eigen::Vector2d p(x(model::kX), x(model::kY));
    if (after.error.swapped() && swap_t < 0) {
      swap_t = after.world.seconds();
      at_swap = p;
    }
    if (swap_t >= 0 && after.caught_t < 0) max_from_swap = std::max(max_from_swap, (p - at_swap).norm());
  };
  after.fly(40s);
  INFO(after.message);
  REQUIRE(swap_t > 0);
  REQUIRE(after.caught == TransitionReason::kFrameMismatch);
  CHECK(after.landed_after_flight());
  CHECK(max_from_swap < 0.3);
  std::printf("frame_check swap_body after: caught %.2f s after the swap, %.3f m from where it "
              "happened\n  %s\n",
              after.caught_t - swap_t, max_from_swap, after.message.c_str());
}

// The tilt channel on its own: the probe off and the velocity channel blinded
// (its limit at the top of its range), a rigid body 90 deg off the nose. It can
// judge only once the drone leans (3.5 deg of lean, 5 deg apart through the
// offset) for window + sustain: 0.33 m from the take-off point here, against
// the probe's 0.13 m, which is what meets the 0.3 m for this class.
// The bound is the in-flight backstop's: well inside a 3 m fence.
TEST_CASE("frame check flight: the tilt monitor alone catches a 90 deg frame once the drone leans") {
  SupervisorSettings sup = checks(true);
  sup.frame_check.probe = false;
  sup.frame_check.velocity_max_m_s = 5.0;
  Flight after(FrameError::kYaw90, sup);
  after.fly(40s);
  INFO(after.message);
  REQUIRE(after.caught == TransitionReason::kFrameMismatch);
  CHECK_THAT(after.message, Catch::Contains("navdata tilt"));
  CHECK(after.landed_after_flight());
  CHECK(after.max_distance < 0.5);
  Flight before(FrameError::kYaw90, false);
  before.fly(25s);
  std::printf("frame_check yaw_90 tilt monitor alone: caught %.2f s after the take-off request, "
              "%.3f m from the take-off point | before: %s at %.2f s, %.3f m\n  %s\n",
              after.caught_t - after.takeoff_t, after.max_distance,
              before.caught == TransitionReason::kNone ? "nothing" : to_string(before.caught),
              before.caught_t >= 0 ? before.caught_t - before.takeoff_t : 25.0,
              before.max_distance, after.message.c_str());
}

TEST_CASE("frame check flight: no false alarm under noise - wind - latency - twice the gain") {
  struct Case {
    const char* what;
    double noise_m, latency_s, jitter_s, wind;
    double gain;
    double rigid_deg = 0;  // the rigid body off in roll and in pitch
  };
  for (const Case& k : {Case{"2 mm mocap noise", 0.002, 0, 0, 0, 1},
                        Case{"1 m/s wind", 0.002, 0, 0, 1.0, 1},
                        Case{"50 +- 20 ms mocap latency", 0.002, 0.05, 0.02, 0, 1},
                        Case{"2x the model's gain", 0.002, 0, 0, 0, 2},
                        // Passes the ground check (5 deg per axis); 5.7 deg in all.
                        Case{"a rigid body 4 deg off in roll and pitch", 0.002, 0, 0, 0, 1, 4}}) {
    auto c = noisy_config();
    c.set("plant.model.velocity_gain", std::to_string(1.458 * k.gain));
    Flight f(FrameError::kNone, true, true, c);
    f.noise_m = k.noise_m;
    f.latency_s = k.latency_s;
    f.jitter_s = k.jitter_s;
    const double r = k.rigid_deg * std::numbers::pi / 180;
    f.rigid = Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(r, Eigen::Vector3d::UnitY());
    if (k.wind > 0) f.world.drone.set_wind(k.wind, 0);
    bool completed = false;
    auto inner = f.world.observe;
    f.world.observe = [&](const FlightLoopOutput& o) {
      inner(o);
      completed = completed || o.supervisor.reason == TransitionReason::kMissionComplete;
    };
    f.fly(60s);
    INFO(k.what << ": " << f.message);
    CHECK(f.caught == TransitionReason::kNone);
    CHECK(f.world.loop->frame_check().probe().state() == ProbeState::kPassed);
    // Under 1 m/s wind the paper's TPC holds short of the start point: the
    // autostart flight gives up on the mission (mission_start_timeout) and lands.
    if (k.wind == 0) CHECK(completed);
    const auto& fc = f.world.loop->frame_check();
    CHECK(fc.tilt_monitor().largest_rad() < fc.settings().monitor_tilt_max_rad);
    std::printf("frame_check no false alarm, %s: probe passed, largest mean innovation %.3f m/s "
                "(limit %.2f), tilt %.2f deg (limit %.1f)\n",
                k.what, fc.monitor().largest_m_s(), fc.settings().velocity_max_m_s,
                fc.tilt_monitor().largest_rad() * 180 / std::numbers::pi,
                fc.settings().monitor_tilt_max_rad * 180 / std::numbers::pi);
  }
}

TEST_CASE("frame check flight: with the checks off - the geofence on the predicted position stops "
          "a fly-away near the fence") {
  struct Run {
    double beyond = -10;  // the largest distance beyond the fence (m; negative: inside)
    double speed_at_trip = 0;
    bool tripped = false;
  };
  // A drone sent to a point 7 m beyond the fence (the NMPC at full tilt, 2.9
  // m/s), and one flying a yaw_180 frame (it runs away from its target).
  const auto fly = [](FrameError e, double braking_s, double gain) {
    SupervisorSettings s = checks(false);
    s.geofence.braking_time_s = braking_s;
    auto c = noisy_config();
    c.set("plant.model.velocity_gain", std::to_string(1.458 * gain));
    if (e == FrameError::kNone) {
      c.set("mission.type", "hover");
      c.set("mission.hover.position", "[10, 0, 1.3]");
    }
    Flight f(e, s, true, c);
    Run r;
    auto inner = f.world.observe;
    f.world.observe = [&, inner](const FlightLoopOutput& o) {
      inner(o);
      const auto& x = f.world.drone.vehicle().truth().state;
      const double px = x(model::kX), py = x(model::kY);
      r.beyond = std::max({r.beyond, px - s.geofence.max[0], s.geofence.min[0] - px,
                           py - s.geofence.max[1], s.geofence.min[1] - py});
      if (!r.tripped && o.supervisor.transition &&
          o.supervisor.reason == TransitionReason::kGeofence) {
        r.tripped = true;
        r.speed_at_trip = std::hypot(x(model::kVx), x(model::kVy));
      }
    };
    f.fly(60s);
    return r;
  };
  // The drone with twice the model's gain reaches 3 m/s at the fence.
  for (const auto& [e, gain] : {std::pair{FrameError::kNone, 1.0}, std::pair{FrameError::kNone, 2.0},
                                std::pair{FrameError::kYaw180, 1.0}}) {
    const Run before = fly(e, 0.0, gain);
    const Run after = fly(e, SupervisorSettings{}.geofence.braking_time_s, gain);
    std::printf("geofence %-8s gain x%.0f, position only: tripped at %.2f m/s, %.3f m beyond the "
                "fence | predicted (%.2f s): tripped at %.2f m/s, %.3f m beyond\n",
                e == FrameError::kNone ? "fly-away" : sim::to_string(e), gain, before.speed_at_trip,
                before.beyond, SupervisorSettings{}.geofence.braking_time_s, after.speed_at_trip,
                after.beyond);
    REQUIRE(before.tripped);
    REQUIRE(after.tripped);
    CHECK(after.beyond <= 0.3);
    CHECK(after.beyond < before.beyond);
  }
}
