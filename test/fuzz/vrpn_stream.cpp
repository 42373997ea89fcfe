// Fuzz target: the VRPN TCP stream reader (StreamReader: cookie, then
// messages re-framed across reads). The input is
//   byte 0: bit 0 the stream starts with the cookie, bit 1 every other chunk
//           goes through writable()/commit() instead of feed();
//   byte 1: n (0..31) chunk sizes follow, each a big-endian uint16 (used in
//           turn, cyclically; 0 means 1 byte);
//   the rest: the stream.
// The stream is read twice, in one piece and split at those points: both
// reads must give the same events (so the reassembly cannot lose, repeat or
// change a message), each accepted message satisfies vrpn_checks.hpp, and
// the counters add up.
#include "quadtrack/mocap/vrpn_stream.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "vrpn_checks.hpp"

namespace {

using namespace quadtrack::fuzz;

// What one next() returned, as a value (the views die with the next call).
struct Event {
  vrpn::ReadStatus status;
  vrpn::Error error;
  vrpn::MessageKind kind;
  vrpn::MessageHeader header;
  std::string payload;
  friend bool operator==(const Event&, const Event&) = default;
};

struct Reader {
  // 64 ids a table (the client has 512): reset() clears every entry.
  explicit Reader(bool cookie)
      : decoder(vrpn::DecoderSettings{64}), stream(decoder, vrpn::StreamSettings{cookie}) {}
  vrpn::LinkDecoder decoder;
  vrpn::StreamReader stream;
};

// Drains the reader's messages into `events`; false once the stream failed.
bool drain(Reader& r, std::vector<Event>& events) {
  for (vrpn::Decoded m;;) {
    const vrpn::ReadStatus status = r.stream.next(m);
    if (status == vrpn::ReadStatus::kEnd) return true;
    FUZZ_CHECK(events.size() < 100000);
    Event e{status, r.stream.error(), vrpn::MessageKind::kOther, {}, {}};
    if (status == vrpn::ReadStatus::kMessage) {
      FUZZ_CHECK(r.stream.error() == vrpn::Error::kNone);
      check_accepted(r.decoder, m, vrpn::Channel::kTcp);
      e.kind = m.kind;
      e.header = m.header;
      e.payload.assign(m.payload.begin(), m.payload.end());
    } else if (status == vrpn::ReadStatus::kCookie) {
      e.header.seqno =
          static_cast<std::uint32_t>(r.stream.cookie().major * 100 + r.stream.cookie().minor);
    } else {
      FUZZ_CHECK(status == vrpn::ReadStatus::kRejected || status == vrpn::ReadStatus::kFatal);
      FUZZ_CHECK(e.error != vrpn::Error::kNone && e.error < vrpn::Error::kCount);
    }
    events.push_back(std::move(e));
    if (status == vrpn::ReadStatus::kFatal) {
      FUZZ_CHECK(r.stream.failed() && r.stream.feed(std::span<const std::uint8_t>(
                                          reinterpret_cast<const std::uint8_t*>("x"), 1)) == 0);
      return false;
    }
  }
}

// Feeds `bytes` in pieces of at most `chunk(i)` bytes; returns the events.
template <typename Chunk>
std::vector<Event> read(Reader& r, std::span<const std::uint8_t> bytes, bool use_commit,
                        Chunk&& chunk) {
  r.decoder.reset();
  r.stream.reset();
  const std::uint64_t received = r.stream.bytes_received();
  std::vector<Event> events;
  std::size_t taken = 0;
  for (std::size_t i = 0; taken < bytes.size(); ++i) {
    auto piece = bytes.subspan(taken, std::min(chunk(i), bytes.size() - taken));
    std::size_t n = 0;
    if (use_commit && i % 2 == 1) {
      const auto space = r.stream.writable();
      n = std::min(space.size(), piece.size());
      std::memcpy(space.data(), piece.data(), n);
      r.stream.commit(n);
    } else {
      n = r.stream.feed(piece);
    }
    FUZZ_CHECK(n <= piece.size());
    taken += n;
    if (!drain(r, events)) break;
    // A full buffer is only full of unread messages: drain() emptied it of those.
    FUZZ_CHECK(n > 0 || piece.empty());
  }
  FUZZ_CHECK(r.stream.bytes_received() - received == taken);
  check_counters(r.decoder.counters());
  return events;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const bool cookie = (data[0] & 1) != 0;
  const bool use_commit = (data[0] & 2) != 0;
  const std::size_t n = data[1] % 32;
  if (size < 2 + 2 * n) return 0;
  std::vector<std::size_t> chunks;
  for (std::size_t i = 0; i < n; ++i)
    chunks.push_back(std::max<std::size_t>(1, data[2 + 2 * i] << 8 | data[3 + 2 * i]));
  const std::span<const std::uint8_t> stream(data + 2 + 2 * n, size - 2 - 2 * n);

  // Readers for the whole run (a stream buffer is ~130 KB), reset per input.
  static Reader whole_cookie(true), whole_plain(false), split_cookie(true), split_plain(false);
  Reader& whole = cookie ? whole_cookie : whole_plain;
  Reader& split = cookie ? split_cookie : split_plain;
  const auto all = read(whole, stream, false, [&](std::size_t) { return stream.size(); });
  const auto pieces = read(split, stream, use_commit, [&](std::size_t i) {
    return chunks.empty() ? std::size_t{1} : chunks[i % chunks.size()];
  });
  FUZZ_CHECK(all == pieces);
  return 0;
}
