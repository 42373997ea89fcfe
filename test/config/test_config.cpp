#include <catch2/catch.hpp>
#include <cstdlib>
#include <fstream>

#include "quadtrack/config/config.hpp"

using quadtrack::config::Config;
using quadtrack::config::ConfigError;

TEST_CASE("typed getters read values - defaults and overrides") {
  auto cfg = Config::from_string(R"(
control:
  nmpc: {steps: 30, horizon_s: 1.5}
  tpc: {enabled: true, integral: continuous}
)");
  CHECK(cfg.get_int("control.nmpc.steps", 20, 1, 500) == 30);
  CHECK(cfg.get_double("control.nmpc.horizon_s", 1.0, 0.01, 10) == 1.5);
  CHECK(cfg.get_double("control.nmpc.zeta", 10.0, 0, 1000) == 10.0);
  CHECK(cfg.get_bool("control.tpc.enabled", false));
  cfg.set("control.tpc.enabled", "false");
  cfg.set_assignment("control.tpc.x.kp=2.5");
  CHECK_FALSE(cfg.get_bool("control.tpc.enabled", true));
  CHECK(cfg.get_double("control.tpc.x.kp", 0, 0, 100) == 2.5);
  CHECK(cfg.get_enum("control.tpc.integral", "per_sample", {"continuous", "per_sample"}) ==
        "continuous");
  cfg.set("list", "[1, 2, 3]");
  CHECK(cfg.get_doubles("list", {0, 0, 0}, -10, 10) == std::vector<double>{1, 2, 3});
}

TEST_CASE("errors name the key - the value and the limit") {
  auto cfg = Config::from_string("control: {nmpc: {steps: 0, horizon_s: abc}, mode: fast}");
  CHECK_THROWS_WITH(cfg.get_int("control.nmpc.steps", 20, 1, 500),
                    "control.nmpc.steps: 0 is out of range [1, 500]");
  CHECK_THROWS_WITH(cfg.get_double("control.nmpc.horizon_s", 1, 0, 10),
                    "control.nmpc.horizon_s: expected a number, got 'abc'");
  CHECK_THROWS_WITH(cfg.get_enum("control.mode", "slow", {"slow", "medium"}),
                    "control.mode: 'fast' is not one of slow | medium");
  CHECK_THROWS_AS(Config::from_string("a: [1, 2"), ConfigError);
  CHECK_THROWS_WITH(Config::from_file("/nonexistent/file.yaml"), Catch::Contains("cannot read"));
  CHECK_THROWS_WITH(cfg.get_doubles("control.nmpc", {1, 2}, 0, 1), Catch::Contains("list of 2"));
}

TEST_CASE("unknown keys are reported so typos cannot pass silently") {
  auto cfg = Config::from_string("control: {nmpc: {steps: 20, stpes: 3}}\nsim: {x: 1}");
  (void)cfg.get_int("control.nmpc.steps", 20, 1, 500);
  CHECK(cfg.unread_keys("control") == std::vector<std::string>{"control.nmpc.stpes"});
  CHECK_THROWS_WITH(cfg.reject_unknown({"control"}), "control.nmpc.stpes: unknown key (misspelt?)");
  (void)cfg.node("sim");
  CHECK(cfg.unread_keys("sim").empty());
}

TEST_CASE("the environment layer applies key=value pairs") {
  ::setenv("QUADTRACK_TEST_SET", "a.b=3;c=hello", 1);
  Config cfg;
  cfg.apply_environment("QUADTRACK_TEST_SET");
  CHECK(cfg.get_int("a.b", 0, 0, 10) == 3);
  CHECK(cfg.get_string("c", "") == "hello");
  ::unsetenv("QUADTRACK_TEST_SET");
}

TEST_CASE("a file that extends another is laid over it") {
  const std::string dir = QUADTRACK_BINARY_DIR "/test-config-extends";
  std::system(("mkdir -p " + dir).c_str());
  {
    std::ofstream(dir + "/base.yaml") << "a: {b: 1, c: 2}\nd: x\n";
    std::ofstream(dir + "/top.yaml") << "extends: base.yaml\na: {c: 5}\n";
  }
  const auto cfg = Config::from_file(dir + "/top.yaml");
  CHECK(cfg.get_int("a.b", 0, 0, 10) == 1);
  CHECK(cfg.get_int("a.c", 0, 0, 10) == 5);
  CHECK(cfg.get_string("d", "") == "x");
  CHECK_FALSE(cfg.has("extends"));
}
