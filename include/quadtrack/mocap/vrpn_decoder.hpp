// Decodes what the peer of one VRPN link sends: its TCP stream (see
// vrpn_stream.hpp) and its UDP datagrams share one LinkDecoder, because the
// UDP channel uses the TCP channel's ids. The decoder learns the peer's
// names from its descriptions, resolves every user message through them,
// decodes tracker reports and counts everything it accepts or rejects.
// It never throws and never allocates after construction.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <variant>

#include "quadtrack/mocap/vrpn_error.hpp"
#include "quadtrack/mocap/vrpn_message.hpp"
#include "quadtrack/mocap/vrpn_names.hpp"
#include "quadtrack/mocap/vrpn_system.hpp"
#include "quadtrack/mocap/vrpn_tracker.hpp"

namespace quadtrack::mocap::vrpn {

enum class MessageKind : std::uint8_t {
  kSenderDescription,
  kTypeDescription,
  kUdpDescription,
  kLogDescription,
  kDisconnect,
  kPosQuat,
  kVelocity,
  kAcceleration,
  kPing,
  kPong,
  kOther,  // a described user type this codec does not decode (payload left raw)
  kCount
};
inline constexpr std::size_t kMessageKindCount = static_cast<std::size_t>(MessageKind::kCount);

// "pos_quat", "sender_description", ...
std::string_view to_string(MessageKind kind);

using Body = std::variant<std::monostate, NameDescription, UdpDescription, LogDescription, PosQuat,
                          Velocity, Acceleration>;

// One accepted message. The views point into the decoder's tables and the
// input bytes: valid until the next call on the decoder or its reader.
struct Decoded {
  MessageKind kind = MessageKind::kOther;
  Channel channel = Channel::kTcp;
  MessageHeader header;
  std::string_view sender;  // the peer's name for header.sender (empty for system messages)
  std::string_view type;    // the peer's name for header.type ("" for system messages)
  std::span<const std::uint8_t> payload;
  Body body;  // NameDescription for both descriptions; monostate for ping/pong/other/disconnect
  // UDP only: the seqno is behind the expected one (a late or duplicated
  // datagram; newer news has already arrived), or far ahead of it (a forgery
  // or corruption, until a run confirms a renumbered peer). Dropped.
  bool late = false;
};

struct Counters {
  std::uint64_t messages = 0;  // accepted, all kinds
  std::array<std::uint64_t, kMessageKindCount> by_kind{};
  std::uint64_t tcp_messages = 0;
  std::uint64_t udp_messages = 0;
  std::uint64_t datagrams = 0;         // UDP datagrams read (DatagramReader)
  std::uint64_t redescriptions = 0;    // an id described again under another name
  std::uint64_t udp_lost = 0;          // UDP messages missing from seqno gaps
  std::uint64_t udp_out_of_order = 0;  // UDP seqno below the expected one (late or duplicate)
  std::uint64_t udp_jumps = 0;         // UDP seqno more than kMaxSeqnoJump ahead: distrusted
  std::uint64_t udp_resyncs = 0;  // runs of late or far-ahead seqnos taken as a renumbered peer
  ErrorCounts rejected;           // every rejected message, datagram remainder or cookie
  std::uint64_t kind(MessageKind k) const { return by_kind[static_cast<std::size_t>(k)]; }
};

struct DecoderSettings {
  std::int32_t max_ids = NameTable::kDefaultCapacity;  // per table
  std::size_t max_message_length = kMaxMessageLength;  // longer lengths are rejected
};

class LinkDecoder {
 public:
  // A run of late or far-ahead UDP messages in this many datagrams, with no
  // message of the current numbering between, means the numbering moved (the
  // peer restarted): follow it.
  static constexpr int kResyncAfterLate = 8;
  // A seqno further ahead than this is not taken as loss: it is distrusted
  // (a forged seqno once made udp_lost 2,157,961,719 and starved the true
  // stream as "late"). 1024 messages: over 3 s of reports at 300 Hz.
  static constexpr std::int32_t kMaxSeqnoJump = 1024;

  explicit LinkDecoder(const DecoderSettings& settings = {});

  // A new link: forget the peer's names and the UDP sequence (counters stay).
  void reset();

  // Decodes one framed message that arrived on `channel`. Descriptions update
  // the tables. Returns kNone with `out` filled, or the reason it was
  // rejected (counted). UDP seqno gaps are counted for every framed UDP
  // message, accepted or not.
  Error decode(const RawMessage& message, Channel channel, Decoded& out);

  // Used by DatagramReader and StreamReader, which already call them: a
  // rejection found outside decode() (framing, cookie), and one datagram.
  // Do not call them for what those readers saw.
  void count_rejected(Error error) { counters_.rejected.add(error); }
  void count_datagram() { ++counters_.datagrams; }

  const NameTable& senders() const { return senders_; }
  const NameTable& types() const { return types_; }
  const Counters& counters() const { return counters_; }
  const DecoderSettings& settings() const { return settings_; }
  // The peer's UDP_DESCRIPTION, if one arrived on this link (port 0: none).
  const UdpDescription& peer_udp() const { return peer_udp_; }

 private:
  bool track_udp_sequence(std::uint32_t seqno);  // true: late
  Error decode_system(const RawMessage& message, Decoded& out);
  Error decode_user(const RawMessage& message, Decoded& out);

  DecoderSettings settings_;
  NameTable senders_;
  NameTable types_;
  Counters counters_;
  UdpDescription peer_udp_;
  std::array<char, 64> peer_udp_host_{};
  bool udp_sequence_started_ = false;
  std::uint32_t udp_expected_seqno_ = 0;
  int other_run_ = 0;                     // datagrams in the current run outside the numbering
  std::uint64_t other_run_datagram_ = 0;  // counters_.datagrams of the run's last one
};

enum class ReadStatus : std::uint8_t {
  kMessage,   // `out` holds an accepted message
  kRejected,  // one message (or the unframeable rest of a datagram) was rejected and counted;
              // error() says why; call next() again
  kEnd,       // nothing more: the datagram is done / the stream needs more bytes
  kCookie,    // stream only: the peer's cookie was read and accepted (see StreamReader::cookie())
  kFatal,     // stream only: cannot continue (bad cookie, absurd length); drop the link
};

// Reads the messages of one UDP datagram, in order (counts the datagram):
//   DatagramReader reader(decoder, bytes);
//   for (Decoded m; ;) { auto s = reader.next(m); if (s == ReadStatus::kEnd) break; ... }
// A framing error (lying length, short header) rejects the rest of the datagram.
class DatagramReader {
 public:
  DatagramReader(LinkDecoder& decoder, std::span<const std::uint8_t> datagram);
  ReadStatus next(Decoded& out);
  Error error() const { return error_; }

 private:
  LinkDecoder& decoder_;
  std::span<const std::uint8_t> rest_;
  Error error_ = Error::kNone;
  bool pending_empty_ = false;
};

}  // namespace quadtrack::mocap::vrpn
