#include "quadtrack/mocap/vrpn_message.hpp"

#include <algorithm>
#include <cstring>

#include "vrpn_bytes.hpp"

namespace quadtrack::mocap::vrpn {

void write_header(const MessageHeader& header, std::span<std::uint8_t, kHeaderSize> out) {
  detail::write_u32(&out[0], header.length);
  detail::write_u32(&out[4], header.time.sec);
  detail::write_u32(&out[8], header.time.usec);
  detail::write_i32(&out[12], header.sender);
  detail::write_i32(&out[16], header.type);
  detail::write_u32(&out[20], header.seqno);
}

MessageHeader read_header(std::span<const std::uint8_t, kHeaderSize> bytes) {
  MessageHeader header;
  header.length = detail::read_u32(&bytes[0]);
  header.time.sec = detail::read_u32(&bytes[4]);
  header.time.usec = detail::read_u32(&bytes[8]);
  header.sender = detail::read_i32(&bytes[12]);
  header.type = detail::read_i32(&bytes[16]);
  header.seqno = detail::read_u32(&bytes[20]);
  return header;
}

namespace {

FrameResult frame(std::span<const std::uint8_t> bytes, std::size_t max_length, bool datagram) {
  FrameResult result;
  if (bytes.size() < kHeaderSize) {
    if (datagram) {
      result.status = FrameStatus::kError;
      result.error = Error::kTruncatedHeader;
    }
    return result;
  }
  const MessageHeader header = read_header(bytes.first<kHeaderSize>());
  if (header.length < kHeaderSize) {
    result.status = FrameStatus::kError;
    result.error = Error::kLengthTooSmall;
    return result;
  }
  if (header.length > max_length || header.length > kMaxMessageLength) {
    result.status = FrameStatus::kError;
    result.error = Error::kLengthTooLarge;
    return result;
  }
  const std::size_t on_wire = wire_size(header.length);
  std::size_t taken = on_wire;
  if (bytes.size() < on_wire) {
    // The last message of a datagram may go without its padding.
    if (datagram && bytes.size() >= header.length) {
      taken = bytes.size();
    } else {
      if (datagram) {
        result.status = FrameStatus::kError;
        result.error = Error::kTruncatedMessage;
      }
      return result;
    }
  }
  result.status = FrameStatus::kMessage;
  result.message.header = header;
  result.message.payload = bytes.subspan(kHeaderSize, header.length - kHeaderSize);
  result.message.wire_size = taken;
  return result;
}

}  // namespace

FrameResult frame_message(std::span<const std::uint8_t> bytes, std::size_t max_length) {
  return frame(bytes, max_length, false);
}

FrameResult frame_datagram_message(std::span<const std::uint8_t> bytes, std::size_t max_length) {
  return frame(bytes, max_length, true);
}

std::span<std::uint8_t> MessageWriter::append_uninitialized(
    const MessageHeader& header_without_length, std::size_t payload_size) {
  if (payload_size > kMaxMessageLength - kHeaderSize) return {};
  const std::size_t on_wire = kHeaderSize + padded_size(payload_size);
  if (on_wire > remaining()) return {};
  MessageHeader header = header_without_length;
  header.length = static_cast<std::uint32_t>(kHeaderSize + payload_size);
  const auto message = buffer_.subspan(size_, on_wire);
  write_header(header, message.first<kHeaderSize>());
  // Zero padding: the reference leaves garbage there, which receivers ignore.
  std::fill(message.begin() + static_cast<std::ptrdiff_t>(kHeaderSize + payload_size),
            message.end(), std::uint8_t{0});
  size_ += on_wire;
  ++messages_;
  return message.subspan(kHeaderSize, payload_size);
}

bool MessageWriter::append(const MessageHeader& header_without_length,
                           std::span<const std::uint8_t> payload) {
  if (payload.size() > kMaxMessageLength - kHeaderSize ||
      kHeaderSize + padded_size(payload.size()) > remaining())
    return false;
  const auto out = append_uninitialized(header_without_length, payload.size());
  if (!payload.empty()) std::memcpy(out.data(), payload.data(), payload.size());
  return true;
}

}  // namespace quadtrack::mocap::vrpn
