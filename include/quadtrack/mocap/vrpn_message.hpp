// VRPN message framing (docs/protocols/vrpn.md §5): a 24-byte header of six big-endian
// words (length, tv_sec, tv_usec, sender, type, seqno), the payload, then
// padding to a multiple of 8. `length` = 24 + payload and does NOT count the
// padding, whose content is arbitrary. Messages lie end to end on TCP and in
// each UDP datagram.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "quadtrack/mocap/vrpn_error.hpp"

namespace quadtrack::mocap::vrpn {

inline constexpr std::size_t kHeaderSize = 24;
// The reference's TCP buffers are 64000 bytes: nothing longer can be real.
inline constexpr std::size_t kMaxMessageLength = 64000;
// The reference packs one main-loop pass into one datagram up to this size.
inline constexpr std::size_t kMaxDatagramSize = 1472;

// Negative message types are system messages (docs/protocols/vrpn.md §6).
namespace system_type {
inline constexpr std::int32_t kSenderDescription = -1;
inline constexpr std::int32_t kTypeDescription = -2;
inline constexpr std::int32_t kUdpDescription = -3;
inline constexpr std::int32_t kLogDescription = -4;
inline constexpr std::int32_t kDisconnect = -5;  // log files only, never on the wire
}  // namespace system_type

enum class Channel : std::uint8_t { kTcp, kUdp };

constexpr std::size_t padded_size(std::size_t payload_size) {
  return (payload_size + 7) & ~std::size_t{7};
}
// Bytes a message of header length `length` (>= 24) takes on the wire.
constexpr std::size_t wire_size(std::size_t length) {
  return kHeaderSize + padded_size(length - kHeaderSize);
}

struct TimeValue {
  std::uint32_t sec = 0;
  std::uint32_t usec = 0;
  friend bool operator==(const TimeValue&, const TimeValue&) = default;
};

struct MessageHeader {
  std::uint32_t length = kHeaderSize;  // 24 + payload size
  TimeValue time;                      // the sender's clock
  std::int32_t sender = 0;  // sender id in the transmitting side's numbering (or a parameter)
  std::int32_t type = 0;    // type id (>= 0) or a system_type (< 0)
  std::uint32_t seqno = 0;  // per link and channel, +1 per message
  friend bool operator==(const MessageHeader&, const MessageHeader&) = default;
};

// One framed message; `payload` points into the caller's bytes.
struct RawMessage {
  MessageHeader header;
  std::span<const std::uint8_t> payload;  // length - 24 bytes, padding excluded
  std::size_t wire_size = 0;              // header + payload + padding
};

enum class FrameStatus : std::uint8_t {
  kMessage,     // `message` is valid; the next message starts at bytes[message.wire_size]
  kIncomplete,  // more bytes are needed (normal on TCP; on UDP the datagram is truncated)
  kError,       // `error` says why; the bytes cannot be framed further
};

struct FrameResult {
  FrameStatus status = FrameStatus::kIncomplete;
  Error error = Error::kNone;
  RawMessage message;
};

// Frames the message at the start of `bytes`. A length below 24 or above
// `max_length` is kError (checked before the payload is awaited, so an
// absurd length is never buffered). The last message of a datagram may omit
// its padding; frame_datagram_message accepts that, frame_message does not
// (on TCP the padding is always sent).
FrameResult frame_message(std::span<const std::uint8_t> bytes,
                          std::size_t max_length = kMaxMessageLength);
// As frame_message, for a datagram: kIncomplete becomes kError with
// kTruncatedHeader or kTruncatedMessage, and missing trailing padding is accepted.
FrameResult frame_datagram_message(std::span<const std::uint8_t> bytes,
                                   std::size_t max_length = kMaxMessageLength);

// Writes the 24 header bytes (big-endian) to out[0..24).
void write_header(const MessageHeader& header, std::span<std::uint8_t, kHeaderSize> out);
MessageHeader read_header(std::span<const std::uint8_t, kHeaderSize> bytes);

// Appends whole messages (header, payload, zero padding) to a caller-owned
// buffer: a datagram or a TCP write. Never allocates. A message that does not
// fit is not written at all and the call returns false.
class MessageWriter {
 public:
  explicit MessageWriter(std::span<std::uint8_t> buffer) : buffer_(buffer) {}

  bool append(const MessageHeader& header_without_length, std::span<const std::uint8_t> payload);
  // Reserves a message with a payload of `payload_size` bytes for the caller
  // to fill; sets header.length. Returns an empty span (nothing written) if
  // it does not fit (so use append() for an empty payload).
  std::span<std::uint8_t> append_uninitialized(const MessageHeader& header_without_length,
                                               std::size_t payload_size);

  std::span<const std::uint8_t> data() const { return buffer_.first(size_); }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return buffer_.size(); }
  std::size_t remaining() const { return buffer_.size() - size_; }
  std::size_t message_count() const { return messages_; }
  bool empty() const { return size_ == 0; }
  void clear() {
    size_ = 0;
    messages_ = 0;
  }
  // Drops what was appended after size() was `size` (and message_count() `count`).
  void truncate(std::size_t size, std::size_t count) {
    if (size <= size_) {
      size_ = size;
      messages_ = count;
    }
  }

 private:
  std::span<std::uint8_t> buffer_;
  std::size_t size_ = 0;
  std::size_t messages_ = 0;
};

}  // namespace quadtrack::mocap::vrpn
