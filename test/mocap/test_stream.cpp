// TCP re-framing: the server's real byte stream of capture c (cookie,
// descriptions, reports) split at every byte boundary decodes exactly as
// when fed whole; an absurd length is fatal and never buffered.
#include <catch2/catch.hpp>
#include <cstring>

#include "quadtrack/mocap/vrpn_encoder.hpp"
#include "quadtrack/mocap/vrpn_stream.hpp"
#include "real_traffic.hpp"

using namespace quadtrack::mocap::vrpn;

namespace {

const std::string kTcpOnly = QUADTRACK_DATA_DIR "/vrpn/c_tcp_only_vel_acc.pcap";

struct Seen {
  ReadStatus status;
  MessageKind kind;
  MessageHeader header;
  std::vector<std::uint8_t> payload;
  friend bool operator==(const Seen&, const Seen&) = default;
};

// Feeds `chunks` one after another, draining after each.
std::vector<Seen> run(StreamReader& stream,
                      const std::vector<std::span<const std::uint8_t>>& chunks) {
  std::vector<Seen> seen;
  for (auto chunk : chunks) {
    while (!chunk.empty()) {
      chunk = chunk.subspan(stream.feed(chunk));
      for (Decoded m;;) {
        const auto status = stream.next(m);
        if (status == ReadStatus::kEnd) break;
        seen.push_back({status, m.kind, m.header, {m.payload.begin(), m.payload.end()}});
        if (status == ReadStatus::kFatal) return seen;
      }
    }
  }
  return seen;
}

}  // namespace

TEST_CASE("a real TCP stream split at every byte boundary decodes as when whole") {
  const auto full = quadtrack::test::tcp_stream_from(kTcpOnly, 3883);
  REQUIRE(full.size() > 3000);
  // 3000 bytes: the cookie (24), 20 descriptions (1192), six passes of pos+vel+acc
  // (6 x 280) and the next Pos_Quat (88); the next Velocity is cut.
  const std::span<const std::uint8_t> bytes(full.data(), 3000);

  LinkDecoder whole_decoder;
  StreamReader whole(whole_decoder);
  const auto expected = run(whole, {bytes});
  REQUIRE(expected.size() == 40);
  CHECK(expected.front().status == ReadStatus::kCookie);
  int reports = 0;
  for (const auto& s : expected) {
    CHECK(s.status != ReadStatus::kRejected);
    reports += s.kind == MessageKind::kPosQuat ? 1 : 0;
  }
  CHECK(reports == 7);
  CHECK(whole.buffered() > 0);  // 3000 ends inside a message: it waits for the rest

  // One decoder for all splits: reset() starts a new link (names and stream state).
  LinkDecoder decoder;
  StreamReader stream(decoder);
  for (std::size_t split = 0; split <= bytes.size(); ++split) {
    decoder.reset();
    stream.reset();
    const auto before = decoder.counters().messages;
    const auto seen = run(stream, {bytes.first(split), bytes.subspan(split)});
    INFO("split at " << split);
    REQUIRE(seen == expected);
    REQUIRE(decoder.counters().messages - before == whole_decoder.counters().messages);
  }
  // One byte at a time.
  decoder.reset();
  stream.reset();
  std::vector<std::span<const std::uint8_t>> bytewise;
  for (std::size_t i = 0; i < bytes.size(); ++i) bytewise.push_back(bytes.subspan(i, 1));
  CHECK(run(stream, bytewise) == expected);
}

