// Issue 25, item 7: every file a config names gets the rules config files
// have (config/bounded_file.hpp): a regular file, a size cap, one line naming
// the key on refusal. The files: the config and its `extends` bases
// (test_config_sections.cpp), mission.csv.file and missions.NAME.csv.file,
// sim.target.csv_file (the only keys read with Config::get_path).
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "config_test_files.hpp"
#include "quadtrack/config/bounded_file.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/control/csv_reference.hpp"
#include "quadtrack/daemon/app/daemon_settings.hpp"
#include "quadtrack/sim/flight/flight.hpp"
#include "quadtrack/sim/flight/target_path.hpp"

using namespace quadtrack;
using config::read_bounded_file;

namespace {

using test::config_error_of;
using test::write_file;

std::string scratch(const std::string& name) { return test::config_scratch("data-files/" + name); }

std::string read_error(const std::string& path, std::size_t max_bytes) {
  std::string text = "left over";
  std::string error;
  CHECK_FALSE(read_bounded_file(path, max_bytes, text, error));
  CHECK(text.empty());
  return error;
}

long max_rss_kb() {
  struct rusage usage {};
  ::getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

const std::string kCsv = "t,x,y,z,psi\n0,0,0,1,0\n1,1,0,1,0\n";

}  // namespace

TEST_CASE("data files: the reader takes a regular file up to its cap and nothing else") {
  const std::string dir = scratch("reader");
  std::string text;
  std::string error;
  REQUIRE(read_bounded_file(write_file(dir + "/ten", "0123456789"), 10, text, error));
  CHECK(text == "0123456789");
  CHECK(read_error(write_file(dir + "/eleven", "0123456789a"), 10) ==
        "cannot read file '" + dir + "/eleven': larger than 10 bytes");
  CHECK(read_error(dir, 10) == "cannot read file '" + dir + "': is a directory");
  CHECK(read_error("/dev/zero", 10) == "cannot read file '/dev/zero': not a regular file");
  CHECK(read_error("/dev/null", 10) == "cannot read file '/dev/null': not a regular file");
  CHECK(read_error(dir + "/none", 10) ==
        "cannot read file '" + dir + "/none': No such file or directory");
  const std::string fifo = dir + "/fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK(read_error(fifo, 10) == "cannot read file '" + fifo + "': not a regular file (a FIFO)");
  CHECK(read_error(dir + "/ten" + std::string(1, '\0') + "x", 10) ==
        "cannot read file '" + dir + "/ten" + std::string(1, '\0') +
            "x': the name holds a NUL byte");
  // A sparse file over the cap is refused by its size, before a byte is read.
  const std::string big = dir + "/big";
  write_file(big, "");
  std::filesystem::resize_file(big, config::kMaxDataFileBytes + 1);
  const long before = max_rss_kb();
  CHECK(read_error(big, config::kMaxDataFileBytes) ==
        "cannot read file '" + big + "': larger than 16777216 bytes");
  CHECK(max_rss_kb() - before < 4096);
}

TEST_CASE("data files: a CSV reference is read by the same rules") {
  const std::string dir = scratch("csv");
  CHECK(control::CsvReference::load(write_file(dir + "/ok.csv", kCsv)).duration_s() == 1.0);
  const std::string fifo = dir + "/fifo.csv";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  // Before: open() of a FIFO blocked for ever; /dev/zero grew without bound.
  CHECK_THROWS_WITH(control::CsvReference::load(fifo),
                    "cannot read file '" + fifo + "': not a regular file (a FIFO)");
  const long before = max_rss_kb();
  CHECK_THROWS_WITH(control::CsvReference::load("/dev/zero"),
                    "cannot read file '/dev/zero': not a regular file");
  CHECK(max_rss_kb() - before < 4096);
  const std::string big = dir + "/big.csv";
  write_file(big, kCsv);
  std::filesystem::resize_file(big, config::kMaxDataFileBytes + 1);
  CHECK_THROWS_WITH(control::CsvReference::load(big),
                    "cannot read file '" + big + "': larger than 16777216 bytes");
}

TEST_CASE("data files: each key naming a file refuses a FIFO and a device with one line") {
  const std::string dir = scratch("keys");
  const std::string fifo = dir + "/fifo.csv";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  write_file(dir + "/ok.csv", kCsv);
  const std::string base = write_file(dir + "/site.yaml", "geofence: {enabled: true}\n");
  for (const std::string& file : {fifo, std::string("/dev/zero")}) {
    const std::string why =
        file == fifo ? "not a regular file (a FIFO)" : std::string("not a regular file");
    INFO(file);
    // quadtrackd (and quadtrack-replay): the main mission and a named one.
    const auto main_mission =
        config::load_layered(base, {"mission.type=csv", "mission.csv.file=" + file});
    CHECK(config_error_of([&] { (void)daemon::DaemonSettings::from_config(main_mission); }) ==
          "mission.csv.file: cannot read file '" + file + "': " + why);
    const auto named = config::load_layered(
        base, {"missions.replay.type=csv", "missions.replay.csv.file=" + file});
    CHECK(config_error_of([&] { (void)daemon::DaemonSettings::from_config(named); }) ==
          "missions.replay.csv.file: cannot read file '" + file + "': " + why);
    // quadtrack-sim run flies the mission in-process.
    CHECK(config_error_of([&] { (void)sim::FlightSimulator::from_config(main_mission); }) ==
          "mission.csv.file: cannot read file '" + file + "': " + why);
    // quadtrack-sim serve: a target on a CSV path.
    const auto target = config::load_layered(
        base, {"sim.target.enabled=true", "sim.target.path=csv", "sim.target.csv_file=" + file});
    CHECK(config_error_of([&] {
            (void)sim::TargetPath(sim::TargetPathSettings::from_config(target, "sim.target"));
          }) == "sim.target.csv_file: cannot read file '" + file + "': " + why);
  }
  // A relative name is taken from the folder of the config file, and read.
  const auto relative =
      config::load_layered(base, {"mission.type=csv", "mission.csv.file=ok.csv"});
  CHECK(daemon::DaemonSettings::from_config(relative).missions.front().name == "csv");
}
