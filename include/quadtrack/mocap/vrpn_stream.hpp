// Re-frames the peer's TCP byte stream of one link: the 24-byte cookie first,
// then messages split or merged at any byte boundary. The buffer has a fixed
// capacity (allocated once) that holds any legal message; a header whose
// length exceeds the decoder's limit is fatal for the stream (TCP cannot
// resynchronise) and is never buffered.
//
//   while (!bytes.empty()) {
//     bytes = bytes.subspan(stream.feed(bytes));
//     for (Decoded m;;) { auto s = stream.next(m); if (s == kEnd) break; if (s == kFatal) drop();
//     ... }
//   }
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "quadtrack/mocap/vrpn_cookie.hpp"
#include "quadtrack/mocap/vrpn_decoder.hpp"

namespace quadtrack::mocap::vrpn {

struct StreamSettings {
  bool expect_cookie = true;  // false: the stream starts with messages (e.g. a mid-stream capture)
};

class StreamReader {
 public:
  explicit StreamReader(LinkDecoder& decoder, const StreamSettings& settings = {});

  // A new link: expect the cookie again, drop buffered bytes, clear a fatal state.
  void reset();

  // Copies as many bytes as fit; returns how many were taken. Fewer than
  // bytes.size() only when the buffer is full of unread messages: call
  // next() until kEnd, then feed the rest. Takes nothing once failed().
  std::size_t feed(std::span<const std::uint8_t> bytes);
  // Zero-copy alternative: read from the socket into writable(), then commit(n).
  std::span<std::uint8_t> writable();
  void commit(std::size_t count);

  // The next cookie or message. Views in `out` stay valid until the next
  // feed()/commit()/next().
  ReadStatus next(Decoded& out);

  Error error() const { return error_; }  // reason of the last kRejected / kFatal
  bool failed() const { return failed_; }
  const CookieInfo& cookie() const { return cookie_; }
  std::size_t buffered() const { return end_ - begin_; }
  std::uint64_t bytes_received() const { return bytes_received_; }

 private:
  void compact();

  LinkDecoder& decoder_;
  StreamSettings settings_;
  std::vector<std::uint8_t> buffer_;
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  std::uint64_t bytes_received_ = 0;
  bool cookie_received_ = false;
  bool failed_ = false;
  Error error_ = Error::kNone;
  CookieInfo cookie_;
};

}  // namespace quadtrack::mocap::vrpn
