// Layered configuration shared by the daemon and the simulator.
//
// Layers, lowest first: defaults in each component's Settings struct, a YAML
// file, then `--set key=value` overrides (dotted key paths). Every component
// reads its own keys through the typed getters below, which validate and throw
// ConfigError naming the key, the value and the limit; programs print that one
// line and exit with kConfigExitCode.
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace quadtrack::config {

// sysexits.h EX_CONFIG: what the daemon returns on a bad config.
inline constexpr int kConfigExitCode = 78;

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string key, const std::string& what)
      : std::runtime_error(key + ": " + what), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

class Config {
 public:
  Config();
  // Reads a YAML file; a top-level `extends: base.yaml` loads that file first
  // (relative to this one) and lays this one over it.
  static Config from_file(const std::string& path);
  static Config from_string(const std::string& yaml_text, const std::string& origin = "<string>");

  // Overrides one key by its dotted path; the value is parsed as YAML
  // (so `3`, `true`, `[1, 2]` and `text` all work). Creates missing maps.
  void set(const std::string& dotted_key, const std::string& value);
  // Parses "key=value" as given on the command line.
  void set_assignment(const std::string& assignment);
  // Applies QUADTRACK_SET="key=value;key=value" if present (environment layer).
  void apply_environment(const char* variable = "QUADTRACK_SET");

  bool has(const std::string& key) const;
  double get_double(const std::string& key, double default_value, double min, double max) const;
  int get_int(const std::string& key, int default_value, int min, int max) const;
  bool get_bool(const std::string& key, bool default_value) const;
  std::string get_string(const std::string& key, const std::string& default_value) const;
  std::string get_enum(const std::string& key, const std::string& default_value,
                       std::initializer_list<std::string_view> allowed) const;
  // A fixed-size list of numbers, each within [min, max].
  std::vector<double> get_doubles(const std::string& key, const std::vector<double>& default_value,
                                  double min, double max) const;
  // The raw node (undefined if absent), for structured values such as waypoint lists.
  // Marks the whole subtree as read.
  YAML::Node node(const std::string& key) const;

  // Keys present under `prefix` (dotted, "" for all) that no getter has read.
  std::vector<std::string> unread_keys(const std::string& prefix = "") const;
  // Throws ConfigError for the first unread key under any of the prefixes:
  // a typo in a flight-controller config must not be silently ignored.
  void reject_unknown(std::initializer_list<std::string_view> prefixes) const;

  const std::string& origin() const { return origin_; }
  std::string dump() const;

 private:
  static Config from_file(const std::string& path, int depth);
  YAML::Node lookup(const std::string& key) const;
  void mark_read(const std::string& key) const;

  YAML::Node root_;
  std::string origin_;
  mutable std::set<std::string> read_keys_;
};

// The full layering a program applies: file, then QUADTRACK_SET, then the
// command line's `--set key=value` assignments (last wins).
Config load_layered(const std::string& path, const std::vector<std::string>& assignments);

}  // namespace quadtrack::config
