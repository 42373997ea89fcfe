// Issue 25, items 5 and 8: every top-level key must be a known section (a
// misspelt `geofense:` would drop the whole geofence), and the smaller
// oddities of the loader are refused with one line naming the key.
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "config_test_files.hpp"
#include "quadtrack/config/config.hpp"

using quadtrack::config::Config;
using quadtrack::config::ConfigError;
using quadtrack::config::load_layered;

namespace {

using quadtrack::test::config_error_of;
using quadtrack::test::write_file;

std::string scratch(const std::string& name) {
  return quadtrack::test::config_scratch("sections/" + name);
}

const std::string kSectionList =
    "the sections are model, control, mission, missions, plant, drone, mocap, daemon, "
    "supervisor, failsafe, geofence, sim, logging, telemetry";

}  // namespace

TEST_CASE("sections: a misspelt or unknown top-level key stops loading and is named") {
  const std::string dir = scratch("typos");
  struct Case {
    const char* text;
    const char* key;
  };
  const Case cases[] = {
      {"geofense:\n  max_m: [0.5, 0.5, 0.5]\n", "geofense"},
      {"failsafes:\n  mocap_grace_ms: 100\n", "failsafes"},
      {"Mission:\n  type: square\n", "Mission"},
      {"geofence: {enabled: true}\n1: 2\n", "1"},
      {"true: 1\n", "true"},
  };
  for (const auto& c : cases) {
    INFO(c.text);
    const std::string file = write_file(dir + "/typo.yaml", c.text);
    CHECK(config_error_of([&] { (void)load_layered(file, {}); }) ==
          std::string(c.key) + ": unknown section (misspelt?): " + kSectionList);
  }
  // On the command line too: the geofence stays at its default otherwise.
  const std::string good = write_file(dir + "/good.yaml", "geofence: {enabled: true}\n");
  CHECK(config_error_of([&] { (void)load_layered(good, {"geofense.max_m=[0.5,0.5,0.5]"}); }) ==
        "geofense: unknown section (misspelt?): " + kSectionList);
  // Through QUADTRACK_SET as well.
  ::setenv("QUADTRACK_SET", "Geofence.enabled=false", 1);
  CHECK_THAT(config_error_of([&] { (void)load_layered(good, {}); }),
             Catch::StartsWith("Geofence: unknown section (misspelt?)"));
  ::unsetenv("QUADTRACK_SET");
  // A known section passes, and a misspelt key inside one is still reject_unknown's.
  const Config config = load_layered(good, {"geofence.max_m=[1,1,1]"});
  CHECK(config.get_doubles("geofence.max_m", {3, 3, 3}, -1000, 1000) ==
        std::vector<double>{1, 1, 1});
}

TEST_CASE("sections: the list is the top level of config/default.yaml and every shipped config loads") {
  std::set<std::string> documented;
  for (const auto& item : YAML::LoadFile(QUADTRACK_SOURCE_DIR "/config/default.yaml"))
    documented.insert(item.first.as<std::string>());
  const std::set<std::string> known(std::begin(quadtrack::config::kSections),
                                    std::end(quadtrack::config::kSections));
  CHECK(known == documented);
  for (const auto& entry : std::filesystem::directory_iterator(QUADTRACK_SOURCE_DIR "/config")) {
    INFO(entry.path());
    CHECK_NOTHROW(load_layered(entry.path().string(), {}));
  }
}

TEST_CASE("sections: a merge key is refused as a merge key and not as a misspelt key") {
  // yaml-cpp has no merge keys: `<<: *base` is a key named "<<" whose keys never apply.
  const std::string merge =
      "'<<' (a YAML merge key) is not supported: write the keys out, or use a top-level extends";
  CHECK(config_error_of([] { (void)Config::from_string("<<: {control: {rate_hz: 50}}\n"); }) ==
        "config: " + merge + " (<string>)");
  CHECK(config_error_of([] {
          (void)Config::from_string("base: &b {kp: 1}\ncontrol:\n  tpc:\n    x:\n      <<: *b\n");
        }) == "control.tpc.x: " + merge + " (<string>)");
  Config config;
  CHECK(config_error_of([&] { config.set("control.tpc.x", "{<<: {kp: 1}}"); }) ==
        "control.tpc.x: " + merge + " (--set control.tpc.x)");
  CHECK(config_error_of([&] { config.set("control.<<", "1"); }) == "control.<<: " + merge);
}

TEST_CASE("sections: a second YAML document is refused in a file and in an override") {
  const std::string dir = scratch("documents");
  const std::string two = write_file(dir + "/two.yaml", "control: {rate_hz: 50}\n---\ngeofence: {}\n");
  CHECK(config_error_of([&] { (void)Config::from_file(two); }) ==
        "config: " + two +
            ": a second YAML document at line 2 ('---' starts one): a config is one document");
  // One document with its start and end markers is one document.
  const std::string one = write_file(dir + "/one.yaml", "---\ncontrol: {rate_hz: 50}\n...\n");
  CHECK(Config::from_file(one).get_double("control.rate_hz", 100, 1, 1000) == 50);
  Config config;
  CHECK_THAT(config_error_of([&] { config.set("control.rate_hz", "50\n---\n60"); }),
             Catch::StartsWith("control.rate_hz: override value holds a second YAML document"));
}