TEST_CASE("the whole capture-c stream decodes through the zero-copy path too") {
  const auto full = quadtrack::test::tcp_stream_from(kTcpOnly, 3883);
  LinkDecoder decoder;
  StreamReader stream(decoder);
  std::size_t at = 0;
  std::uint64_t reports = 0;
  while (at < full.size()) {
    const auto space = stream.writable();
    const std::size_t n = std::min<std::size_t>({space.size(), full.size() - at, 1448});
    std::memcpy(space.data(), full.data() + at, n);
    stream.commit(n);
    at += n;
    for (Decoded m;;) {
      const auto status = stream.next(m);
      if (status == ReadStatus::kEnd) break;
      REQUIRE((status == ReadStatus::kMessage || status == ReadStatus::kCookie));
      reports += m.kind == MessageKind::kPosQuat && status == ReadStatus::kMessage;
    }
  }
  CHECK(reports == 400);  // docs/protocols/vrpn.md §10: 400 Pos_Quat on TCP in capture c
  CHECK(decoder.counters().kind(MessageKind::kVelocity) == 400);
  CHECK(decoder.counters().kind(MessageKind::kAcceleration) == 400);
  CHECK(decoder.counters().kind(MessageKind::kPong) == 1);
  CHECK(stream.buffered() == 0);
  CHECK(stream.bytes_received() == full.size());
}

TEST_CASE("an absurd length is fatal for the stream and is never buffered") {
  LinkDecoder decoder;
  StreamReader stream(decoder);
  const auto cookie = make_cookie();
  stream.feed(cookie);
  Decoded m;
  REQUIRE(stream.next(m) == ReadStatus::kCookie);
  std::array<std::uint8_t, kHeaderSize> header{};
  write_header({0x7fffffffu, {}, 0, 4, 0}, header);
  stream.feed(header);
  CHECK(stream.next(m) == ReadStatus::kFatal);
  CHECK(stream.error() == Error::kLengthTooLarge);
  CHECK(stream.failed());
  CHECK(stream.feed(cookie) == 0);  // a dead link takes nothing more
  CHECK(stream.writable().empty());
  CHECK(stream.next(m) == ReadStatus::kFatal);
  CHECK(decoder.counters().rejected[Error::kLengthTooLarge] == 1);

  // The longest legal message fits: 64000 bytes of an undescribed type.
  stream.reset();
  stream.feed(cookie);
  REQUIRE(stream.next(m) == ReadStatus::kCookie);
  std::vector<std::uint8_t> big(kMaxMessageLength);
  write_header({static_cast<std::uint32_t>(kMaxMessageLength), {}, 0, 9, 0},
               std::span(big).first<kHeaderSize>());
  CHECK(stream.feed(big) == big.size());
  CHECK(stream.next(m) == ReadStatus::kRejected);
  CHECK(stream.error() == Error::kUndescribedType);
  // One byte over the limit is not.
  write_header({static_cast<std::uint32_t>(kMaxMessageLength + 1), {}, 0, 9, 0},
               std::span(big).first<kHeaderSize>());
  stream.feed(std::span(big).first(kHeaderSize));
  CHECK(stream.next(m) == ReadStatus::kFatal);
  CHECK(stream.error() == Error::kLengthTooLarge);
}

TEST_CASE("a bad cookie is fatal and a full buffer takes only what fits") {
  LinkDecoder decoder;
  StreamReader stream(decoder);
  auto cookie = make_cookie();
  cookie[12] = '8';  // 08.38
  stream.feed(cookie);
  Decoded m;
  CHECK(stream.next(m) == ReadStatus::kFatal);
  CHECK(stream.error() == Error::kCookieMajorVersion);
  CHECK(decoder.counters().rejected[Error::kCookieMajorVersion] == 1);

  stream.reset();
  const auto good = make_cookie();
  stream.feed(good);
  REQUIRE(stream.next(m) == ReadStatus::kCookie);
  CHECK(stream.cookie().minor == 38);
  // More than the buffer holds, with no complete message to drain: feed stops
  // at capacity instead of growing.
  std::vector<std::uint8_t> flood(1 << 20, 0);
  write_header({static_cast<std::uint32_t>(kMaxMessageLength), {}, 0, 9, 0},
               std::span(flood).first<kHeaderSize>());
  const std::size_t taken = stream.feed(flood);
  CHECK(taken < flood.size());
  CHECK(taken >= kMaxMessageLength);
  CHECK(stream.buffered() == taken);
}
