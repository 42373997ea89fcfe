#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "control_test_support.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/control/flight_record.hpp"
#include "quadtrack/daemon/io/daemon_status.hpp"
#include "quadtrack/daemon/io/flight_log.hpp"
#include "support/allocation_counter.hpp"
#include "support/process.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using namespace std::chrono_literals;

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string field; std::getline(in, field, ',');) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

FlightLogRow row_at(TimePoint start, int i) {
  FlightLogRow row;
  row.record.tick = static_cast<std::uint64_t>(i);
  row.record.t = 0.01 * i;
  row.record.mission_t = 0.01 * i;
  row.record.reference.w << 0.1 * i, 0.2, 1.5, 0.0;
  row.record.x << 0.1 * i + 0.01, 0.19, 1.49, 0.0, 0.1, 0.0;
  row.record.u << 0.1, -0.1, 0.0, 0.0;
  row.record.d_m = 0.02;
  row.time = start + std::chrono::milliseconds(10 * i);
  set_text(row.state, "flying");
  row.pose_age_ms = 1.5;
  row.navdata_age_ms = 4.0;
  row.latency_us = 210.0 + i;
  row.jitter_us = 12.0;
  row.compute_us = 80.0;
  row.battery_pct = 90;
  return row;
}

FlightLogSettings settings_in(const std::string& dir) {
  FlightLogSettings s;
  s.flight_dir = dir;
  return s;
}

}  // namespace

TEST_CASE("flight_log: one CSV per flight with the flight-record columns first") {
  test::TempDir dir;
  const TimePoint start = Clock::now();
  std::string first_path;
  {
    FlightLog log(settings_in(dir.file("flights")));
    REQUIRE(log.enabled());
    CHECK(std::string(log.current_path()).empty());
    CHECK_FALSE(log.push(row_at(start, 0)));  // no flight yet: not logged, not dropped
    REQUIRE(log.begin_flight(start, "square"));
    for (int i = 0; i < 500; ++i) REQUIRE(log.push(row_at(start, i)));
    log.end_flight();
    CHECK_FALSE(log.push(row_at(start, 1)));
    REQUIRE(log.drain(10s));
    CHECK(log.rows() == 500);
    CHECK(log.dropped() == 0);
    first_path = log.current_path();
    REQUIRE(log.begin_flight(start + 10s, nullptr));
    REQUIRE(log.push(row_at(start + 10s, 0)));
  }  // the destructor ends the second flight and drains
  const std::string name = std::filesystem::path(first_path).filename().string();
  CHECK(name.rfind("flight-", 0) == 0);
  CHECK(name.find("-square.csv") != std::string::npos);

  const auto lines = lines_of(first_path);
  REQUIRE(lines.size() == 501);
  const std::string sim_header = control::flight_csv_header();
  CHECK(lines[0].rfind(sim_header + ",", 0) == 0);
  const auto header = split(lines[0]);
  for (const char* column : {"flight_s", "state", "pose_age_ms", "navdata_age_ms", "latency_us",
                             "jitter_us", "compute_us", "battery_pct"}) {
    CHECK(std::find(header.begin(), header.end(), column) != header.end());
  }
  const auto at = [&](const std::vector<std::string>& fields, const char* column) {
    const auto it = std::find(header.begin(), header.end(), column);
    return fields.at(static_cast<std::size_t>(it - header.begin()));
  };
  for (std::size_t i = 1; i < lines.size(); ++i) REQUIRE(split(lines[i]).size() == header.size());
  const auto row10 = split(lines[11]);
  CHECK(at(row10, "state") == "flying");
  CHECK(std::stod(at(row10, "flight_s")) == Approx(0.1));
  CHECK(std::stod(at(row10, "latency_us")) == Approx(220.0));
  CHECK(std::stod(at(row10, "w_x")) == Approx(1.0));
  CHECK(std::stod(at(row10, "d")) == Approx(0.02));

  // The second flight got its own file.
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.file("flights"))) {
    (void)entry;
    ++files;
  }
  CHECK(files == 2);

  // tools/plot_flight.py plots it unchanged.
  const std::string png = dir.file("flight.png");
  const auto plot = test::run_process(
      "/usr/bin/python3", {QUADTRACK_SOURCE_DIR "/tools/plot_flight.py", first_path, "-o", png},
      120s);
  INFO(plot.err);
  CHECK(plot.status.success());
  CHECK(std::filesystem::exists(png));
  CHECK(std::filesystem::file_size(png) > 1000);
}

