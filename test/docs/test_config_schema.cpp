// The config schemas (config/schema.hpp) against what the code reads and what
// config/default.yaml (and so docs/config.md, generated from it) says: each
// key of a schema is read by quadtrackd with the schema's default, and
// default.yaml gives it that default and, in its comment, the schema's unit,
// range and choices. A range changed in a schema and not in the reference
// fails here.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "quadtrack/config/schema.hpp"
#include "quadtrack/config/schema_json.hpp"
#include "quadtrack/daemon/app/daemon_schema.hpp"
#include "quadtrack/daemon/app/daemon_settings.hpp"
#include "quadtrack/daemon/io/telemetry.hpp"
#include "quadtrack/sim/drone/fake_drone_settings.hpp"
#include "quadtrack/sim/faults/sim_faults.hpp"
#include "quadtrack/sim/flight/flight.hpp"
#include "quadtrack/sim/mocap/vrpn_server_settings.hpp"
#include "support/yaml_values.hpp"
// quadtrack-sim's mounts (header-only, in the tool's folder: no library sees all four sim
// libraries)
#include "../../tools/sim/sim_schema.hpp"

using namespace quadtrack;
using test::at;
using test::same_value;
using test::text;

namespace {

const std::string kDefaultYaml = QUADTRACK_SOURCE_DIR "/config/default.yaml";

// What quadtrackd reads, from an empty config: every key asked, with its default.
std::map<std::string, YAML::Node> daemon_defaults() {
  const config::Config empty;
  (void)daemon::DaemonSettings::from_config(empty);
  (void)daemon::TelemetrySettings::from_config(empty);
  return empty.defaults_asked();
}

// What quadtrack-sim reads (run, then serve), from an empty config.
std::map<std::string, YAML::Node> sim_defaults() {
  const config::Config empty;
  (void)sim::FlightSimulator::from_config(empty);
  (void)sim::FakeDroneEndpointSettings::from_config(empty);
  (void)sim::VrpnServerSettings::from_config(empty, "sim.vrpn");
  (void)sim::SimFaultSettings::from_config(empty, "sim.faults");
  return empty.defaults_asked();
}

// Both programs' mounts, each prefix once: quadtrackd's, then the simulator's
// others. default.yaml documents quadtrackd's keys, so the fake drone's own
// table of drone.host and the ports (another default, port 0 allowed) is not
// held to it.
std::vector<config::Mount> all_mounts() {
  std::vector<config::Mount> out = daemon::daemon_schema();
  for (const auto& mount : sim_tool::sim_schema()) {
    bool seen = false;
    for (const auto& m : out) seen = seen || m.prefix == mount.prefix;
    if (!seen) out.push_back(mount);
  }
  return out;
}

struct Line {
  std::string comment;
  bool flow = false;  // the value is a flow map ({kp: 2, ki: 0.001}): its keys share the comment
};

// The comment of each key of a config/default.yaml-style file, by dotted key
// (continuation lines of comments, indented, appended). As tools/config-reference reads it.
std::map<std::string, Line> yaml_comments(const std::string& file) {
  static const std::regex kKey(R"(^(\s*)([A-Za-z0-9_]+):(?:\s+|$)(.*)$)");
  std::map<std::string, Line> out;
  std::vector<std::pair<std::size_t, std::string>> stack;  // (indent, name)
  std::string last;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(' ');
    if (first == std::string::npos) {
      last.clear();
      continue;
    }
    if (line[first] == '#') {
      const auto words = line.find_first_not_of("# ", first);
      if (!last.empty() && first > 0 && words != std::string::npos) {
        std::string& comment = out[last].comment;
        comment += ' ';
        comment += line.substr(words);
      }
      continue;
    }
    std::smatch match;
    if (line[first] == '-' || !std::regex_match(line, match, kKey)) continue;
    const std::size_t indent = match[1].length();
    while (!stack.empty() && stack.back().first >= indent) stack.pop_back();
    stack.emplace_back(indent, match[2]);
    std::string path;
    for (const auto& [_, name] : stack) path += (path.empty() ? "" : ".") + name;
    const std::string rest = match[3];
    // The comment: after the first " #" outside brackets and quotes.
    int depth = 0;
    char quote = 0;
    std::string comment;
    for (std::size_t i = 0; i < rest.size(); ++i) {
      const char c = rest[i];
      if (quote != 0) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '[' || c == '{') {
        ++depth;
      } else if (c == ']' || c == '}') {
        --depth;
      } else if (c == '#' && depth == 0 && (i == 0 || rest[i - 1] == ' ')) {
        comment = rest.substr(rest.find_first_not_of(' ', i + 1) == std::string::npos
                                  ? rest.size()
                                  : rest.find_first_not_of(' ', i + 1));
        break;
      }
    }
    out[path] = {comment, !rest.empty() && rest.front() == '{'};
    last = path;
  }
  return out;
}

