#include "quadtrack/mocap/vrpn_stream.hpp"

#include <algorithm>
#include <cstring>

namespace quadtrack::mocap::vrpn {
namespace {
// Room for the longest legal message plus a typical socket read.
std::size_t buffer_capacity(const LinkDecoder& decoder) {
  return wire_size(std::min(decoder.settings().max_message_length, kMaxMessageLength)) + 65536;
}
}  // namespace

StreamReader::StreamReader(LinkDecoder& decoder, const StreamSettings& settings)
    : decoder_(decoder), settings_(settings), buffer_(buffer_capacity(decoder)) {}

void StreamReader::reset() {
  begin_ = end_ = 0;
  cookie_received_ = false;
  failed_ = false;
  error_ = Error::kNone;
  cookie_ = {};
}

void StreamReader::compact() {
  if (begin_ == 0) return;
  if (begin_ != end_) std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
  end_ -= begin_;
  begin_ = 0;
}

std::span<std::uint8_t> StreamReader::writable() {
  if (failed_) return {};
  compact();
  return std::span<std::uint8_t>(buffer_).subspan(end_);
}

void StreamReader::commit(std::size_t count) {
  const std::size_t n = std::min(count, buffer_.size() - end_);
  end_ += n;
  bytes_received_ += n;
}

std::size_t StreamReader::feed(std::span<const std::uint8_t> bytes) {
  if (failed_ || bytes.empty()) return 0;
  if (buffer_.size() - end_ < bytes.size()) compact();
  const std::size_t n = std::min(bytes.size(), buffer_.size() - end_);
  if (n > 0) std::memcpy(buffer_.data() + end_, bytes.data(), n);
  end_ += n;
  bytes_received_ += n;
  return n;
}

ReadStatus StreamReader::next(Decoded& out) {
  if (failed_) return ReadStatus::kFatal;
  const std::span<const std::uint8_t> pending(buffer_.data() + begin_, end_ - begin_);
  if (settings_.expect_cookie && !cookie_received_) {
    if (pending.size() < kCookieSize) return ReadStatus::kEnd;
    error_ = check_cookie(pending, cookie_);
    if (error_ != Error::kNone) {
      failed_ = true;
      decoder_.count_rejected(error_);
      return ReadStatus::kFatal;
    }
    cookie_received_ = true;
    begin_ += kCookieSize;
    return ReadStatus::kCookie;
  }
  const FrameResult framed = frame_message(pending, decoder_.settings().max_message_length);
  if (framed.status == FrameStatus::kIncomplete) return ReadStatus::kEnd;
  if (framed.status == FrameStatus::kError) {
    // TCP cannot resynchronise after a bad length: the link is unusable.
    error_ = framed.error;
    failed_ = true;
    decoder_.count_rejected(error_);
    return ReadStatus::kFatal;
  }
  begin_ += framed.message.wire_size;
  if (begin_ == end_) begin_ = end_ = 0;  // cheap reset; `out` views stay valid (no move)
  error_ = decoder_.decode(framed.message, Channel::kTcp, out);
  return error_ == Error::kNone ? ReadStatus::kMessage : ReadStatus::kRejected;
}

}  // namespace quadtrack::mocap::vrpn
