// config/default.yaml is the config reference (docs/config.md is generated from it):
// it must list every key the programs read, each with the default the code uses,
// and nothing the programs do not read. Config records each key a getter was asked
// for with the caller's default (Config::defaults_asked), so reading every program's
// settings from an empty config gives what the code reads, and its defaults.
#include <catch2/catch.hpp>
#include <functional>
#include <string>
#include <vector>

#include "quadtrack/config/config.hpp"
#include "quadtrack/daemon/daemon_settings.hpp"
#include "quadtrack/daemon/io/telemetry.hpp"
#include "quadtrack/sim/fake_drone_settings.hpp"
#include "quadtrack/sim/flight.hpp"
#include "quadtrack/sim/sim_faults.hpp"
#include "quadtrack/sim/vrpn_server_settings.hpp"
#include "support/yaml_values.hpp"

using namespace quadtrack;
using test::at;
using test::same_value;
using test::text;

namespace {

// A program, the sections it owns (those it rejects unknown keys in, so those whose
// defaults it documents), and what it reads from a config.
struct Program {
  const char* name;
  std::vector<std::string> sections;
  std::function<void(const config::Config&)> read;
};

std::vector<Program> programs() {
  std::vector<std::string> daemon_sections(std::begin(daemon::kDaemonSections),
                                           std::end(daemon::kDaemonSections));
  daemon_sections.push_back("telemetry");
  return {
      {"quadtrackd", daemon_sections,
       [](const config::Config& c) {
         (void)daemon::DaemonSettings::from_config(c);
         (void)daemon::TelemetrySettings::from_config(c);
       }},
      {"quadtrack-sim run",
       {"control", "mission", "model", "plant", "sim.flight"},
       [](const config::Config& c) { (void)sim::FlightSimulator::from_config(c); }},
      {"quadtrack-sim serve",
       {"sim.drone", "sim.vrpn", "sim.faults"},
       [](const config::Config& c) {
         (void)sim::FakeDroneEndpointSettings::from_config(c);
         (void)sim::VrpnServerSettings::from_config(c, "sim.vrpn");
         (void)sim::SimFaultSettings::from_config(c, "sim.faults");
       }},
  };
}

bool in_sections(const std::string& key, const std::vector<std::string>& sections) {
  for (const auto& s : sections)
    if (key == s || key.rfind(s + ".", 0) == 0) return true;
  return false;
}

const std::string kDefaultYaml = QUADTRACK_SOURCE_DIR "/config/default.yaml";

}  // namespace

TEST_CASE(
    "config reference: every key a program reads is in default.yaml with the code's default") {
  const YAML::Node documented = YAML::LoadFile(kDefaultYaml);
  int keys = 0;
  for (const auto& program : programs()) {
    const config::Config empty;
    program.read(empty);
    for (const auto& [key, code_default] : empty.defaults_asked()) {
      if (!in_sections(key, program.sections)) continue;  // another program's key
      INFO(program.name << " reads " << key << " (default " << text(code_default) << ")");
      const YAML::Node doc = at(documented, key);
      CHECK(doc.IsDefined());
      if (doc.IsDefined() && code_default.IsDefined()) {
        INFO("default.yaml says " << text(doc));
        CHECK(same_value(code_default, doc));
      }
      ++keys;
    }
  }
  // The three programs read some 300 keys: an empty count means nothing was checked.
  CHECK(keys > 250);
}

TEST_CASE("config reference: two programs reading one key give it one default") {
  std::map<std::string, std::pair<std::string, YAML::Node>> seen;
  for (const auto& program : programs()) {
    const config::Config empty;
    program.read(empty);
    for (const auto& [key, code_default] : empty.defaults_asked()) {
      if (!in_sections(key, program.sections) || !code_default.IsDefined()) continue;
      const auto [it, first] = seen.emplace(key, std::make_pair(program.name, code_default));
      if (first) continue;
      INFO(key << ": " << it->second.first << " says " << text(it->second.second) << ", "
               << program.name << " says " << text(code_default));
      CHECK(same_value(it->second.second, code_default));
    }
  }
  CHECK(seen.count("control.nmpc.horizon_s") == 1);
}

TEST_CASE("config reference: every key in default.yaml is read by the program owning its section") {
  const auto list = programs();
  for (const auto& program : list) {
    const auto cfg = config::Config::from_file(kDefaultYaml);
    program.read(cfg);
    for (const auto& section : program.sections) {
      const auto unread = cfg.unread_keys(section);
      INFO(program.name << " does not read " << (unread.empty() ? "" : unread.front()));
      CHECK(unread.empty());
    }
  }
  // And no section of default.yaml belongs to no program.
  for (const auto& entry : YAML::LoadFile(kDefaultYaml)) {
    const auto name = entry.first.as<std::string>();
    bool owned = false;
    for (const auto& program : list)
      for (const auto& section : program.sections)
        owned = owned || section == name || section.rfind(name + ".", 0) == 0;
    INFO("section " << name);
    CHECK(owned);
  }
}

TEST_CASE(
    "config reference: the site config that is installed as /etc/quadtrack/quadtrack.yaml is "
    "valid") {
  const auto cfg = config::Config::from_file(QUADTRACK_SOURCE_DIR "/config/quadtrack.yaml");
  const auto settings = daemon::DaemonSettings::from_config(cfg);
  for (const char* section : daemon::kDaemonSections) CHECK_NOTHROW(cfg.reject_unknown({section}));
  // The missions the docs fly: `quadtrackctl mission hover` and `mission square`.
  std::vector<std::string> names;
  for (const auto& m : settings.missions) names.push_back(m.name);
  CHECK(names == std::vector<std::string>{"hover", "square"});
  CHECK(settings.session.host == "192.168.1.1");
}