TEST_CASE("flight_log: the size cap stops the file and counts the rows dropped") {
  test::TempDir dir;
  FlightLogSettings s = settings_in(dir.path());
  s.max_flight_log_mb = 0.01;  // 10485 bytes
  FlightLog log(s);
  const TimePoint start = Clock::now();
  REQUIRE(log.begin_flight(start, "cap"));
  for (int i = 0; i < 200; ++i) REQUIRE(log.push(row_at(start, i)));
  log.end_flight();
  REQUIRE(log.drain(10s));
  CHECK(log.rows() > 0);
  CHECK(log.rows() < 200);
  CHECK(log.rows() + log.dropped() == 200);
  CHECK(std::filesystem::file_size(log.current_path()) <= 10485);
  CHECK(lines_of(log.current_path()).size() == log.rows() + 1);
}

TEST_CASE("flight_log: a full ring drops rows - counts them and never blocks") {
  test::TempDir dir;
  FlightLogSettings s = settings_in(dir.path());
  s.ring_rows = 16;
  FlightLog log(s);
  const TimePoint start = Clock::now();
  REQUIRE(log.begin_flight(start, "burst"));
  const FlightLogRow row = row_at(start, 1);
  int refused = 0;
  const int kRows = 20000;
  for (int i = 0; i < kRows; ++i)
    if (!log.push(row)) ++refused;
  log.end_flight();  // room is reserved for it even now
  REQUIRE(log.drain(30s));
  INFO("refused " << refused);
  CHECK(log.dropped() == static_cast<std::uint64_t>(refused));
  CHECK(log.rows() == static_cast<std::uint64_t>(kRows - refused));
  CHECK(lines_of(log.current_path()).size() == log.rows() + 1);  // closed: every row is there
}

TEST_CASE("flight_log: push allocates nothing") {
  test::TempDir dir;
  FlightLog log(settings_in(dir.path()));
  const TimePoint start = Clock::now();
  REQUIRE(log.begin_flight(start, "alloc"));
  const FlightLogRow row = row_at(start, 3);
  // The producer's thread only: the writer thread formats and writes meanwhile.
  const long before = test::thread_allocation_count();
  for (int i = 0; i < 1000; ++i) log.push(row);
  log.flush();
  CHECK(test::thread_allocation_count() == before);
  log.end_flight();
}

TEST_CASE("flight_log: disabled without a directory - settings validated") {
  FlightLog off(FlightLogSettings{});
  CHECK_FALSE(off.enabled());
  CHECK_FALSE(off.begin_flight(Clock::now(), "x"));
  CHECK_FALSE(off.push(FlightLogRow{}));
  CHECK(std::string(off.current_path()).empty());

  const auto error_key = [](const std::string& yaml) {
    try {
      FlightLogSettings::from_config(config::Config::from_string(yaml));
    } catch (const config::ConfigError& e) {
      return e.key();
    }
    return std::string("no error");
  };
  CHECK(error_key("logging: {max_flight_log_mb: 0}") == "logging.max_flight_log_mb");
  CHECK(error_key("logging: {flight_log_ring_rows: 2}") == "logging.flight_log_ring_rows");
  CHECK(error_key("logging: {flight_dir: [a]}") == "logging.flight_dir");
  CHECK(error_key("logging: {flight_dir: /tmp/x}") == "no error");

  test::TempDir dir;
  { std::ofstream(dir.file("plain")) << "x"; }
  std::string error;
  CHECK_FALSE(FlightLog::prepare_dir(settings_in(dir.file("plain/sub")), error));
  CHECK(error.find("logging.flight_dir") != std::string::npos);
  CHECK(FlightLog::prepare_dir(settings_in(dir.file("new/dir")), error));
  CHECK(std::filesystem::is_directory(dir.file("new/dir")));
}
