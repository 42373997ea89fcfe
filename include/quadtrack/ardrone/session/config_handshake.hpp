// The CONFIG handshake of the session (docs/protocols/ardrone.md §3.6, §3.7): one key at a time,
// each sent as CONFIG_IDS + CONFIG in a datagram of its own; wait for navdata
// state bit 6 (ACK), send CTRL 5,0 until bit 6 clears, then the next key.
// Each step has a time-out; a key that is not acknowledged is resent
// `config_retries` times and then reported by name.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "quadtrack/ardrone/at_encoder.hpp"
#include "quadtrack/ardrone/session/sequence_counter.hpp"
#include "quadtrack/ardrone/session/session_settings.hpp"
#include "quadtrack/ardrone/session/session_status.hpp"

namespace quadtrack::ardrone {

struct ConfigEntry {
  const char* key = "";  // drone key, e.g. "control:altitude_max" (a string literal)
  ConfigValue value;
};

class ConfigHandshake {
 public:
  static constexpr std::size_t kMaxEntries = 12;

  // The keys of a (re)connect: the multi-config ids, general:navdata_demo,
  // outdoor and hull first (they select the drone's limit set), then the limits.
  explicit ConfigHandshake(const SessionSettings& settings);

  // Starts again from the first key.
  void restart();
  // One tick with the latest navdata state word. Appends CTRL 5,0 to `stream`
  // when an ACK must be cleared; writes CONFIG_IDS + CONFIG into `config` (an
  // empty batch) when a key is due.
  void update(TimePoint now, std::uint32_t drone_state, SequenceCounter& sequence, AtBatch& stream,
              AtBatch& config);

  bool done() const { return index_ >= count_; }
  // The first key that was not acknowledged in this run (nullptr if none).
  const char* failed_key() const { return failed_key_; }
  // The key that failed during the last update() (reported once), or nullptr.
  const char* take_new_failure() {
    const char* key = new_failure_;
    new_failure_ = nullptr;
    return key;
  }
  std::uint64_t retries() const { return retries_; }
  std::size_t entry_count() const { return count_; }
  const ConfigEntry& entry(std::size_t i) const { return entries_[i]; }
  std::size_t index() const { return index_; }

 private:
  enum class Phase : std::uint8_t { kStart, kPreClear, kWaitAck, kWaitClear };
  void add(const char* key, const ConfigValue& value);
  void fail_current();
  void next_entry();

  std::array<ConfigEntry, kMaxEntries> entries_{};
  std::size_t count_ = 0;
  std::size_t index_ = 0;
  Phase phase_ = Phase::kStart;
  TimePoint phase_start_{};
  int attempts_ = 0;
  const char* failed_key_ = nullptr;
  const char* new_failure_ = nullptr;
  std::uint64_t retries_ = 0;

  std::chrono::milliseconds ack_timeout_;
  int max_retries_;
  std::array<char, 9> session_id_{}, profile_id_{}, application_id_{};
};

}  // namespace quadtrack::ardrone
