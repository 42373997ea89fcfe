// The flight loop closed on a virtual clock, for the flight-loop tests: the
// real SessionCore (the AR.Drone link without sockets) against the real
// FakeDrone (the simulator's drone), with the drone's true pose as the mocap
// pose, every 10 ms. Nothing here reads a clock.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "quadtrack/ardrone/session/session_core.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/control/mission.hpp"
#include "quadtrack/daemon/flight_loop.hpp"
#include "quadtrack/sim/drone/fake_drone.hpp"
#include "quadtrack/sim/mocap/vrpn_server_frame.hpp"

namespace quadtrack::test::flight_world {

using namespace quadtrack::daemon;
using namespace std::chrono_literals;

inline config::Config test_config() {
  auto c = config::Config::from_file(QUADTRACK_SOURCE_DIR "/config/sim.yaml");
  c.set("sim.drone.takeoff_s", "1.0");
  c.set("mission.type", "square");
  c.set("mission.square.side_m", "0.5");
  c.set("mission.square.speed_mps", "0.25");
  c.set("mission.square.altitude_m", "1.3");  // above the take-off height: a hold first
  return c;
}

inline std::unique_ptr<control::Controller> make_controller(const config::Config& c) {
  const auto mission = control::MissionSettings::from_config(c, "mission");
  return std::make_unique<control::Controller>(
      control::ControllerSettings::from_config(c, "control"), control::make_reference(mission));
}

// SessionCore + FakeDrone + FlightLoop, all on one virtual clock.
struct World {
  config::Config cfg = test_config();
  TimePoint now = TimePoint{} + 1000s;
  ardrone::SessionCore session{ardrone::SessionSettings::from_config(cfg)};
  sim::FakeDrone drone{sim::FakeDroneSettings::from_config(cfg), now};
  std::unique_ptr<FlightLoop> loop;
  FlightLoopOutput out;
  ardrone::SessionCommand command;
  TimePoint command_time = now;
  TimePoint next_session_tick = now;
  bool mocap_on = true;
  bool navdata_on = true;
  bool drone_hears = true;  // false: AT datagrams and triggers are lost on the way
  std::uint64_t sequence = 0;
  std::function<void(const FlightLoopOutput&)> observe;
  // Changes a tick's input before the loop sees it (faults: a tick time off
  // the clock, a corrupt or stale pose); what the session sends, as it goes.
  std::function<void(FlightLoopInput&)> perturb;
  std::function<void(const ardrone::SessionOutput&)> sent;
  // A follow mission's target (extra tracker 1) at a tick; nullopt: no pose.
  std::function<std::optional<control::Target>(double t_s)> target;
  // Changes a mocap pose before the loop sees it (a corrupted datagram).
  std::function<void(mocap::TrackedPose&)> tamper;

  explicit World(bool autostart, const SupervisorSettings& sup = SupervisorSettings{})
      : World(autostart, sup, test_config(), "square") {}
  World(bool autostart, const SupervisorSettings& sup, const config::Config& c, const char* name,
        const char* second_mission = nullptr)
      : cfg(c) {
    FlightLoopSettings s;
    s.autostart = autostart;
    std::vector<FlightMission> missions;
    const bool follow = cfg.get_string("mission.type", "") == "follow";
    missions.push_back({name, make_controller(cfg), follow ? 1u : 0u});
    if (second_mission != nullptr) missions.push_back({second_mission, make_controller(cfg), 0u});
    loop = std::make_unique<FlightLoop>(s, sup, std::move(missions), now);
    session.start(now);
  }
  double seconds() const { return seconds_since(TimePoint{} + 1000s, now); }

  void deliver(const ardrone::SessionOutput& o) {
    if (sent) sent(o);
    if (!drone_hears) return;
    if (o.send_trigger) drone.on_navdata_trigger(now);
    for (const auto& batch : o.datagrams()) drone.on_at_datagram(batch.bytes(), now);
  }

  // Advances 10 ms: the drone and the session's 30 ms stream, then one loop tick.
  void step(SupervisorRequest request = SupervisorRequest::kNone, bool shutdown = false,
            int mission = -1) {
    now += 10ms;
    const auto navdata = drone.update(now);
    if (!navdata.empty() && navdata_on) session.on_navdata(navdata, now);
    if (now >= next_session_tick) {
      ardrone::SessionOutput o;
      session.update(now, command, command_time, o);
      deliver(o);
      next_session_tick += 30ms;
    }
    FlightLoopInput in;
    in.now = now;
    in.session = &session.status();
    in.request = request;
    in.mission = mission;
    in.shutdown = shutdown;
    in.cause = mocap_on ? TickCause::kPose : TickCause::kDeadline;
    if (mocap_on) {
      const auto& truth = drone.vehicle().truth();
      const auto& x = truth.state;
      // As a mocap sees it: leaning as the drone does (navdata's tilt agrees).
      const auto seen = sim::vehicle_pose(x.head<3>(), x(model::kPsi),
                                          truth.navdata.tilt_forward_rad, truth.navdata.tilt_left_rad);
      in.has_pose = true;
      in.pose.position = {x(model::kX), x(model::kY), x(model::kZ)};
      in.pose.orientation = {seen.orientation.x(), seen.orientation.y(), seen.orientation.z(),
                             seen.orientation.w()};
      in.pose.yaw = seen.yaw;
      in.pose.receive_time = now;
      in.pose.sequence = ++sequence;
      if (tamper) tamper(in.pose);
    }
    if (target) {
      if (const auto p = target(seconds())) {
        in.has_extra[0] = true;
        in.extra[0].position = {(*p)(0), (*p)(1), (*p)(2)};
        in.extra[0].yaw = (*p)(3);
        in.extra[0].receive_time = now;
      }
    }
    if (perturb) perturb(in);
    loop->update(in, out);
    if (out.flight_request != ardrone::FlightRequest::kNone)
      session.request(out.flight_request, now);
    command = out.command;
    command_time = now;
    if (observe) observe(out);
  }
  // Steps until `done` or `limit`; returns whether it was done.
  bool run_until(const std::function<bool()>& done, std::chrono::milliseconds limit) {
    for (auto t = 0ms; t < limit; t += 10ms) {
      if (done()) return true;
      step();
    }
    return done();
  }
  SupervisorState state() const { return out.supervisor.state; }
  double z() const { return drone.vehicle().truth().state(model::kZ); }
};

}  // namespace quadtrack::test::flight_world
