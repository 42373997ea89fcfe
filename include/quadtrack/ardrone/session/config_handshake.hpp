// The CONFIG handshake of the session (docs/protocols/ardrone.md §3.6, §3.7): one key at a time,
// each sent as CONFIG_IDS + CONFIG in a datagram of its own; wait for navdata
// state bit 6 (ACK), send CTRL 5,0 until bit 6 clears, then the next key.
// Each step has a time-out; a key that is not acknowledged is resent
// `config_retries` times and then reported by name.
//
// What a (re)connect sends depends on the drone (HandshakeStart):
// general:navdata_demo goes first, so the drone leaves bootstrap as early as
// it can; it is sent only in bootstrap or when the drone's navdata mode
// differs. Sent before our ids are selected, a drone with another tool's
// session ignores it: then it gets one attempt there and its retries after
// the ids. In the air the flight-mode keys (control:outdoor,
// control:flight_without_shell select the limit set) are never sent, and a
// session that configured this drone before, found airborne and out of
// bootstrap, sends no ids and no limits again (none at all when the navdata
// mode is right: the link is ready at once).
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
  enum class Kind : std::uint8_t { kNavdataMode, kIds, kFlightMode, kLimit };
  const char* key = "";  // drone key, e.g. "control:altitude_max" (a string literal)
  ConfigValue value;
  Kind kind = Kind::kLimit;
};

// What the drone showed when the handshake (re)starts.
struct HandshakeStart {
  bool bootstrap = true;           // navdata bit 11: no navdata mode set since boot
  bool navdata_demo = true;        // navdata bit 10: the drone's current navdata mode
  bool airborne = false;           // flying: no flight-mode change
  bool configured_before = false;  // this session configured this drone, which did not restart
};

class ConfigHandshake {
 public:
  static constexpr std::size_t kMaxEntries = 12;

  // The keys of a full handshake: general:navdata_demo, the multi-config ids,
  // outdoor and hull (they select the drone's limit set), then the limits.
  explicit ConfigHandshake(const SessionSettings& settings);

  // Starts again with the keys `start` calls for (see the top of this file).
  void restart(const HandshakeStart& start);
  // One tick with the latest navdata state word. Appends CTRL 5,0 to `stream`
  // when an ACK must be cleared; writes CONFIG_IDS + CONFIG into `config` (an
  // empty batch) when a key is due.
  void update(TimePoint now, std::uint32_t drone_state, SequenceCounter& sequence, AtBatch& stream,
              AtBatch& config);

  bool done() const { return index_ >= plan_count_; }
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
  // The keys of this run, in order (entries by index).
  std::size_t planned_count() const { return plan_count_; }
  const ConfigEntry& planned(std::size_t i) const { return entries_[plan_[i]]; }
  std::size_t index() const { return index_; }

 private:
  enum class Phase : std::uint8_t { kStart, kPreClear, kWaitAck, kWaitClear };
  void add(const char* key, const ConfigValue& value, ConfigEntry::Kind kind);
  void plan(std::size_t entry);
  const ConfigEntry& current() const { return entries_[plan_[index_]]; }
  void fail_current();
  void next_entry();

  std::array<ConfigEntry, kMaxEntries> entries_{};
  std::size_t count_ = 0;
  std::array<std::uint8_t, kMaxEntries + 1> plan_{};  // +1: navdata_demo again after the ids
  std::size_t plan_count_ = 0;
  std::size_t index_ = 0;
  bool demo_before_ids_ = false;  // plan_[0] is navdata_demo ahead of the ids: one attempt
  Phase phase_ = Phase::kStart;
  TimePoint phase_start_{};
  int attempts_ = 0;
  const char* failed_key_ = nullptr;
  const char* new_failure_ = nullptr;
  std::uint64_t retries_ = 0;

  std::chrono::milliseconds ack_timeout_;
  int max_retries_;
  bool navdata_demo_;
  std::array<char, 9> session_id_{}, profile_id_{}, application_id_{};
};

}  // namespace quadtrack::ardrone
