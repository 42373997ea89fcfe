// Layered configuration shared by the daemon and the simulator.
//
// Layers, lowest first: defaults in each component's Settings struct, a YAML
// file, then `--set key=value` overrides (dotted key paths). Every component
// reads its own keys through the typed getters below, which validate and throw
// ConfigError naming the key, the value and the limit; programs print that one
// line and exit with kConfigExitCode.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <initializer_list>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace quadtrack::config {

// sysexits.h EX_CONFIG: what the daemon returns on a bad config.
inline constexpr int kConfigExitCode = 78;

// Bounds on what a config may hold, so that any input (a fuzzer's, an
// alias bomb, /dev/zero) fails in bounded time and memory.
// (yaml-cpp parses about 0.25 MB/s: 64 KiB is ~0.3 s; config/default.yaml is 15 KiB.)
inline constexpr std::size_t kMaxFileBytes = 64 * 1024;  // per file and per override value
inline constexpr int kMaxDepth = 32;                     // nested maps and lists
inline constexpr std::size_t kMaxValues = 20000;         // nodes, aliases counted expanded
inline constexpr std::size_t kMaxKeyLength = 128;
inline constexpr int kMaxExtendsDepth = 8;

// The top-level sections a config may have. One file serves several programs
// (config/sim.yaml is read by quadtrackd and quadtrack-sim), so this is every
// program's; any other top-level key is refused (a misspelt `geofense:` would
// otherwise drop the whole section). A test holds it to config/default.yaml.
inline constexpr std::string_view kSections[] = {
    "model",      "control",  "mission",  "missions", "plant", "drone",   "mocap",
    "daemon",     "supervisor", "failsafe", "geofence", "sim",   "logging", "telemetry"};

namespace detail {
// One printable line: control characters escaped, so a config error is always
// exactly one line on stderr whatever the file held.
std::string one_line(const std::string& text);
}  // namespace detail

// "key: what is wrong" (what names the value and the limit where there is one).
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string key, const std::string& what)
      : std::runtime_error(detail::one_line(key + ": " + what)), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

class Config {
 public:
  Config();
  // Reads a YAML file (a regular file of one document, config/bounded_file.hpp);
  // a top-level `extends: base.yaml` loads that file first (relative to this
  // one) and lays this one over it (at most kMaxExtendsDepth files deep, no
  // cycles). Every key must be a plain name, unique in its map, not a merge key
  // (`<<`); aliases are expanded (within kMaxDepth and kMaxValues).
  static Config from_file(const std::string& path);
  static Config from_string(const std::string& yaml_text, const std::string& origin = "<string>");

  // Overrides one key by its dotted path; the value is parsed as YAML
  // (so `3`, `true`, `[1, 2]` and `text` all work). Creates missing maps.
  // `extends` is refused: only a file extends another.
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
  // A file name: a relative one is resolved against the folder of the config
  // file (origin()); absolute names, "" and configs not from a file pass through.
  std::string get_path(const std::string& key, const std::string& default_value) const;
  std::string get_enum(const std::string& key, const std::string& default_value,
                       std::initializer_list<std::string_view> allowed) const;
  std::string get_enum(const std::string& key, const std::string& default_value,
                       const std::vector<std::string_view>& allowed) const;
  // A fixed-size list of numbers, each within [min, max].
  std::vector<double> get_doubles(const std::string& key, const std::vector<double>& default_value,
                                  double min, double max) const;
  // The raw node (undefined if absent), for structured values such as waypoint lists.
  // Marks the whole subtree as read.
  YAML::Node node(const std::string& key) const;

  // The names in the map at `key` ("" for the top level), in order; none if it
  // is absent or not a map. Marks nothing read (for sections of user-chosen names).
  std::vector<std::string> keys(const std::string& key) const;
  // Keys present under `prefix` (dotted, "" for all) that no getter has read.
  std::vector<std::string> unread_keys(const std::string& prefix = "") const;
  // Throws ConfigError for the first unread key under any of the prefixes:
  // a typo in a flight-controller config must not be silently ignored.
  void reject_unknown(std::initializer_list<std::string_view> prefixes) const;
  // Throws ConfigError for the first top-level key that is not in kSections.
  // load_layered does this: programs that own only some sections still refuse
  // a section nobody owns.
  void reject_unknown_sections() const;

  // Every key a getter or node() was asked for, with the default its caller gave
  // (the first one; an undefined node for node()). What the code reads: the test
  // in test/docs holds config/default.yaml to it (every key there, same default).
  const std::map<std::string, YAML::Node>& defaults_asked() const { return defaults_asked_; }

  const std::string& origin() const { return origin_; }
  std::string dump() const;
  // An independent copy of the values, with nothing read yet (a plain copy
  // shares the YAML tree, so a set() on it would change this one too).
  Config clone() const;

 private:
  // `chain`: the files being read (for cycles); `values`: counted over all of them.
  struct Link {
    std::string path;       // as written (for messages)
    std::string canonical;  // for finding a cycle
  };
  static Config from_file(const std::string& path, std::vector<Link>& chain, std::size_t& values);
  static Config parse(const std::string& yaml_text, const std::string& origin, std::size_t& values);
  YAML::Node lookup(const std::string& key) const;
  void mark_read(const std::string& key, const YAML::Node& default_value) const;

  YAML::Node root_;
  std::string origin_;
  mutable std::set<std::string> read_keys_;
  mutable std::map<std::string, YAML::Node> defaults_asked_;
};

// The full layering a program applies: file, then QUADTRACK_SET, then the
// command line's `--set key=value` assignments (last wins); then every
// top-level key must be a section (reject_unknown_sections).
Config load_layered(const std::string& path, const std::vector<std::string>& assignments);

}  // namespace quadtrack::config
