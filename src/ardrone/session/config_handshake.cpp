#include "quadtrack/ardrone/session/config_handshake.hpp"

#include <cmath>
#include <string_view>

#include "quadtrack/ardrone/navdata_state.hpp"

namespace quadtrack::ardrone {
namespace {

void copy_id(const std::string& id, std::array<char, 9>& out) {
  out.fill('\0');
  for (std::size_t i = 0; i < 8 && i < id.size(); ++i) out[i] = id[i];
}

std::string_view view(const std::array<char, 9>& id) { return {id.data(), 8}; }

}  // namespace

ConfigHandshake::ConfigHandshake(const SessionSettings& s)
    : ack_timeout_(s.config_ack_timeout_ms), max_retries_(s.config_retries) {
  copy_id(s.session_id, session_id_);
  copy_id(s.profile_id, profile_id_);
  copy_id(s.application_id, application_id_);
  // Selecting (creating) our ids first: every later CONFIG then carries them.
  add("custom:session_id", ConfigValue::text(view(session_id_)));
  add("custom:profile_id", ConfigValue::text(view(profile_id_)));
  add("custom:application_id", ConfigValue::text(view(application_id_)));
  add("general:navdata_demo", ConfigValue::boolean(s.navdata_demo));
  add("control:outdoor", ConfigValue::boolean(s.limits.outdoor));
  add("control:flight_without_shell", ConfigValue::boolean(s.limits.flight_without_shell));
  add("control:euler_angle_max", ConfigValue::real(s.limits.euler_angle_max));
  add("control:control_vz_max",
      ConfigValue::integer(std::lround(s.limits.control_vz_max * 1000.0)));
  add("control:control_yaw", ConfigValue::real(s.limits.control_yaw));
  add("control:altitude_max", ConfigValue::integer(std::lround(s.limits.altitude_max * 1000.0)));
}

void ConfigHandshake::add(const char* key, const ConfigValue& value) {
  entries_[count_++] = ConfigEntry{key, value};
}

void ConfigHandshake::restart() {
  index_ = 0;
  phase_ = Phase::kStart;
  attempts_ = 0;
  failed_key_ = nullptr;
  new_failure_ = nullptr;
}

void ConfigHandshake::next_entry() {
  ++index_;
  phase_ = Phase::kStart;
  attempts_ = 0;
}

void ConfigHandshake::fail_current() {
  if (failed_key_ == nullptr) failed_key_ = entries_[index_].key;
  new_failure_ = entries_[index_].key;
  next_entry();
}

void ConfigHandshake::update(TimePoint now, std::uint32_t drone_state, SequenceCounter& sequence,
                             AtBatch& stream, AtBatch& config) {
  if (done()) return;
  const bool ack = state_bits::has(drone_state, state_bits::kCommandAck);
  const bool timed_out = now - phase_start_ > ack_timeout_;
  const auto send_ack_reset = [&] {
    sequence.append([&](std::uint32_t seq) { return stream.ctrl(seq, CtrlMode::kAck); });
  };

  switch (phase_) {
    case Phase::kStart:
      if (ack) {  // an ACK left set (by us or another client) would hide ours
        send_ack_reset();
        phase_ = Phase::kPreClear;
        phase_start_ = now;
        return;
      }
      {
        const ConfigEntry& e = entries_[index_];
        const bool written = sequence.append([&](std::uint32_t seq) {
          return config.config_ids(seq, view(session_id_), view(profile_id_),
                                   view(application_id_));
        }) && sequence.append([&](std::uint32_t seq) {
          return config.config(seq, e.key, e.value);
        });
        if (!written) {  // not encodable: cannot happen with validated settings
          config.clear();
          fail_current();
          return;
        }
      }
      ++attempts_;
      phase_ = Phase::kWaitAck;
      phase_start_ = now;
      return;
    case Phase::kPreClear:
      if (!ack) {
        phase_ = Phase::kStart;
        update(now, drone_state, sequence, stream, config);
      } else if (timed_out) {
        fail_current();
      } else {
        send_ack_reset();
      }
      return;
    case Phase::kWaitAck:
      if (ack) {
        send_ack_reset();
        phase_ = Phase::kWaitClear;
        phase_start_ = now;
      } else if (timed_out) {
        if (attempts_ <= max_retries_) {
          ++retries_;
          phase_ = Phase::kStart;
          update(now, drone_state, sequence, stream, config);
        } else {
          fail_current();
        }
      }
      return;
    case Phase::kWaitClear:
      if (!ack) {
        next_entry();
        update(now, drone_state, sequence, stream, config);
      } else if (timed_out) {
        fail_current();
      } else {
        send_ack_reset();
      }
      return;
  }
}

}  // namespace quadtrack::ardrone
