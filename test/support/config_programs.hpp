// What each program that loads a config validates before it starts, with the
// sections it owns (tools/quadtrackd/main.cpp: quadtrackd --check-config, and
// quadtrack-replay the same; tools/sim/run.cpp; tools/sim/serve.cpp): for the
// config schema walk (test/config) and the config fuzz target (test/fuzz).
// load_layered's own checks (the sections) come before; the flight-log
// directory quadtrackd creates on disk is not part of it.
#pragma once

#include <string>
#include <vector>

#include "quadtrack/config/config.hpp"
#include "quadtrack/daemon/app/daemon_settings.hpp"
#include "quadtrack/sim/drone/fake_drone_settings.hpp"
#include "quadtrack/sim/faults/sim_faults.hpp"
#include "quadtrack/sim/flight/flight.hpp"
#include "quadtrack/sim/flight/target_path.hpp"
#include "quadtrack/sim/mocap/vrpn_server_settings.hpp"

namespace quadtrack::test {

struct ConfigProgram {
  const char* name;
  std::vector<std::string> sections;  // those it rejects unknown keys in
  void (*validate)(const config::Config&);
};

inline void reject_unknown_in(const config::Config& c, const std::vector<std::string>& sections) {
  for (const auto& section : sections) c.reject_unknown({section});
}

inline const std::vector<ConfigProgram>& config_programs() {
  static const std::vector<ConfigProgram> programs = {
      {"quadtrackd --check-config",
       {std::begin(daemon::kDaemonSections), std::end(daemon::kDaemonSections)},
       [](const config::Config& c) {
         (void)daemon::DaemonSettings::from_config(c);
         reject_unknown_in(c, config_programs()[0].sections);
       }},
      {"quadtrack-sim run",
       {"control", "mission", "model", "plant", "sim.flight", "sim.target"},
       [](const config::Config& c) {
         (void)sim::FlightSimulator::from_config(c);
         reject_unknown_in(c, config_programs()[1].sections);
       }},
      {"quadtrack-sim serve",
       {"sim.drone", "sim.vrpn", "sim.faults", "sim.target"},
       [](const config::Config& c) {
         (void)sim::FakeDroneEndpointSettings::from_config(c);
         (void)sim::VrpnServerSettings::from_config(c, "sim.vrpn");
         (void)sim::SimFaultSettings::from_config(c, "sim.faults");
         const auto target = sim::TargetPathSettings::from_config(c, "sim.target");
         reject_unknown_in(c, config_programs()[2].sections);
         if (target.enabled) (void)sim::TargetPath(target);
       }},
  };
  return programs;
}

}  // namespace quadtrack::test
