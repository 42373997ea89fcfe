// The daemon's flight log: one CSV per flight in logging.flight_dir, named
// flight-YYYYMMDD-HHMMSS[-NAME].csv (UTC, at begin_flight), written by a
// writer thread from a bounded ring that the flight thread fills without
// blocking. Columns: control/flight_record.hpp's (what `quadtrack-sim run
// --out` writes, same formatter, so tools/plot_flight.py plots both), then
// flight_s, state, pose_age_ms, navdata_age_ms, latency_us, jitter_us,
// compute_us, battery_pct.
//
// Wiring (daemon-core): construct at start-up (allocates the ring, starts the
// writer; call prepare_dir() first to fail early on an unwritable directory),
// then on the flight thread: begin_flight() at take-off, push() every tick,
// end_flight() on landing, failsafe landing and exit (flush() for a flush
// without closing). Rows the ring cannot take, or past the size cap, are
// dropped and counted; push() never blocks.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "quadtrack/common/clock.hpp"
#include "quadtrack/common/latest_value.hpp"
#include "quadtrack/control/controller.hpp"
#include "quadtrack/daemon/io/daemon_io_schema.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::daemon {

struct FlightLogSettings {
  // Defaults and ranges: daemon/io/daemon_io_schema.hpp.
  std::string flight_dir{kFlightLogSchema.text("flight_dir")};              // "" = no flight log
  double max_flight_log_mb = kFlightLogSchema.number("max_flight_log_mb");  // per flight file
  int ring_rows = kFlightLogSchema.integer("flight_log_ring_rows");         // rows in flight

  // Reads and validates logging.flight_dir, logging.max_flight_log_mb and
  // logging.flight_log_ring_rows; throws config::ConfigError naming the key.
  static FlightLogSettings from_config(const config::Config& config);
};

struct FlightLogRow {
  control::ControllerOutput record;  // the flight_record.hpp columns
  TimePoint time{};                  // when this tick ran (flight_s = time - begin_flight's t)
  char state[24] = {};               // supervisor state
  double pose_age_ms = 0;
  double navdata_age_ms = 0;
  double latency_us = 0;  // pose receive -> command sent, for this tick's pose (NaN if none)
  double jitter_us = 0;   // |tick interval - nominal period|
  double compute_us = 0;  // this tick's work
  double battery_pct = 0;
};

// The header line (no newline) and one row (no newline, at most
// kFlightLogRowMax bytes) of the flight log; allocates nothing.
const char* flight_log_header();
inline constexpr std::size_t kFlightLogRowMax = 1536;
std::size_t format_flight_log_row(const FlightLogRow& row, TimePoint flight_start, char* buffer,
                                  std::size_t size);

class FlightLog {
 public:
  explicit FlightLog(const FlightLogSettings& settings);
  ~FlightLog();  // ends the open flight (flushes) and stops the writer after it drained
  FlightLog(const FlightLog&) = delete;
  FlightLog& operator=(const FlightLog&) = delete;

  // Start-up check: creates flight_dir if needed and tests that a file can be
  // written there; false with `error` set (naming the directory) otherwise.
  static bool prepare_dir(const FlightLogSettings& settings, std::string& error);

  bool enabled() const noexcept { return enabled_; }

  // Flight thread. begin_flight opens the next file (the writer does the I/O;
  // a flight still open is ended first); `name` (a mission name, may be null)
  // goes into the file name. False if disabled or the ring is full.
  bool begin_flight(TimePoint t, const char* name) noexcept;
  bool push(const FlightLogRow& row) noexcept;  // false = not logged (dropped, or no flight)
  void end_flight() noexcept;                   // flush and close
  void flush() noexcept;                        // flush, keep the file open

  // Any thread.
  std::uint64_t dropped() const noexcept;  // ring full or over the size cap
  std::uint64_t rows() const noexcept;     // rows written
  std::uint64_t open_failures() const noexcept;
  // The current (or last) file, "" before the first flight. Lock-free; the
  // text is the calling thread's copy, valid until its next call.
  const char* current_path() const noexcept;
  // Waits (bounded) until the writer has handled everything pushed so far; for tests and exit.
  bool drain(std::chrono::milliseconds timeout) const;

 private:
  class Writer;

  bool enabled_ = false;
  bool in_flight_ = false;  // flight thread's view
  std::unique_ptr<Writer> writer_;
};

}  // namespace quadtrack::daemon