// The comment that documents `key`: its own line's, or its flow map's.
std::string comment_of(const std::map<std::string, Line>& comments, const std::string& key) {
  if (const auto it = comments.find(key); it != comments.end()) return it->second.comment;
  const auto dot = key.rfind('.');
  if (dot == std::string::npos) return "";
  const auto parent = comments.find(key.substr(0, dot));
  return parent != comments.end() && parent->second.flow ? parent->second.comment : "";
}

// "1e6", "-0.5", "pi", "-pi" (as default.yaml writes bounds); NaN if none of those.
double bound(std::string word) {
  double sign = 1;
  if (!word.empty() && word.front() == '-') {
    sign = -1;
    word.erase(0, 1);
  }
  if (word == "pi") return sign * M_PI;
  if (word.rfind("2^", 0) == 0) return sign * std::ldexp(1.0, std::stoi(word.substr(2)));
  try {
    std::size_t used = 0;
    const double value = std::stod(word, &used);
    return used == word.size() ? sign * value : NAN;
  } catch (const std::exception&) {
    return NAN;
  }
}

bool close(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)});
}

// Does the comment state [min, max] (anywhere: "each [0, 1e6]", "K_P [0, 100], K_I ...")?
bool states_range(const std::string& comment, double min, double max) {
  static const std::regex kRange(R"(\[\s*([^\[\],]+?)\s*,\s*([^\[\],]+?)\s*\])");
  for (auto it = std::sregex_iterator(comment.begin(), comment.end(), kRange);
       it != std::sregex_iterator(); ++it) {
    if (close(bound((*it)[1]), min) && close(bound((*it)[2]), max)) return true;
  }
  return false;
}

// Does the comment begin with the unit ("s, [0.01, 30]; ...")?
bool states_unit(const std::string& comment, std::string_view unit) {
  if (unit.empty()) return true;
  if (comment.rfind(unit, 0) != 0) return false;
  return comment.size() == unit.size() ||
         std::string(",; (").find(comment[unit.size()]) != std::string::npos;
}

bool states_choices(const std::string& comment, std::string_view choices) {
  std::size_t begin = 0;
  while (begin <= choices.size()) {
    const std::size_t end = std::min(choices.find('|', begin), choices.size());
    const std::regex word("(^|[^A-Za-z0-9_])" + std::string(choices.substr(begin, end - begin)) +
                          "($|[^A-Za-z0-9_])");
    if (!std::regex_search(comment, word)) return false;
    begin = end + 1;
  }
  return true;
}

// Each key of `mounts` is in `asked`, read with the schema's default; how many.
int check_read_with_defaults(const std::map<std::string, YAML::Node>& asked,
                             const std::vector<config::Mount>& mounts) {
  int keys = 0;
  for (const auto& mount : mounts) {
    for (const auto& key : mount.schema->keys) {
      const std::string name = mount.prefix + "." + std::string(key.name);
      INFO(name);
      const auto it = asked.find(name);
      REQUIRE(it != asked.end());
      INFO("read with default " << text(it->second) << ", the schema's is "
                                << text(config::default_node(key)));
      CHECK(same_value(it->second, config::default_node(key)));
      ++keys;
    }
  }
  return keys;
}

}  // namespace

