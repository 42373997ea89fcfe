// config/schema.hpp: a SchemaReader reads a key with the table's default and
// range, and refuses a value as Config's getters do (the same one line).
#include <catch2/catch.hpp>
#include <functional>
#include <stdexcept>
#include <string>

#include "quadtrack/config/schema.hpp"

using namespace quadtrack;

namespace {

constexpr config::Key kKeys[] = {
    config::flag("on", true, "a flag"),
    config::integer("count", 8, 1, 1024, "", "an integer"),
    config::number("gain.kp", 2.0, 0, 100, "", "a number"),
    config::numbers("q", {1, 2, 3}, 0, 10, "m", "a list"),
    config::text("name", "/run/x.sock", "a string"),
    config::path("file", "data.csv", "a file"),
    config::choice("mode", "fast", "fast|slow", "an enum"),
};
constexpr config::Schema kSchema{"test component", kKeys};

// Compile-time lookups: what the Settings structs' member initialisers use.
static_assert(kSchema.number("gain.kp") == 2.0);
static_assert(kSchema.integer("count") == 8);
static_assert(kSchema.flag("on"));
static_assert(kSchema.text("name") == "/run/x.sock");
static_assert(kSchema.choice("mode") == "fast");
static_assert(kSchema.list<3>("q") == std::array<double, 3>{1, 2, 3});

std::string error_of(const std::function<void()>& read) {
  try {
    read();
  } catch (const config::ConfigError& error) {
    return error.what();
  }
  return "";
}

}  // namespace

TEST_CASE("schema reader: an absent key is the table's default and is recorded as asked") {
  const config::Config empty;
  const config::SchemaReader r(empty, kSchema, "a.b");
  CHECK(r.flag("on"));
  CHECK(r.integer("count") == 8);
  CHECK(r.number("gain.kp") == 2.0);
  CHECK(r.numbers("q") == std::vector<double>{1, 2, 3});
  CHECK(r.list<3>("q") == std::array<double, 3>{1, 2, 3});
  CHECK_THROWS_AS(r.list<2>("q"), std::logic_error);
  CHECK(r.text("name") == "/run/x.sock");
  CHECK(r.path("file") == "data.csv");
  CHECK(r.choice("mode") == "fast");
  CHECK(r.key("gain.kp") == "a.b.gain.kp");
  CHECK(empty.defaults_asked().at("a.b.gain.kp").as<double>() == 2.0);
  CHECK(empty.defaults_asked().at("a.b.q").size() == 3);
  CHECK(empty.defaults_asked().size() == 7);
}

TEST_CASE("schema reader: a value is read and refused out of the table's range as Config does") {
  auto cfg = config::Config::from_string(
      "a: {on: false, count: 9, gain: {kp: 7.5}, q: [4, 5, 6], name: n, mode: slow}");
  const config::SchemaReader r(cfg, kSchema, "a");
  CHECK_FALSE(r.flag("on"));
  CHECK(r.integer("count") == 9);
  CHECK(r.number("gain.kp") == 7.5);
  CHECK(r.numbers("q") == std::vector<double>{4, 5, 6});
  CHECK(r.text("name") == "n");
  CHECK(r.choice("mode") == "slow");

  cfg.set("a.gain.kp", "101");
  const std::string by_schema = error_of([&] { (void)r.number("gain.kp"); });
  const std::string by_getter = error_of([&] { (void)cfg.get_double("a.gain.kp", 2.0, 0, 100); });
  CHECK(by_schema == "a.gain.kp: 101 is out of range [0, 100]");
  CHECK(by_schema == by_getter);
  cfg.set("a.count", "0");
  CHECK(error_of([&] { (void)r.integer("count"); }) == "a.count: 0 is out of range [1, 1024]");
  cfg.set("a.mode", "medium");
  CHECK(error_of([&] { (void)r.choice("mode"); }) == "a.mode: 'medium' is not one of fast | slow");
  cfg.set("a.q", "[1, 11, 1]");
  CHECK(error_of([&] { (void)r.numbers("q"); }) == "a.q: element 1 = 11 is out of range [0, 10]");
}

TEST_CASE("schema reader: a narrower run-time range stays within the table's") {
  auto cfg = config::Config::from_string("a: {gain: {kp: 60}}");
  const config::SchemaReader r(cfg, kSchema, "a");
  CHECK(error_of([&] { (void)r.number("gain.kp", 0, 50); }) ==
        "a.gain.kp: 60 is out of range [0, 50]");
  CHECK(r.number("gain.kp", -5, 500) == 60);  // the table's [0, 100] still holds
  cfg.set("a.gain.kp", "-1");
  CHECK(error_of([&] { (void)r.number("gain.kp", -5, 500); }) ==
        "a.gain.kp: -1 is out of range [0, 100]");
}

TEST_CASE("schema reader: a key not in the table or read as another type is a defect") {
  const config::Config empty;
  const config::SchemaReader r(empty, kSchema, "a");
  CHECK_THROWS_AS(r.number("gain.ki"), std::logic_error);
  CHECK_THROWS_AS(r.number("count"), std::logic_error);
  CHECK_THROWS_AS(r.text("mode"), std::logic_error);
  // Not a ConfigError: a program's catch of config errors must not take it for one.
  bool config_error = false;
  bool defect = false;
  try {
    (void)r.flag("nothing");
  } catch (const config::ConfigError&) {
    config_error = true;
  } catch (const std::logic_error&) {
    defect = true;
  }
  CHECK(defect);
  CHECK_FALSE(config_error);
}

TEST_CASE("schema reader: an integer's run-time range stays within the table's") {
  auto cfg = config::Config::from_string("a: {count: 40}");
  const config::SchemaReader r(cfg, kSchema, "a");
  CHECK(error_of([&] { (void)r.integer("count", 0, 30); }) ==
        "a.count: 40 is out of range [1, 30]");
  CHECK(r.integer("count", 0, 5000) == 40);
  cfg.set("a.count", "2000");
  CHECK(error_of([&] { (void)r.integer("count", 0, 5000); }) ==
        "a.count: 2000 is out of range [1, 1024]");
}