// yaml-cpp 0.7's LoadAll loops forever, allocating, on these (jbeder/yaml-cpp#1040):
// the fuzzer found ",.=2" hanging the loader. Without the guard this test hangs
// until ctest's timeout.
TEST_CASE("sections: a token no YAML node starts with fails with its line - never hangs") {
  CHECK(config_error_of([] { (void)Config::from_string(",.=2\n", "f.yaml"); }) ==
        "config: f.yaml: YAML error at line 1: no YAML node starts with ','");
  // After a whole first document, and in a second one.
  CHECK(config_error_of([] { (void)Config::from_string("[1]\n, x\n", "f.yaml"); }) ==
        "config: f.yaml: YAML error at line 2: no YAML node starts with ','");
  CHECK_THAT(config_error_of([] { (void)Config::from_string("--- 1\n--- ,\n", "f.yaml"); }),
             Catch::StartsWith("config: f.yaml: a second YAML document at line 2"));
  Config config;
  CHECK(config_error_of([&] { config.set("control.rate_hz", ","); }) ==
        "control.rate_hz: cannot parse override value ',': no YAML node starts with ','");
}

TEST_CASE("sections: extends names a regular file by a name without NUL and only in a file") {
  const std::string dir = scratch("extends");
  write_file(dir + "/base.yaml", "control: {rate_hz: 50}\n");
  // A FIFO read as an empty file (no writer) before; now refused unopened, without blocking.
  const std::string fifo = dir + "/fifo.yaml";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const std::string on_fifo = write_file(dir + "/on-fifo.yaml", "extends: fifo.yaml\n");
  CHECK(config_error_of([&] { (void)Config::from_file(on_fifo); }) ==
        "extends: cannot read file '" + fifo + "': not a regular file (a FIFO)");
  CHECK(config_error_of([&] { (void)Config::from_file(fifo); }) ==
        "config: cannot read file '" + fifo + "': not a regular file (a FIFO)");
  // "base.yaml\0junk" was read as base.yaml.
  const std::string on_nul = write_file(dir + "/on-nul.yaml", "extends: \"base.yaml\\0junk\"\n");
  CHECK(config_error_of([&] { (void)Config::from_file(on_nul); }) ==
        "extends: cannot read file '" + dir + "/base.yaml\\x00junk': the name holds a NUL byte");
  // --set extends=... was silently ignored (from_file had already followed the file's).
  const std::string plain = write_file(dir + "/plain.yaml", "geofence: {enabled: true}\n");
  CHECK(config_error_of([&] { (void)load_layered(plain, {"extends=base.yaml"}); }) ==
        "extends: only a config file extends another (not --set or QUADTRACK_SET)");
  CHECK(config_error_of([&] { (void)load_layered(plain, {"extends.x=1"}); }) ==
        "extends.x: only a config file extends another (not --set or QUADTRACK_SET)");
  // A file's own extends still works.
  const std::string child = write_file(dir + "/child.yaml", "extends: base.yaml\n");
  CHECK(load_layered(child, {}).get_double("control.rate_hz", 100, 1, 1000) == 50);
}

TEST_CASE("sections: a key path with an empty last component is refused") {
  Config config;
  CHECK(config_error_of([&] { config.set_assignment("control.rate_hz.=1"); }) ==
        "control.rate_hz.: empty component in key path");
  CHECK(config_error_of([&] { config.set_assignment(".control.rate_hz=1"); }) ==
        ".control.rate_hz: empty component in key path");
  CHECK(config_error_of([&] { config.set_assignment("control..rate_hz=1"); }) ==
        "control..rate_hz: empty component in key path");
  CHECK(config_error_of([&] { config.set_assignment(".=1"); }) == ".: empty component in key path");
  CHECK_FALSE(config.has("control.rate_hz"));
}

TEST_CASE("sections: a section given as a scalar or a list is named as such") {
  // Every getter below it found nothing and returned its default.
  const auto scalar = Config::from_string("control: 5\nsim: [1]\n");
  CHECK(config_error_of([&] { scalar.reject_unknown({"control"}); }) ==
        "control: expected a map, got a scalar");
  CHECK(config_error_of([&] { scalar.reject_unknown({"sim.flight"}); }) ==
        "sim: expected a map, got a list");
  // Below a section: a getter asked for keys inside it.
  const auto inner = Config::from_string("control:\n  tpc:\n    x: [2, 0.001]\n");
  CHECK(inner.get_double("control.tpc.x.kp", 2, 0, 100) == 2);
  CHECK(config_error_of([&] { inner.reject_unknown({"control"}); }) ==
        "control.tpc.x: expected a map, got a list");
  // Null is absent (the defaults), not an error, for a section that is read.
  const auto null = Config::from_string("control: ~\nsim:\n  flight:\n");
  CHECK(null.get_double("control.rate_hz", 100, 1, 1000) == 100);
  CHECK(null.get_bool("sim.flight.navdata_velocity", true));
  CHECK_NOTHROW(null.reject_unknown({"control", "sim.flight"}));
  // One that nothing reads is an unknown key.
  CHECK(config_error_of([] { Config::from_string("contrl: ~\n").reject_unknown({"contrl"}); }) ==
        "contrl: unknown key (misspelt?)");
}