TEST_CASE("config schema: quadtrackd reads every key of its schemas with the schema's default") {
  // control.tpc and the control socket at least
  CHECK(check_read_with_defaults(daemon_defaults(), daemon::daemon_schema()) >= 17);
}

TEST_CASE("config schema: quadtrack-sim reads every key of its schemas with the schema's default") {
  // the flight's, the plant's, the fake drone's, the VRPN server's
  CHECK(check_read_with_defaults(sim_defaults(), sim_tool::sim_schema()) >= 100);
}

TEST_CASE("config schema: default.yaml gives each schema key its default unit range and choices") {
  const YAML::Node documented = YAML::LoadFile(kDefaultYaml);
  const auto comments = yaml_comments(kDefaultYaml);
  for (const auto& mount : all_mounts()) {
    for (const auto& key : mount.schema->keys) {
      const std::string name = mount.prefix + "." + std::string(key.name);
      const std::string comment = comment_of(comments, name);
      INFO(name << ": default.yaml says " << text(at(documented, name)) << "  # " << comment);
      const YAML::Node value = at(documented, name);
      REQUIRE(value.IsDefined());
      CHECK(same_value(config::default_node(key), value));
      CHECK(states_unit(comment, key.unit));
      if (key.type == config::KeyType::kInt || key.type == config::KeyType::kNumber ||
          key.type == config::KeyType::kNumbers) {
        INFO("the schema's range is [" << key.min << ", " << key.max << "] " << key.bounds);
        if (key.bounds.empty())
          CHECK(states_range(comment, key.min, key.max));
        else
          CHECK(comment.find(key.bounds) != std::string::npos);
      }
      if (key.type == config::KeyType::kEnum) CHECK(states_choices(comment, key.choices));
    }
  }
}

TEST_CASE("config schema: the reference checks find a wrong range unit or choice") {
  // The checks above, on comments that state something else than the schema.
  CHECK(states_range("K_P [0, 100], K_I [0, 100]; the paper's", 0, 100));
  CHECK(states_range("rad, [-pi, pi]; default 0", -M_PI, M_PI));
  CHECK(states_range("each [1e-6, 1e6]; diag(R)", 1e-6, 1e6));
  CHECK(states_range("[0, 2^30]; seed", 0, 1 << 30));
  CHECK_FALSE(states_range("[0, 2^31]; seed", 0, 1 << 30));
  CHECK_FALSE(states_range("K_P [0, 100], K_I [0, 100]", 0, 50));
  CHECK_FALSE(states_range("s, [0.01, 30]", 0.1, 30));
  CHECK_FALSE(states_range("no range here", 0, 1));
  CHECK(states_unit("s, [0.01, 30]", "s"));
  CHECK_FALSE(states_unit("ms, [0.01, 30]", "s"));
  CHECK_FALSE(states_unit("[0.01, 30]", "s"));
  CHECK(states_choices("continuous (I = ...) | per_sample (I = ...)", "continuous|per_sample"));
  CHECK_FALSE(states_choices("continuous (I = ...) | per-sample", "continuous|per_sample"));
  const auto comments = yaml_comments(kDefaultYaml);
  CHECK(comment_of(comments, "control.tpc.x.kp").find("K_P [0, 100]") == 0);
  CHECK(comment_of(comments, "daemon.control.idle_timeout_s").find("s, [0.01, 3600]") == 0);
}

