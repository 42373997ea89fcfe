#include "quadtrack/daemon/app/daemon_settings.hpp"

#include "quadtrack/config/schema.hpp"

namespace quadtrack::daemon {

std::unique_ptr<FlightLoop> make_flight_loop(const DaemonSettings& settings, TimePoint origin) {
  std::vector<FlightMission> missions;
  for (const auto& m : settings.missions)
    missions.push_back({m.name,
                        std::make_unique<control::Controller>(
                            settings.controller, control::make_reference(m.settings, m.prefix)),
                        m.target});
  return std::make_unique<FlightLoop>(settings.flight_loop(), settings.supervisor,
                                      std::move(missions), origin);
}

FlightLoopSettings DaemonSettings::flight_loop() const {
  FlightLoopSettings s;
  s.nominal_period_s = 1.0 / controller.rate_hz;
  s.deadline_factor = deadline_factor;
  s.miss_factor = deadline_factor + 0.5;
  s.autostart = autostart;
  return s;
}

DaemonSettings DaemonSettings::from_config(const config::Config& c) {
  DaemonSettings s;
  s.control = ControlSocketSettings::from_config(c);
  s.flight_log = FlightLogSettings::from_config(c);
  const config::SchemaReader r(c, kProcessSchema, "daemon");
  s.autostart = r.flag("autostart");
  s.exit_when_landed = r.flag("exit_when_landed");
  s.shutdown_timeout_s = 1e-3 * r.number("shutdown_timeout_ms");
  s.deadline_factor = r.number("deadline_factor");
  s.realtime.sched_fifo_priority = r.integer("realtime.sched_fifo_priority");
  s.realtime.mlockall = r.flag("realtime.mlockall");
  s.realtime.cpu = r.integer("realtime.cpu");
  s.telemetry = TelemetrySettings::from_config(c);
  s.warn_mocap_attempts = r.integer("warn_mocap_attempts");

  s.controller = control::ControllerSettings::from_config(c, "control");
  const auto main_mission = control::MissionSettings::from_config(c, "mission");
  s.missions.push_back({control::to_string(main_mission.type), main_mission, "mission"});
  // The names under `missions` without marking them read (a misspelt key in
  // a named mission must still be rejected as unknown).
  std::vector<std::string> names;
  for (const auto& leaf : c.unread_keys("missions")) {
    const auto first = leaf.find('.');
    const auto second = leaf.find('.', first + 1);
    const std::string name = leaf.substr(
        first + 1, second == std::string::npos ? std::string::npos : second - first - 1);
    if (second == std::string::npos)
      throw config::ConfigError(leaf, "expected a mission section (missions.NAME.type ...)");
    bool seen = false;
    for (const auto& n : names) seen = seen || n == name;
    if (!seen) names.push_back(name);
  }
  // A named mission whose values are all empty maps has no leaf (`square: {laps: {}}`
  // was silently dropped): its name from the map, so that it is read and checked.
  for (const auto& name : c.keys("missions")) {
    bool seen = false;
    for (const auto& n : names) seen = seen || n == name;
    if (!seen) names.push_back(name);
  }
  for (const auto& name : names) {
    const std::string prefix = "missions." + name;
    if (name.empty() || name.size() >= 64 || name.find_first_of(" \"\\") != std::string::npos)
      throw config::ConfigError(prefix,
                                "a mission name is 1-63 characters without spaces or quotes");
    for (const auto& m : s.missions)
      if (m.name == name)
        throw config::ConfigError(prefix, "the name of the main mission (mission.type)");
    s.missions.push_back({name, control::MissionSettings::from_config(c, prefix), prefix});
  }
  // Build each reference once here, so a bad one (an unreadable CSV) is reported now.
  for (const auto& m : s.missions) (void)control::make_reference(m.settings, m.prefix);

  s.supervisor = SupervisorSettings::from_config(c);
  s.session = ardrone::SessionSettings::from_config(c, "drone");
  s.mocap = mocap::ClientSettings::from_config(c, "mocap");
  // A follow mission's target is one of mocap.extra_trackers, by name.
  for (auto& m : s.missions) {
    if (m.settings.type != control::MissionType::kFollow) continue;
    const std::string key = m.prefix + ".follow.tracker";
    const std::string& name = m.settings.follow.tracker;
    for (std::size_t i = 1; i < s.mocap.subscriptions.size() && m.target == 0; ++i)
      if (s.mocap.subscriptions[i].tracker == name) m.target = i;
    if (m.target == 0)
      throw config::ConfigError(key, "'" + name + "' is not in mocap.extra_trackers");
    if (m.target > kMaxExtraTrackers)
      throw config::ConfigError(key, "'" + name + "' is extra tracker " + std::to_string(m.target) +
                                         "; a target must be among the first " +
                                         std::to_string(kMaxExtraTrackers));
  }
  return s;
}

}  // namespace quadtrack::daemon
