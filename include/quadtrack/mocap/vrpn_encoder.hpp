// What one side sends on one VRPN link: its own names (ids 0, 1, 2... in
// registration order) and one seqno counter per channel. Writes into a
// caller-owned MessageWriter (a TCP write buffer or one datagram); never
// allocates after construction. Used by the simulator's server (reports,
// descriptions, pongs) and by the client (UDP description, pings).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "quadtrack/mocap/vrpn_message.hpp"
#include "quadtrack/mocap/vrpn_names.hpp"
#include "quadtrack/mocap/vrpn_tracker.hpp"

namespace quadtrack::mocap::vrpn {

class LinkEncoder {
 public:
  explicit LinkEncoder(std::int32_t max_ids = NameTable::kDefaultCapacity);

  // Registers a local name (returns the existing id if already registered;
  // nullopt if the table is full or the name is empty / too long). Describe
  // it to the peer with write_descriptions() or write_*_description().
  std::optional<std::int32_t> add_sender(std::string_view name);
  std::optional<std::int32_t> add_type(std::string_view name);
  const NameTable& senders() const { return senders_; }
  const NameTable& types() const { return types_; }

  // A new link: both seqno counters restart at 0 (names are kept).
  void reset_sequence() { seqno_ = {0, 0}; }
  std::uint32_t next_seqno(Channel channel) const { return seqno_[index(channel)]; }

  // Each call appends one message and consumes one seqno of its channel;
  // false means it did not fit in `writer` (nothing written, no seqno used).
  // Descriptions always go over TCP.
  bool write_sender_description(MessageWriter& writer, const TimeValue& time, std::int32_t id);
  bool write_type_description(MessageWriter& writer, const TimeValue& time, std::int32_t id);
  // Every sender, then every type, as the reference does after the cookie.
  // All-or-nothing: false (nothing written) if they do not all fit.
  bool write_descriptions(MessageWriter& writer, const TimeValue& time);
  bool write_udp_description(MessageWriter& writer, const TimeValue& time, std::uint16_t port,
                             std::string_view host);

  bool write_pos_quat(MessageWriter& writer, Channel channel, const TimeValue& time,
                      std::int32_t sender, std::int32_t type, const PosQuat& report);
  bool write_velocity(MessageWriter& writer, Channel channel, const TimeValue& time,
                      std::int32_t sender, std::int32_t type, const Velocity& report);
  bool write_acceleration(MessageWriter& writer, Channel channel, const TimeValue& time,
                          std::int32_t sender, std::int32_t type, const Acceleration& report);
  // Any user message, e.g. a ping or pong (empty payload), over TCP.
  bool write_user(MessageWriter& writer, Channel channel, const TimeValue& time,
                  std::int32_t sender, std::int32_t type, std::span<const std::uint8_t> payload);

 private:
  static std::size_t index(Channel channel) { return channel == Channel::kUdp ? 1 : 0; }
  std::uint32_t take_seqno(Channel channel) { return seqno_[index(channel)]++; }

  NameTable senders_;
  NameTable types_;
  std::array<std::uint32_t, 2> seqno_{0, 0};
};

}  // namespace quadtrack::mocap::vrpn
