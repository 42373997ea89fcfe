// The accelerated soak: quadtrackd on a virtual clock (replay/virtual_flight.hpp:
// the real FlightLoop and SessionCore against the real FakeDrone) flies the
// square without end for 30 simulated minutes in a few seconds. After the
// warm-up nothing the daemon does per tick may allocate (counted around its
// own work only, not the simulated drone's), and the process's memory must
// not grow. tools/soak is the same soak with the real processes, in real time.
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <vector>

#include "quadtrack/replay/virtual_flight.hpp"
#include "replay/replay_support.hpp"
#include "support/allocation_counter.hpp"
#include "support/sanitizer.hpp"

using namespace quadtrack;

namespace {

long rss_kib() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return -1;
  long kib = -1;
  char line[256];
  while (std::fgets(line, sizeof line, f) != nullptr)
    if (std::strncmp(line, "VmRSS:", 6) == 0) kib = std::atol(line + 6);
  std::fclose(f);
  return kib;
}

// Counts allocations inside the daemon's work after the warm-up, and samples
// RSS once a simulated minute.
class Watch final : public replay::DaemonWorkObserver {
 public:
  Watch(TimePoint warm_at, TimePoint t0) : warm_at_(warm_at), next_sample_(t0) { rss_.reserve(64); }
  void begin(TimePoint t) noexcept override {
    if (t >= next_sample_) {
      rss_.push_back(rss_kib());
      next_sample_ += std::chrono::seconds(60);
    }
    counting_ = t >= warm_at_;
    start_ = test::thread_allocation_count();
  }
  void end(TimePoint) noexcept override {
    if (!counting_) return;
    allocations += test::thread_allocation_count() - start_;
    ++pieces;
  }
  long allocations = 0;
  std::uint64_t pieces = 0;
  const std::vector<long>& rss() const { return rss_; }

 private:
  TimePoint warm_at_, next_sample_;
  bool counting_ = false;
  long start_ = 0;
  std::vector<long> rss_;
};

class NullTap final : public DatagramTap {
 public:
  void on_datagram(const TapRecord&) noexcept override { ++records; }
  std::uint64_t records = 0;
};

}  // namespace

TEST_CASE(
    "virtual soak: 30 simulated minutes (5 under ASan) - no allocation per tick after warm-up - "
    "flat memory") {
  const auto config = test::square_config({"mission.square.laps=0",  // without end
                                           "sim.drone.battery_drain_pct_per_min=0"});
  // The virtual daemon's clock starts at 1000 s (virtual_flight.cpp).
  const TimePoint t0 = TimePoint{} + std::chrono::seconds(1000);
  // Under ASan the run is for memory errors, which a lap shows as well as 180 laps,
  // and its RSS is not judged (below): 5 minutes, not 150 s of CI time for 30.
  const double minutes = test::kUnderAsan ? 5 : 30;
  Watch watch(t0 + std::chrono::seconds(60), t0);
  replay::VirtualFlightSettings s;
  s.duration_s = minutes * 60;
  s.pose_gap_every = 997;  // a gap now and then: deadline ticks too
  s.observer = &watch;
  NullTap tap;
  const auto wall0 = std::chrono::steady_clock::now();
  const replay::VirtualFlightResult r = replay::run_virtual_flight(config, s, tap);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::printf(
      "virtual soak: %.0f simulated minutes in %.1f s wall (%.0fx): %llu ticks, %llu on "
      "the mission, %llu pieces of daemon work counted, %ld allocations; RSS",
      minutes, wall_s, minutes * 60 / wall_s, static_cast<unsigned long long>(r.ticks),
      static_cast<unsigned long long>(r.mission_ticks),
      static_cast<unsigned long long>(watch.pieces), watch.allocations);
  for (long kib : watch.rss()) std::printf(" %ld", kib);
  std::printf(" KiB (once a minute)\n");

  // 100 Hz for 30 minutes, nearly all of it on the mission.
  CHECK(r.ticks >= static_cast<std::uint64_t>(minutes * 60 * 100 * 0.99));
  CHECK(r.mission_ticks >= static_cast<std::uint64_t>((minutes - 1) * 60 * 100 * 0.99));
  CHECK(watch.pieces > r.ticks);
  CHECK(watch.allocations == 0);
  const auto& rss = watch.rss();
  REQUIRE(rss.size() >= static_cast<std::size_t>(minutes));
  REQUIRE(rss.front() > 0);
  // After the first two minutes: within 256 KiB (64 pages), and the last
  // sample not above the one at minute 15 by more than that.
  long lo = rss[2], hi = rss[2];
  for (std::size_t i = 2; i < rss.size(); ++i) {
    lo = std::min(lo, rss[i]);
    hi = std::max(hi, rss[i]);
  }
  INFO("RSS after 2 min: " << lo << " .. " << hi << " KiB");
  if (test::kUnderAsan) {
    // ASan keeps freed memory in its quarantine (up to 256 MB), so the RSS of an
    // ASan build grows with whatever the simulated drone frees: not a figure of
    // the daemon. The allocation count above is the check there.
    WARN("ASan build: RSS not judged (quarantine); " << lo << " .. " << hi << " KiB");
  } else {
    CHECK(hi - lo <= 256);
    CHECK(rss.back() - rss[rss.size() / 2] <= 256);
  }
}
