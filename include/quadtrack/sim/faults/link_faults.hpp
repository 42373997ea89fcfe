// Faults on one simulated network link (the AT commands, the navdata or the
// mocap reports): random and burst loss, added latency with jitter,
// reordering, duplication and corrupted bytes. Every draw comes from one
// seeded generator and every time from the caller, so a run is reproducible
// and the tests run on a virtual clock. Pure: an endpoint hands each datagram
// to submit() and sends what pop_due() gives back (faulty_channel.hpp does
// that on an asio timer).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "quadtrack/common/clock.hpp"
#include "quadtrack/sim/faults/sim_faults_schema.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::sim {

// A reproducible seed for one of several generators derived from one seed.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream);
// A uniform number in [0, 1) from a splitmix64 state (the same on every platform).
double uniform01(std::uint64_t& state);

struct LinkFaultSettings {
  // [0, 1]; each datagram is lost with this probability
  double loss_probability = kLinkFaultSchema.number("loss_probability");
  // [0, 1]; per datagram: chance that a burst of losses starts
  double burst_probability = kLinkFaultSchema.number("burst_probability");
  // datagrams, [1, 100000]; consecutive datagrams a burst loses
  int burst_length = kLinkFaultSchema.integer("burst_length");
  double latency_ms = kLinkFaultSchema.number("latency_ms");  // ms, [0, 10000]; added one-way delay
  // ms, [0, latency_ms]; the delay varies uniformly within latency_ms +- jitter_ms.
  // Jitter keeps the order (a datagram never overtakes an earlier one), as a queue does.
  double jitter_ms = kLinkFaultSchema.number("jitter_ms");
  // [0, 1]; a datagram is held back reorder_ms more...
  double reorder_probability = kLinkFaultSchema.number("reorder_probability");
  // ms, [0, 10000]; ...so that later ones overtake it
  double reorder_ms = kLinkFaultSchema.number("reorder_ms");
  // [0, 1]; the datagram is delivered twice
  double duplicate_probability = kLinkFaultSchema.number("duplicate_probability");
  // [0, 1]; corrupt_bytes of it are altered
  double corrupt_probability = kLinkFaultSchema.number("corrupt_probability");
  // [1, 64]; bytes altered (distinct, each XOR a non-zero value)
  int corrupt_bytes = kLinkFaultSchema.integer("corrupt_bytes");
  // When (FaultSchedule::link_active): at_s < 0 from start-up to the end; else
  // from at_s after the first take-off, for duration_s (0 = to the end).
  double at_s = kLinkFaultSchema.number("at_s");
  double duration_s = kLinkFaultSchema.number("duration_s");

  bool any() const;  // some fault has a non-zero probability or delay
  // Reads `<prefix>.loss_probability` ... (prefix e.g. "sim.faults.at").
  static LinkFaultSettings from_config(const config::Config& config, const std::string& prefix);
};

struct LinkFaultCounters {
  std::uint64_t datagrams = 0;   // handed to the link
  std::uint64_t delivered = 0;   // came out (duplicates included)
  std::uint64_t lost = 0;        // random loss
  std::uint64_t burst_lost = 0;  // lost in bursts
  std::uint64_t bursts = 0;
  std::uint64_t delayed = 0;     // given a delay > 0
  std::uint64_t reordered = 0;   // held back
  std::uint64_t duplicated = 0;  // extra copies
  std::uint64_t corrupted = 0;
  std::uint64_t overflow = 0;  // dropped: more than kCapacity datagrams in flight
};

class LinkFaults {
 public:
  static constexpr std::size_t kCapacity = 4096;  // datagrams in flight

  struct Datagram {
    std::span<const std::uint8_t> bytes;  // valid until the next call
    std::uint32_t tag = 0;                // what the caller passed to submit (e.g. a destination)
    TimePoint due{};
  };

  LinkFaults(const LinkFaultSettings& settings, std::uint64_t seed);

  // Inactive: datagrams pass unchanged and undelayed (behind any still in flight).
  void set_active(bool active) { active_ = active; }
  bool active() const { return active_; }

  // One datagram handed to the link at `now`.
  void submit(std::span<const std::uint8_t> datagram, TimePoint now, std::uint32_t tag = 0);
  // The next datagram due at or before `now`, in delivery order.
  std::optional<Datagram> pop_due(TimePoint now);
  // When the next datagram is due (nullopt: none in flight).
  std::optional<TimePoint> next_due() const;
  std::size_t in_flight() const { return queue_.size(); }

  const LinkFaultCounters& counters() const { return counters_; }
  const LinkFaultSettings& settings() const { return settings_; }

 private:
  struct Pending {
    TimePoint due{};
    std::uint64_t order = 0;  // ties in `due` leave in submission order
    std::uint32_t tag = 0;
    std::vector<std::uint8_t> bytes;
  };

  double uniform() { return uniform01(state_); }
  bool lose();
  void enqueue(std::span<const std::uint8_t> bytes, TimePoint due, std::uint32_t tag);

  LinkFaultSettings settings_;
  std::uint64_t state_;  // splitmix64: the same numbers on every platform
  bool active_ = true;
  int burst_left_ = 0;
  TimePoint last_due_{};  // the latest in-order delivery time so far (jitter keeps order)
  std::uint64_t order_ = 0;
  std::vector<Pending> queue_;         // a min-heap on (due, order)
  std::vector<std::uint8_t> current_;  // what pop_due() returned last
  std::vector<std::uint8_t> scratch_;  // a corrupted copy
  LinkFaultCounters counters_;
};

}  // namespace quadtrack::sim
