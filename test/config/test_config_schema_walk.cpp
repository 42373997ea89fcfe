// Issue 25, item 6: no config entry may crash a program. Walks the schema
// (every key of config/default.yaml, maps and leaves, and those of `mission`
// again as a named mission: missions.walk.*) and gives each key every
// kind of node (null, strings, numbers, lists, maps, lists of maps, lists of
// lists) as a --set override over a shipped config, then validates as each
// program that owns the key does before it starts (quadtrackd --check-config,
// quadtrack-sim run, quadtrack-sim serve). Each must load or throw one
// ConfigError line that names a key; nothing else may escape (before, an
// `mocap.extra_trackers` entry without `name` threw YAML::InvalidNode: exit 134).
// A node of another kind than the documented one (a map for a number, a
// string for a list) must be refused, not silently read as the default.
#include <catch2/catch.hpp>
#include <map>
#include <string>
#include <vector>

#include "quadtrack/config/config.hpp"
#include "support/config_programs.hpp"
#include "support/sanitizer.hpp"

using namespace quadtrack;

namespace {

using test::ConfigProgram;

enum class Kind { kNull, kScalar, kList, kMap };

Kind kind_of(const YAML::Node& node) {
  if (node.IsMap()) return Kind::kMap;
  if (node.IsSequence()) return Kind::kList;
  if (node.IsNull()) return Kind::kNull;
  return Kind::kScalar;
}

// Every key path of the document, maps included (not list elements), with its node.
void collect(const YAML::Node& node, const std::string& path,
             std::vector<std::pair<std::string, YAML::Node>>& out) {
  if (!path.empty()) out.emplace_back(path, node);
  if (!node.IsMap()) return;
  for (const auto& item : node) {
    const auto name = item.first.as<std::string>();
    collect(item.second, path.empty() ? name : path + "." + name, out);
  }
}

// The wrong kinds, as --set values (YAML), with the kind each parses to.
const std::vector<std::pair<std::string, Kind>>& values() {
  static const std::vector<std::pair<std::string, Kind>> list = {
      {"~", Kind::kNull},
      {"''", Kind::kScalar},
      {"text", Kind::kScalar},
      {"12345", Kind::kScalar},
      {"-1", Kind::kScalar},
      {"true", Kind::kScalar},
      {"[]", Kind::kList},
      {"[1, 2]", Kind::kList},
      {"[text]", Kind::kList},
      {"[[1, 2, 3]]", Kind::kList},
      {"[{}]", Kind::kList},
      {"[{name: x}]", Kind::kList},
      {"[{name: {a: 1}}]", Kind::kList},
      {"[{sensor: 1}, {name: [1]}]", Kind::kList},
      {"{}", Kind::kMap},
      {"{a: 1}", Kind::kMap},
      {"{name: x, a: [{}]}", Kind::kMap},
  };
  return list;
}

bool owns(const ConfigProgram& program, const std::string& key) {
  for (const auto& s : program.sections)
    if (key == s || key.rfind(s + ".", 0) == 0 || s.rfind(key + ".", 0) == 0) return true;
  return false;
}

}  // namespace

TEST_CASE("schema walk: every key given every kind of node loads or fails with one line") {
  const YAML::Node documented = YAML::LoadFile(QUADTRACK_SOURCE_DIR "/config/default.yaml");
  std::vector<std::pair<std::string, YAML::Node>> keys;
  collect(documented, "", keys);
  // A named mission has the keys of `mission` (default.yaml lists none: `missions: {}`).
  const std::size_t documented_keys = keys.size();
  for (std::size_t i = 0; i < documented_keys; ++i) {
    if (keys[i].first.rfind("mission", 0) == 0 && keys[i].first.rfind("missions", 0) != 0)
      keys.emplace_back("missions.walk" + keys[i].first.substr(7), keys[i].second);
  }
  REQUIRE(keys.size() > 300);
  const auto& list = test::config_programs();
  int runs = 0;
  int refused = 0;
  std::map<std::string, int> escaped;  // what else escaped, by program and key
  // Under ASan (ten times slower: over its 300 s limit on a loaded machine) each
  // key is walked from one of the two bases, in turn; the release run walks both.
  const char* const bases[] = {"sim.yaml", "follow-sim.yaml"};
  for (std::size_t b = 0; b < 2; ++b) {
    const char* base = bases[b];
    // load_layered(file, {assignment}), with the file read once.
    const config::Config loaded =
        config::load_layered(QUADTRACK_SOURCE_DIR "/config/" + std::string(base), {});
    for (std::size_t k = 0; k < keys.size(); ++k) {
      if (test::kUnderAsan && k % 2 != b) continue;
      const auto& [key, node] = keys[k];
      for (const auto& [value, kind] : values()) {
        const std::string assignment = key + "=" + value;
        for (const auto& program : list) {
          if (!owns(program, key)) continue;
          INFO(program.name << " --config " << base << " --set '" << assignment << "'");
          ++runs;
          bool threw = false;
          try {
            config::Config config = loaded.clone();
            config.set_assignment(assignment);
            config.reject_unknown_sections();
            program.validate(config);
          } catch (const config::ConfigError& error) {
            threw = true;
            ++refused;
            const std::string what = error.what();
            CHECK(!error.key().empty());
            CHECK(what.find('\n') == std::string::npos);
            CHECK(what.starts_with(config::detail::one_line(error.key()) + ": "));
          } catch (const std::exception& error) {
            threw = true;
            ++escaped[std::string(program.name) + " " + assignment];
            FAIL_CHECK("not a ConfigError: " << error.what());
          } catch (...) {
            threw = true;
            FAIL_CHECK("not a std::exception");
          }
          // Another kind than documented must not pass as the default (null is "absent").
          const Kind documented_kind = kind_of(node);
          if (kind != Kind::kNull && documented_kind != Kind::kNull && kind != documented_kind) {
            CHECK(threw);
          }
        }
      }
    }
  }
  CHECK(escaped.empty());
  // Some 400 keys x 17 values x 2 bases, most in one program's sections, some in two.
  CHECK(runs > (test::kUnderAsan ? 9000 : 18000));
  CHECK(refused > runs / 2);
  WARN(runs << " validations, " << refused << " refused with one line");
}
