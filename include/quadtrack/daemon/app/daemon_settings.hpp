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
#include "quadtrack/daemon/process_schema.hpp"
#include "quadtrack/daemon/supervisor_settings.hpp"
#include "quadtrack/mocap/client_settings.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::daemon {

struct RealtimeSettings {
  // Defaults and ranges: daemon/process_schema.hpp.
  int sched_fifo_priority = kProcessSchema.integer("realtime.sched_fifo_priority");  // 0: normal
  bool mlockall = kProcessSchema.flag("realtime.mlockall");  // no page faults in flight
  int cpu = kProcessSchema.integer("realtime.cpu");          // pin the flight thread (-1: any)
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
  // Defaults and ranges: daemon/process_schema.hpp.
  bool autostart = kProcessSchema.flag("autostart");
  bool exit_when_landed = kProcessSchema.flag("exit_when_landed");
  double shutdown_timeout_s = 1e-3 * kProcessSchema.number("shutdown_timeout_ms");
  double deadline_factor = kProcessSchema.number("deadline_factor");
  RealtimeSettings realtime;
  TelemetrySettings telemetry;  // telemetry.*
  int warn_mocap_attempts = kProcessSchema.integer("warn_mocap_attempts");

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
