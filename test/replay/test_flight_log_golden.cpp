// The flight a virtual daemon flies (replay/virtual_flight.hpp: the square
// with autostart, lost poses and slow handlers) against what the tree flew
// before the flight core was made one (issue 21): the same datagrams in the
// same order at the same virtual times (a digest of every tap record), and,
// replayed, the same flight log to the byte (the daemon's columns; compute_us
// and solve_us are NaN there, the only ones that depend on the machine).
// The files under test/data/replay/ were written by the tree at 3fe07dd;
// QUADTRACK_WRITE_GOLDEN=1 rewrites them (and fails, so that it is never
// the way a run goes green).
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "replay_support.hpp"

using namespace quadtrack;
using namespace quadtrack::test;

namespace {

const std::string kLogPath = QUADTRACK_DATA_DIR "/replay/square_flight_log.csv";
const std::string kTapPath = QUADTRACK_DATA_DIR "/replay/square_flight_tap.txt";

replay::VirtualFlightSettings golden_flight() {
  replay::VirtualFlightSettings s;
  s.duration_s = 25;
  s.pose_gap_every = 97;      // deadline ticks
  s.slow_handler_every = 13;  // navdata that waits for a handler
  return s;
}

// FNV-1a over each record's direction, transport, endpoints, time and bytes.
class DigestTap final : public DatagramTap {
 public:
  void on_datagram(const TapRecord& r) noexcept override {
    ++records_;
    add(static_cast<std::uint64_t>(r.direction));
    add(static_cast<std::uint64_t>(r.transport));
    add(r.source.address);
    add(r.source.port);
    add(r.destination.address);
    add(r.destination.port);
    add(static_cast<std::uint64_t>(r.time.time_since_epoch().count()));
    for (const std::uint8_t b : r.payload) byte(b);
  }
  std::string text() const {
    std::ostringstream s;
    s << "records " << records_ << "\nfnv1a64 " << std::hex << hash_ << "\n";
    return s.str();
  }

 private:
  void byte(std::uint8_t b) {
    hash_ ^= b;
    hash_ *= 0x100000001b3ull;
  }
  void add(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) byte(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::uint64_t records_ = 0;
  std::uint64_t hash_ = 0xcbf29ce484222325ull;
};

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool write_golden() {
  const char* v = std::getenv("QUADTRACK_WRITE_GOLDEN");
  return v != nullptr && std::string(v) == "1";
}

}  // namespace

TEST_CASE("the virtual daemon flies the stored flight: datagrams and flight log to the byte") {
  DigestTap digest;
  const auto flight = replay::run_virtual_flight(square_config(), golden_flight(), digest);
  REQUIRE(flight.landed_after_flight);
  REQUIRE(flight.deadline_ticks > 5);

  const std::string dir = temp_dir();
  struct Cleanup {
    std::string dir;
    ~Cleanup() { std::filesystem::remove_all(dir); }
  } cleanup{dir};
  replay::record_virtual_flight(square_config(), golden_flight(), dir + "/flight.pcap");
  const ReplayResult r = replay_file(square_config(), dir + "/flight.pcap");
  REQUIRE(r.opened);
  REQUIRE(r.counters.airborne_ticks > 1000);

  if (write_golden()) {
    std::ofstream(kLogPath, std::ios::binary) << r.csv;
    std::ofstream(kTapPath, std::ios::binary) << digest.text();
    FAIL("QUADTRACK_WRITE_GOLDEN=1: wrote " << kLogPath << " and " << kTapPath);
  }
  CHECK(digest.text() == read_text(kTapPath));
  const std::string stored = read_text(kLogPath);
  REQUIRE(!stored.empty());
  // The first line that differs, not the whole file (a thousand rows).
  std::istringstream a(r.csv), b(stored);
  std::string line_a, line_b;
  int line = 0;
  bool more_a = true, more_b = true;
  while ((more_a = static_cast<bool>(std::getline(a, line_a))) |
         (more_b = static_cast<bool>(std::getline(b, line_b)))) {
    ++line;
    if (!more_a || !more_b || line_a != line_b) break;
  }
  INFO("line " << line << "\nflown:  " << (more_a ? line_a : "(end)")
               << "\nstored: " << (more_b ? line_b : "(end)"));
  CHECK(r.csv.size() == stored.size());
  CHECK((r.csv == stored));
}