TEST_CASE("config schema: --print-schema's JSON names each key once with its facts") {
  const auto json = nlohmann::json::parse(config::schema_json(daemon::daemon_schema()));
  std::set<std::string> names;
  for (const auto& key : json.at("keys")) {
    INFO(key.dump());
    CHECK(names.insert(key.at("key").get<std::string>()).second);
  }
  const auto find = [&](const std::string& name) {
    for (const auto& key : json.at("keys"))
      if (key.at("key") == name) return key;
    return nlohmann::json();
  };
  const auto kp = find("control.tpc.x.kp");
  CHECK(kp.at("default") == 2.0);
  CHECK(kp.at("min") == 0.0);
  CHECK(kp.at("max") == 100.0);
  CHECK(find("daemon.socket").at("default") == "/run/quadtrack/ctl.sock");
  CHECK(find("daemon.control.idle_timeout_s").at("unit") == "s");
  CHECK(find("daemon.control.max_clients") ==
        nlohmann::json::parse(R"({"key": "daemon.control.max_clients", "type": "int",
            "default": 8, "min": 1, "max": 1024, "unit": "", "doc": "connections served at once",
            "component": "control socket"})"));
  CHECK(find("control.tpc.integral").at("choices") ==
        nlohmann::json::parse(R"(["continuous", "per_sample"])"));
  CHECK(find("control.tpc.enabled").at("default") == true);
  CHECK_FALSE(find("control.tpc.enabled").contains("min"));
  // A range that depends on another key, and the escapes of the hand-written JSON.
  CHECK(find("mocap.reconnect_max_ms").at("bounds") == "[reconnect_initial_ms, 60000]");
  CHECK(find("mocap.local_address").at("doc").get<std::string>().find("\"\" = auto") !=
        std::string::npos);
  CHECK(find("model.velocity_damping").at("default").is_number_float());
}

TEST_CASE("config schema: quadtrack-sim --print-schema's JSON names each key once") {
  const auto json = nlohmann::json::parse(config::schema_json(sim_tool::sim_schema()));
  std::set<std::string> names;
  for (const auto& key : json.at("keys")) {
    INFO(key.dump());
    CHECK(names.insert(key.at("key").get<std::string>()).second);
  }
  CHECK(names.count("sim.drone.watchdog_ms") == 1);
  CHECK(names.count("plant.attitude.c1") == 1);
  CHECK(names.count("sim.vrpn.frame.up_axis") == 1);
  CHECK(names.count("control.tpc.x.kp") == 1);
  CHECK(names.count("daemon.socket") == 0);  // quadtrackd's, not the simulator's
}

// The keys of `asked` that no mount of `mounts` has, printing how many have one.
std::set<std::string> outside(const std::map<std::string, YAML::Node>& asked,
                              const std::vector<config::Mount>& mounts, const char* program) {
  std::set<std::string> in_schema;
  for (const auto& mount : mounts)
    for (const auto& key : mount.schema->keys)
      in_schema.insert(mount.prefix + "." + std::string(key.name));
  std::set<std::string> out;
  for (const auto& [name, _] : asked)
    if (in_schema.count(name) == 0) out.insert(name);
  std::cout << "config schema: " << asked.size() - out.size() << " of the " << asked.size()
            << " keys " << program << " reads are in a schema\n";
  return out;
}

TEST_CASE("config schema: how many of quadtrackd's keys have a schema (printed)") {
  // The lists of points and of maps, read by hand (no schema type holds them).
  const std::set<std::string> by_hand = {"mission.waypoints.points", "mocap.extra_trackers"};
  CHECK(outside(daemon_defaults(), daemon::daemon_schema(), "quadtrackd") == by_hand);
}

TEST_CASE("config schema: how many of quadtrack-sim's keys have a schema (printed)") {
  // quadtrackd's tables hold drone.limits.* and geofence.*, of which run reads
  // three keys each; the lists read by hand.
  const std::set<std::string> rest =
      outside(sim_defaults(), sim_tool::sim_schema(), "quadtrack-sim");
  CHECK(rest == std::set<std::string>{"drone.limits.control_vz_max", "drone.limits.control_yaw",
                                      "drone.limits.euler_angle_max", "geofence.enabled",
                                      "geofence.max_m", "geofence.min_m",
                                      "mission.waypoints.points", "sim.vrpn.trackers"});
}
