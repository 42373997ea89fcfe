// Everything quadtrackd reads from its configuration, validated at once:
// `daemon.*`, `logging.*`, the supervisor (`supervisor.*`, `failsafe.*`,
// `geofence.*`), telemetry (`telemetry.*`), the missions (`mission`, `missions.<name>`), the
// controller
// (`control.*`, `model.*`), the drone link (`drone.*`) and mocap (`mocap.*`).
// Unknown keys under those sections are rejected; other sections (sim.*,
// plant.*) belong to the simulator and are not looked at.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "quadtrack/ardrone/session/session_settings.hpp"
#include "quadtrack/control/controller.hpp"
#include "quadtrack/control/mission.hpp"
#include "quadtrack/daemon/flight_loop.hpp"
#include "quadtrack/daemon/io/control_socket.hpp"
#include "quadtrack/daemon/io/flight_log.hpp"
#include "quadtrack/daemon/io/telemetry.hpp"
#include "quadtrack/daemon/supervisor_settings.hpp"
#include "quadtrack/mocap/client_settings.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::daemon {

struct RealtimeSettings {
  int sched_fifo_priority = 0;  // 0: normal scheduling; 1..99: SCHED_FIFO for the flight thread
  bool mlockall = false;        // lock all pages (no page faults in flight)
  int cpu = -1;                 // pin the flight thread to this CPU (-1: any)
};

struct NamedMission {
  std::string name;
  control::MissionSettings settings;
  std::string prefix;  // the config section it came from (for errors)
  // A follow mission: the index of `<prefix>.follow.tracker` in the VRPN
  // client's subscriptions (1 .. kMaxExtraTrackers); 0: not a follow mission.
  std::size_t target = 0;
};

struct DaemonSettings {
  ControlSocketSettings control;  // daemon.socket, daemon.control.*
  FlightLogSettings flight_log;   // logging.*
  bool autostart = false;
  bool exit_when_landed = false;
  double shutdown_timeout_s = 20.0;  // SIGTERM in flight: wait this long for landed
  double deadline_factor = 1.5;      // no pose for this many periods: tick anyway
  RealtimeSettings realtime;
  TelemetrySettings telemetry;  // telemetry.*
  int warn_mocap_attempts = 5;  // daemon.warn_mocap_attempts

  control::ControllerSettings controller;
  std::vector<NamedMission> missions;  // [0] is `mission` (named after its type)
  SupervisorSettings supervisor;
  ardrone::SessionSettings session;
  mocap::ClientSettings mocap;

  FlightLoopSettings flight_loop() const;

  // Reads and validates every section above; throws config::ConfigError naming
  // the first bad key (unknown keys included) - the caller exits 78.
  static DaemonSettings from_config(const config::Config& config);
};

// The daemon's flight loop: one controller per mission (all built here), as
// quadtrackd runs it; quadtrack-replay builds the same.
std::unique_ptr<FlightLoop> make_flight_loop(const DaemonSettings& settings, TimePoint origin);

// The sections quadtrackd owns (for reject_unknown).
inline constexpr const char* kDaemonSections[] = {"daemon",   "logging", "supervisor", "failsafe",
                                                  "geofence", "mission", "missions",   "control",
                                                  "model",    "drone",   "mocap",      "telemetry"};

}  // namespace quadtrack::daemon
