// Outgoing bytes of one TCP link, double-buffered: messages are appended to
// the pending buffer while the other one is being written. Both buffers are
// allocated once; a full queue refuses the message (the caller decides:
// the client drops the link, the server drops a slow reader).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "quadtrack/mocap/vrpn_message.hpp"

namespace quadtrack::mocap {

class TcpWriteQueue {
 public:
  explicit TcpWriteQueue(std::size_t capacity) : pending_(capacity), in_flight_(capacity) {}

  // A new link: forget everything queued or in flight.
  void reset() {
    pending_size_ = 0;
    writing_ = false;
  }

  // Appends messages to the pending bytes: `auto w = queue.writer(); ...; queue.commit(w);`
  vrpn::MessageWriter writer() {
    return vrpn::MessageWriter(std::span<std::uint8_t>(pending_).subspan(pending_size_));
  }
  void commit(const vrpn::MessageWriter& writer) { pending_size_ += writer.size(); }
  bool append(std::span<const std::uint8_t> bytes) {
    if (bytes.size() > pending_.size() - pending_size_) return false;
    std::memcpy(pending_.data() + pending_size_, bytes.data(), bytes.size());
    pending_size_ += bytes.size();
    return true;
  }

  // The bytes to hand to async_write now (the pending ones become in flight),
  // or an empty span if a write is already in flight or nothing is pending.
  std::span<const std::uint8_t> begin_write() {
    if (writing_ || pending_size_ == 0) return {};
    pending_.swap(in_flight_);
    const std::size_t size = pending_size_;
    pending_size_ = 0;
    writing_ = true;
    return std::span<const std::uint8_t>(in_flight_).first(size);
  }
  void end_write() { writing_ = false; }

  std::size_t pending() const { return pending_size_; }
  std::size_t capacity() const { return pending_.size(); }

 private:
  std::vector<std::uint8_t> pending_;
  std::vector<std::uint8_t> in_flight_;
  std::size_t pending_size_ = 0;
  bool writing_ = false;
};

}  // namespace quadtrack::mocap
