// Malformed configs, the fuzzer's finds among them (test/data/config/bad/):
// each fails with one ConfigError line naming the key, in bounded time and
// memory; nothing else escapes the loader.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "quadtrack/config/config.hpp"

using quadtrack::config::Config;
using quadtrack::config::ConfigError;

namespace {

const std::string kBad = QUADTRACK_DATA_DIR "/config/bad/";

// A scratch directory for generated files, emptied first.
std::string scratch(const std::string& name) {
  const std::string dir = QUADTRACK_BINARY_DIR "/test-config-malformed/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The message of the ConfigError `load` throws; fails the test if it throws
// anything else or nothing.
template <typename Load>
std::string error_of(Load&& load) {
  try {
    load();
  } catch (const ConfigError& error) {
    return error.what();
  }
  FAIL("no ConfigError");
  return "";
}

}  // namespace

TEST_CASE("malformed files found by fuzzing fail with one line naming the key") {
  struct Case {
    const char* file;
    const char* message;
  };
  const Case cases[] = {
      {"key-null.yaml", "config: a key is a map, not a plain name (" QUADTRACK_DATA_DIR
                        "/config/bad/key-null.yaml)"},
      {"key-list.yaml", "config: a key is a list, not a plain name (" QUADTRACK_DATA_DIR
                        "/config/bad/key-list.yaml)"},
      {"key-map-nested.yaml", "control.nmpc: a key is a map, not a plain name (" QUADTRACK_DATA_DIR
                              "/config/bad/key-map-nested.yaml)"},
      {"alias-self.yaml", "a.b: alias refers to a node that holds it (" QUADTRACK_DATA_DIR
                          "/config/bad/alias-self.yaml)"},
      {"alias-self-list.yaml", "a[1]: alias refers to a node that holds it (" QUADTRACK_DATA_DIR
                               "/config/bad/alias-self-list.yaml)"},
      {"alias-fanout.yaml",
       "l4[0][6][8][8][8]: more than 20000 values (aliases expanded) (" QUADTRACK_DATA_DIR
       "/config/bad/alias-fanout.yaml)"},
      {"alias-fanout-map.yaml",
       "l4.a.g.i.i.i: more than 20000 values (aliases expanded) (" QUADTRACK_DATA_DIR
       "/config/bad/alias-fanout-map.yaml)"},
      {"deep-maps.yaml",
       "a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a.a: nested deeper than 32 "
       "levels (" QUADTRACK_DATA_DIR "/config/bad/deep-maps.yaml)"},
      {"key-repeated.yaml",
       "control.nmpc.steps: key repeated (" QUADTRACK_DATA_DIR "/config/bad/key-repeated.yaml)"},
      {"key-dotted.yaml",
       "config: key 'control.nmpc.steps' contains '.' (nest maps instead) (" QUADTRACK_DATA_DIR
       "/config/bad/key-dotted.yaml)"},
      {"key-empty.yaml", "control: empty key (" QUADTRACK_DATA_DIR "/config/bad/key-empty.yaml)"},
      {"top-list.yaml",
       "config: " QUADTRACK_DATA_DIR "/config/bad/top-list.yaml: top level must be a map"},
      {"extends-list.yaml",
       "extends: " QUADTRACK_DATA_DIR "/config/bad/extends-list.yaml: expected a file name"},
      {"extends-missing.yaml", "extends: cannot read file '" QUADTRACK_DATA_DIR
                               "/config/bad/no-such-file.yaml': No such file or directory"},
      {"extends-self.yaml",
       "extends: cycle: " QUADTRACK_DATA_DIR "/config/bad/extends-self.yaml -> " QUADTRACK_DATA_DIR
       "/config/bad/extends-self.yaml"},
      {"extends-cycle-a.yaml", "extends: cycle: " QUADTRACK_DATA_DIR
                               "/config/bad/extends-cycle-a.yaml -> " QUADTRACK_DATA_DIR
                               "/config/bad/extends-cycle-b.yaml -> " QUADTRACK_DATA_DIR
                               "/config/bad/extends-cycle-a.yaml"},
  };
  for (const auto& c : cases) {
    INFO(c.file);
    CHECK(error_of([&] { (void)Config::from_file(kBad + c.file); }) == c.message);
  }
  // The parser's own limit (3000 nested lists) and a syntax error: the line is named.
  CHECK_THAT(error_of([] { (void)Config::from_file(kBad + "deep-lists.yaml"); }),
             Catch::StartsWith("config: " + kBad + "deep-lists.yaml: YAML error at line 1"));
  CHECK(error_of([] { (void)Config::from_file(kBad + "yaml-syntax.yaml"); }) ==
        "config: " + kBad + "yaml-syntax.yaml: YAML error at line 2: end of map flow not found");
}

TEST_CASE("the same inputs as text and as --set values fail the same way") {
  CHECK_THROWS_WITH(Config::from_string("[a, b]: 1"),
                    "config: a key is a list, not a plain name (<string>)");
  CHECK_THROWS_WITH(Config::from_string("? :\n"),
                    "config: a key is a map, not a plain name (<string>)");
  Config cfg;
  CHECK_THROWS_WITH(cfg.set("control.nmpc", "&x {b: *x}"),
                    "control.nmpc.b: alias refers to a node that holds it (--set control.nmpc)");
  CHECK_THROWS_WITH(cfg.set("a", "{[1]: 2}"), "a: a key is a list, not a plain name (--set a)");
  CHECK_THROWS_WITH(cfg.set("a..b", "1"), "a..b: empty component in key path");
  CHECK_THROWS_WITH(cfg.set(std::string(200, 'k'), "1"), Catch::Contains("longer than 128"));
  CHECK_THROWS_WITH(cfg.set("a", std::string(70000, '1')),
                    "a: override value larger than 65536 bytes");
  ::setenv("QUADTRACK_TEST_BAD_SET", "x={? : 1}", 1);
  CHECK_THROWS_WITH(cfg.apply_environment("QUADTRACK_TEST_BAD_SET"),
                    "x: a key is a map, not a plain name (--set x)");
  ::unsetenv("QUADTRACK_TEST_BAD_SET");
  // 33 levels of key path: one more than a file may nest.
  std::string deep = "k";
  for (int i = 0; i < 32; ++i) deep += ".k";
  CHECK_THROWS_WITH(cfg.set(deep, "1"), Catch::EndsWith("nested deeper than 32 levels"));
}

TEST_CASE("aliases that are not bombs are expanded into independent values") {
  auto cfg = Config::from_string("gains: &g {kp: 1, ki: 2}\nx: *g\ny: *g\n");
  cfg.set("x.kp", "5");
  CHECK(cfg.get_int("x.kp", 0, 0, 10) == 5);
  CHECK(cfg.get_int("y.kp", 0, 0, 10) == 1);
  CHECK(cfg.get_int("gains.kp", 0, 0, 10) == 1);
  CHECK(cfg.get_int("y.ki", 0, 0, 10) == 2);
}

TEST_CASE("a message is one line whatever the value holds") {
  const auto cfg = Config::from_file(kBad + "value-control-chars.yaml");
  const std::string message = error_of([&] {
    (void)cfg.get_enum("control.nmpc.jacobian", "analytic", {"analytic", "finite_difference"});
  });
  CHECK(message ==
        "control.nmpc.jacobian: 'ana\\nlytic\\x07' is not one of analytic | finite_difference");
  CHECK(message.find('\n') == std::string::npos);
  // A long value is cut in the message.
  const auto long_value = Config::from_string("a: " + std::string(500, 'x'));
  CHECK(error_of([&] { (void)long_value.get_double("a", 0, 0, 1); }) ==
        "a: expected a number, got '" + std::string(60, 'x') + "...'");
}

TEST_CASE("wrong types for booleans and integers name the key and the value") {
  const auto bool_wrong = Config::from_file(kBad + "bool-wrong.yaml");
  CHECK_THROWS_WITH(bool_wrong.get_bool("control.nmpc.feedforward_velocity", true),
                    "control.nmpc.feedforward_velocity: expected true or false, got '3'");
  const auto bool_list = Config::from_file(kBad + "bool-list.yaml");
  CHECK_THROWS_WITH(bool_list.get_bool("control.nmpc.feedforward_input", true),
                    "control.nmpc.feedforward_input: expected true or false, got '[true]'");
  const auto fraction = Config::from_file(kBad + "int-fraction.yaml");
  CHECK_THROWS_WITH(fraction.get_int("control.nmpc.steps", 20, 1, 500),
                    "control.nmpc.steps: expected an integer, got '2.5'");
  const auto huge = Config::from_file(kBad + "int-huge.yaml");
  CHECK_THROWS_WITH(huge.get_int("control.nmpc.steps", 20, 1, 500),
                    "control.nmpc.steps: expected an integer, got '99999999999999999999'");
  const auto map = Config::from_file(kBad + "int-map.yaml");
  CHECK_THROWS_WITH(map.get_int("control.nmpc.steps", 20, 1, 500),
                    "control.nmpc.steps: expected an integer");
  // Just past the int range, though a long long holds it.
  const auto big = Config::from_string("n: 2147483648");
  CHECK_THROWS_WITH(big.get_int("n", 0, 0, 2147483647),
                    "n: 2147483648 is out of range [0, 2147483647]");
  // YAML spellings of booleans are booleans; other words are not.
  CHECK(Config::from_string("b: yes").get_bool("b", false));
  CHECK_THROWS_WITH(Config::from_string("b: maybe").get_bool("b", false),
                    "b: expected true or false, got 'maybe'");
}

TEST_CASE("extends more than 8 files deep fails naming extends") {
  const std::string dir = scratch("extends-depth");
  // file0 extends file1 ... extends file8: nine files, one too many.
  for (int i = 0; i <= 8; ++i) {
    std::ofstream out(dir + "/file" + std::to_string(i) + ".yaml");
    if (i < 8) out << "extends: file" << i + 1 << ".yaml\n";
    out << "k" << i << ": " << i << "\n";
  }
  CHECK(error_of([&] { (void)Config::from_file(dir + "/file0.yaml"); }) ==
        "extends: '" + dir + "/file8.yaml': more than 8 files deep");
  // Eight files are allowed, and all their keys arrive.
  const auto cfg = Config::from_file(dir + "/file1.yaml");
  CHECK(cfg.get_int("k8", -1, 0, 10) == 8);
  CHECK(cfg.get_int("k1", -1, 0, 10) == 1);
}

TEST_CASE("files that cannot be read fail naming the file and why") {
  CHECK(error_of([] { (void)Config::from_file("/nonexistent/quadtrack.yaml"); }) ==
        "config: cannot read file '/nonexistent/quadtrack.yaml': No such file or directory");
  const std::string dir = scratch("unreadable");
  CHECK(error_of([&] { (void)Config::from_file(dir); }) ==
        "config: cannot read file '" + dir + "': is a directory");
  CHECK(error_of([] { (void)Config::from_file("/dev/zero"); }) ==
        "config: cannot read file '/dev/zero': not a regular file");

  // Unreadable: chmod 000. Root reads it anyway (CAP_DAC_OVERRIDE); then the
  // file is read and the check is that it loads, and a path through a file
  // (ENOTDIR, refused to root too) stands in for "cannot open".
  const std::string file = dir + "/secret.yaml";
  std::ofstream(file) << "a: 1\n";
  REQUIRE(::chmod(file.c_str(), 0) == 0);
  if (::access(file.c_str(), R_OK) != 0) {
    CHECK(error_of([&] { (void)Config::from_file(file); }) ==
          "config: cannot read file '" + file + "': Permission denied");
  } else {
    WARN("running as root: chmod 000 does not stop reading; using a path through a file");
    CHECK(Config::from_file(file).get_int("a", 0, 0, 10) == 1);
    CHECK(error_of([&] { (void)Config::from_file(file + "/x.yaml"); }) ==
          "config: cannot read file '" + file + "/x.yaml': Not a directory");
  }
}

TEST_CASE("a file over 64 KiB is refused before parsing") {
  const std::string dir = scratch("large");
  {
    std::ofstream out(dir + "/large.yaml");
    for (int i = 0; i < 7000; ++i) out << "key" << i << ": " << i << "\n";  // ~80 KB
  }
  CHECK(error_of([&] { (void)Config::from_file(dir + "/large.yaml"); }) ==
        "config: cannot read file '" + dir + "/large.yaml': larger than 65536 bytes");
  CHECK_THROWS_WITH(Config::from_string(std::string(70000, ' ')),
                    "config: <string>: larger than 65536 bytes");
}

TEST_CASE("the shipped configs load within the limits") {
  for (const char* name : {"default.yaml", "sim.yaml", "square.yaml", "square-tpc.yaml",
                           "ramp.yaml", "ramp-tpc.yaml"}) {
    INFO(name);
    CHECK_NOTHROW(Config::from_file(QUADTRACK_SOURCE_DIR "/config/" + std::string(name)));
  }
}

TEST_CASE("numbers are checked against both limits and must be finite") {
  const auto cfg = Config::from_string("low: -0.5\nhigh: 2.5\nnan: .nan\ninf: -.inf\nok: 1\n");
  CHECK_THROWS_WITH(cfg.get_double("low", 0, 0, 2), "low: -0.5 is out of range [0, 2]");
  CHECK_THROWS_WITH(cfg.get_double("high", 0, 0, 2), "high: 2.5 is out of range [0, 2]");
  CHECK_THROWS_WITH(cfg.get_double("nan", 0, -1e9, 1e9), "nan: must be finite, got nan");
  CHECK_THROWS_WITH(cfg.get_double("inf", 0, -1e9, 1e9), "inf: must be finite, got -inf");
  CHECK(cfg.get_double("ok", 0, 1, 1) == 1);  // the limits themselves are allowed
  CHECK_THROWS_WITH(cfg.get_int("high", 0, 0, 2), "high: expected an integer, got '2.5'");
  CHECK_THROWS_WITH(Config::from_string("n: -3").get_int("n", 0, -2, 2),
                    "n: -3 is out of range [-2, 2]");
  CHECK_THROWS_WITH(Config::from_string("n: 3").get_int("n", 0, -2, 2),
                    "n: 3 is out of range [-2, 2]");
}

TEST_CASE("an empty --set names the option and not an empty key") {
  // Found by the config fuzz target: `--set ''` failed with ": override must be key=value".
  Config cfg;
  CHECK_THROWS_WITH(cfg.set_assignment(""), "--set: empty override, expected key=value");
  CHECK_THROWS_WITH(cfg.set_assignment("=1"), "=1: override must be key=value");
  CHECK_THROWS_WITH(cfg.set_assignment("a.b"), "a.b: override must be key=value");
}
