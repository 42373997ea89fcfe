// The replay against the daemon on a virtual clock (replay/virtual_flight.hpp):
// a capture the daemon's own recorder wrote of a square flown with autostart
// must replay to exactly the commands that were sent, the same way every
// time and in every link layer; a changed gain must show at once.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "replay_support.hpp"

using namespace quadtrack;
using namespace quadtrack::test;

namespace {

replay::VirtualFlightSettings rough_flight() {
  replay::VirtualFlightSettings s;
  s.duration_s = 25;
  s.pose_gap_every = 97;      // 30 ms without a pose now and then: deadline ticks
  s.slow_handler_every = 13;  // and a handler that makes navdata wait
  return s;
}

struct Recorded {
  ~Recorded() { std::filesystem::remove_all(dir); }
  std::string dir = temp_dir();
  std::string pcap = dir + "/flight.pcap";
  replay::VirtualFlightResult flight;
};

const Recorded& recorded_square() {
  static const Recorded r = [] {
    Recorded out;
    out.flight = replay::record_virtual_flight(square_config(), rough_flight(), out.pcap);
    return out;
  }();
  return r;
}

void check_exact(const ReplayResult& r, const replay::VirtualFlightResult& flight) {
  REQUIRE(r.opened);
  CHECK(r.read_error.empty());
  CHECK(r.counters.ticks == flight.ticks);
  CHECK(r.counters.pose_ticks == flight.pose_ticks);
  CHECK(r.counters.deadline_ticks == flight.deadline_ticks);
  CHECK(r.counters.sends == flight.sends);
  CHECK(r.counters.sends_missing == 0);
  CHECK(r.diff.compared == flight.sends);
  CHECK(r.diff.flag_mismatches == 0);
  for (std::size_t i = 0; i < 4; ++i) {
    INFO("axis " << replay::kPcmdAxes[i]);
    CHECK(r.diff.max_abs[i] == 0.0);
  }
}

}  // namespace

TEST_CASE("a virtual daemon's capture replays to the very commands it sent") {
  const Recorded& rec = recorded_square();
  INFO("ticks " << rec.flight.ticks << " deadline " << rec.flight.deadline_ticks << " sends "
                << rec.flight.sends << " mission " << rec.flight.mission_ticks);
  // It flew: took off, flew the mission (800 ticks), landed; and poses were lost.
  REQUIRE(rec.flight.landed_after_flight);
  REQUIRE(rec.flight.mission_ticks >= 790);
  REQUIRE(rec.flight.deadline_ticks > 10);
  const ReplayResult r = replay_file(square_config(), rec.pcap);
  check_exact(r, rec.flight);
  CHECK(r.diff.compared > 800);    // the hold and the 8 s square under command
  CHECK(r.moving_recorded > 800);  // motion commands, not only hover, were compared
  CHECK(r.counters.navdata == rec.flight.navdata);
}

TEST_CASE("two replays of a capture write byte-identical flight CSVs") {
  const Recorded& rec = recorded_square();
  const ReplayResult a = replay_file(square_config(), rec.pcap);
  const ReplayResult b = replay_file(square_config(), rec.pcap);
  REQUIRE(!a.csv.empty());
  CHECK(a.csv == b.csv);
  // The daemon's flight-log columns, a row per airborne tick.
  CHECK(a.csv.rfind(std::string(daemon::flight_log_header()) + "\n", 0) == 0);
  const auto rows = std::count(a.csv.begin(), a.csv.end(), '\n') - 1;
  CHECK(static_cast<std::uint64_t>(rows) == a.counters.airborne_ticks);
  CHECK(rows > 1000);
}

TEST_CASE("a changed gain shows in the diff at once") {
  const Recorded& rec = recorded_square();
  const ReplayResult r =
      replay_file(square_config({"control.tpc.x.kp=1.0", "control.tpc.y.kp=1.5"}), rec.pcap);
  REQUIRE(r.diff.compared > 800);
  double largest = 0;
  for (const double d : r.diff.max_abs) largest = std::max(largest, d);
  CHECK(largest > 1e-3);
}

TEST_CASE("the diff sees a change in yaw alone - and in each axis when all four move (issue 25)") {
  // The recorded commands moved, the replay's not: the diff must see every
  // axis that moved, and only those. A diff that compared roll, pitch and gaz
  // only would report the yaw-only capture as identical.
  const Recorded& rec = recorded_square();
  const std::string yaw_only = rec.dir + "/yaw-only.pcap";
  REQUIRE(shift_pcmds(rec.pcap, yaw_only, {0.0f, 0.0f, 0.0f, 0.05f}) > 800);
  const ReplayResult y = replay_file(square_config(), yaw_only);
  REQUIRE(y.diff.compared > 800);
  CHECK(y.diff.flag_mismatches == 0);
  CHECK(y.diff.max_abs[3] == Approx(0.05).epsilon(1e-3));  // yaw
  for (std::size_t i = 0; i < 3; ++i) {
    INFO("axis " << replay::kPcmdAxes[i]);
    CHECK(y.diff.max_abs[i] == 0.0);
  }

  const std::string all = rec.dir + "/all-axes.pcap";
  const std::array<float, 4> delta = {0.01f, -0.02f, 0.03f, -0.04f};
  REQUIRE(shift_pcmds(rec.pcap, all, delta) > 800);
  const ReplayResult a = replay_file(square_config(), all);
  REQUIRE(a.diff.compared > 800);
  for (std::size_t i = 0; i < 4; ++i) {
    INFO("axis " << replay::kPcmdAxes[i]);
    CHECK(a.diff.max_abs[i] == Approx(std::abs(delta[i])).epsilon(1e-3));
    // Every moving command moved by delta, the hover ones not at all.
    const double moving = static_cast<double>(a.moving_recorded) / a.diff.compared;
    const double rms = std::sqrt(a.diff.sum_sq[i] / static_cast<double>(a.diff.compared));
    CHECK(rms == Approx(std::abs(delta[i]) * std::sqrt(moving)).epsilon(1e-3));
  }
}

TEST_CASE("the capture re-framed as tcpdump writes it replays the same") {
  const Recorded& rec = recorded_square();
  const ReplayResult cooked = replay_file(square_config(), rec.pcap);
  for (const int link : {DLT_EN10MB, DLT_LINUX_SLL2, DLT_NULL, DLT_RAW}) {
    INFO("link type " << link);
    const std::string out = rec.dir + "/reframed-" + std::to_string(link) + ".pcap";
    REQUIRE(reframe(rec.pcap, out, link));
    const ReplayResult r = replay_file(square_config(), out);
    check_exact(r, rec.flight);
    CHECK(r.csv == cooked.csv);
  }
}

TEST_CASE("a capture with no deadline ticks or slow handlers is exact too") {
  const std::string dir = temp_dir();
  struct Cleanup {
    std::string dir;
    ~Cleanup() { std::filesystem::remove_all(dir); }
  } cleanup{dir};
  replay::VirtualFlightSettings s;
  s.duration_s = 15;
  const auto flight = replay::record_virtual_flight(square_config(), s, dir + "/smooth.pcap");
  CHECK(flight.deadline_ticks == 0);
  const ReplayResult r = replay_file(square_config(), dir + "/smooth.pcap");
  check_exact(r, flight);
  CHECK(r.moving_recorded > 500);
}
