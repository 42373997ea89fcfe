// Fuzz target: the VRPN UDP datagram decoder (DatagramReader over one
// LinkDecoder), as the mocap client runs it. The input is a list of records,
// each a big-endian uint16 header (bit 15: the record is TCP bytes, bits 0-14:
// its length; the last record takes what is left) and its bytes: TCP records
// (descriptions, as the server sends after its cookie) are framed with
// frame_message and decoded on the TCP channel, so that later datagrams find
// the names they use; UDP records are one datagram each. Checks that every
// message read is accepted or rejected with a reason, counted once, that the
// walk through a datagram ends, and the invariants of vrpn_checks.hpp.
#include <cstddef>
#include <cstdint>
#include <span>

#include "vrpn_checks.hpp"

namespace {

using namespace quadtrack::fuzz;

constexpr std::int32_t kMaxIds = 64;

struct Tally {
  std::uint64_t accepted = 0;
  std::uint64_t rejected = 0;
  std::uint64_t datagrams = 0;
};

void decode_tcp(vrpn::LinkDecoder& decoder, std::span<const std::uint8_t> bytes, Tally& tally) {
  vrpn::Decoded m;
  while (!bytes.empty()) {
    const vrpn::FrameResult framed = vrpn::frame_message(bytes);
    if (framed.status != vrpn::FrameStatus::kMessage) break;
    FUZZ_CHECK(framed.message.wire_size >= vrpn::kHeaderSize &&
               framed.message.wire_size <= bytes.size());
    const vrpn::Error error = decoder.decode(framed.message, vrpn::Channel::kTcp, m);
    FUZZ_CHECK(error < vrpn::Error::kCount);
    if (error == vrpn::Error::kNone) {
      ++tally.accepted;
      check_accepted(decoder, m, vrpn::Channel::kTcp);
    } else {
      ++tally.rejected;
    }
    bytes = bytes.subspan(framed.message.wire_size);
  }
}

void decode_udp(vrpn::LinkDecoder& decoder, std::span<const std::uint8_t> datagram, Tally& tally) {
  ++tally.datagrams;
  vrpn::DatagramReader reader(decoder, datagram);
  std::size_t steps = 0;
  for (vrpn::Decoded m;;) {
    FUZZ_CHECK(++steps <= datagram.size() / vrpn::kHeaderSize + 2);
    const vrpn::ReadStatus status = reader.next(m);
    if (status == vrpn::ReadStatus::kEnd) break;
    if (status == vrpn::ReadStatus::kMessage) {
      FUZZ_CHECK(reader.error() == vrpn::Error::kNone);
      ++tally.accepted;
      check_accepted(decoder, m, vrpn::Channel::kUdp);
    } else {
      FUZZ_CHECK(status == vrpn::ReadStatus::kRejected);  // kCookie / kFatal are the stream's
      FUZZ_CHECK(reader.error() != vrpn::Error::kNone && reader.error() < vrpn::Error::kCount);
      ++tally.rejected;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // One decoder for the whole run, reset per input: the tables are allocated
  // once. 64 ids a table (the client has 512): reset() clears every entry.
  static vrpn::LinkDecoder decoder(vrpn::DecoderSettings{kMaxIds});
  decoder.reset();
  const vrpn::Counters before = decoder.counters();
  Tally tally;
  std::span<const std::uint8_t> input(data, size);
  while (input.size() >= 2) {
    const bool tcp = (input[0] & 0x80) != 0;
    const std::size_t length = static_cast<std::size_t>((input[0] & 0x7f) << 8 | input[1]);
    input = input.subspan(2);
    const auto record = input.first(std::min(length, input.size()));
    input = input.subspan(record.size());
    if (tcp) {
      decode_tcp(decoder, record, tally);
    } else {
      decode_udp(decoder, record, tally);
    }
  }
  const vrpn::Counters& after = decoder.counters();
  check_counters(after);
  FUZZ_CHECK(after.messages - before.messages == tally.accepted);
  FUZZ_CHECK(after.rejected.total() - before.rejected.total() == tally.rejected);
  FUZZ_CHECK(after.datagrams - before.datagrams == tally.datagrams);
  FUZZ_CHECK(after.udp_messages - before.udp_messages <= tally.accepted);
  return 0;
}
