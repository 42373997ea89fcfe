// VRPN system messages (negative type, docs/protocols/vrpn.md §6) and the well-known names
// of the base messages. Decoded strings are views into the message payload.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "quadtrack/mocap/vrpn_error.hpp"
#include "quadtrack/mocap/vrpn_message.hpp"

namespace quadtrack::mocap::vrpn {

// Names are at most 100 bytes including the NUL (reference limit).
inline constexpr std::size_t kMaxNameSize = 100;

inline constexpr std::string_view kControlSender = "VRPN Control";       // every side's sender 0
inline constexpr std::string_view kPingType = "vrpn_Base ping_message";  // empty payload
inline constexpr std::string_view kPongType = "vrpn_Base pong_message";  // empty payload
inline constexpr std::string_view kTextType = "vrpn_Base text_message";

// SENDER_DESCRIPTION (-1) / TYPE_DESCRIPTION (-2): header.sender is the id
// being defined; payload int32 N = strlen(name) + 1, then N bytes of name
// including its NUL.
struct NameDescription {
  std::int32_t id = 0;
  std::string_view name;  // without the NUL
};

// UDP_DESCRIPTION (-3): header.sender is the UDP port the peer receives on;
// payload is its IPv4 address as text with a NUL ("127.0.0.1\0").
struct UdpDescription {
  std::uint16_t port = 0;
  std::string_view host;
};

// LOG_DESCRIPTION (-4): header.sender is the requested log mode; payload
// int32 len(in), int32 len(out), in-file NUL, out-file NUL. Only sent when a
// cookie asked for remote logging.
struct LogDescription {
  std::int32_t mode = 0;
  std::string_view in_file;
  std::string_view out_file;
};

// Decoders check the payload against its declared layout; `out` is
// untouched on error (kBadDescription, kBadUdpDescription, kBadLogDescription).
Error decode_name_description(const RawMessage& message, NameDescription& out);
Error decode_udp_description(const RawMessage& message, UdpDescription& out);
Error decode_log_description(const RawMessage& message, LogDescription& out);

// Encoders append one message to `writer` (false: did not fit or the name is
// empty / too long, nothing written). `type` of write_name_description is
// system_type::kSenderDescription or kTypeDescription.
bool write_name_description(MessageWriter& writer, std::int32_t type, const TimeValue& time,
                            std::uint32_t seqno, std::int32_t id, std::string_view name);
bool write_udp_description(MessageWriter& writer, const TimeValue& time, std::uint32_t seqno,
                           std::uint16_t port, std::string_view host);
bool write_log_description(MessageWriter& writer, const TimeValue& time, std::uint32_t seqno,
                           std::int32_t mode, std::string_view in_file, std::string_view out_file);
bool write_disconnect(MessageWriter& writer, const TimeValue& time, std::uint32_t seqno);

}  // namespace quadtrack::mocap::vrpn
