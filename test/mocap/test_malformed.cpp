// Malformed input: each case is rejected with its reason and counted, and a
// seeded random mutation of real traffic never crashes the decoder.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "quadtrack/mocap/vrpn_encoder.hpp"
#include "quadtrack/mocap/vrpn_stream.hpp"
#include "real_traffic.hpp"

using namespace quadtrack::mocap::vrpn;

namespace {

const std::string kUdpCapture = QUADTRACK_DATA_DIR "/vrpn/d_udp_vel_acc.pcap";

// A decoder that knows sender 1 "drone1" and types 4/5/6 Pos_Quat/Velocity/Acceleration.
struct Fixture {
  LinkDecoder decoder;
  Fixture() {
    std::vector<std::uint8_t> buffer(1024);
    MessageWriter writer(buffer);
    write_name_description(writer, system_type::kSenderDescription, {}, 0, 1, "drone1");
    write_name_description(writer, system_type::kTypeDescription, {}, 1, 4, kPosQuatType);
    write_name_description(writer, system_type::kTypeDescription, {}, 2, 5, kVelocityType);
    write_name_description(writer, system_type::kTypeDescription, {}, 3, 6, kAccelerationType);
    DatagramReader reader(decoder, writer.data());
    Decoded m;
    while (reader.next(m) == ReadStatus::kMessage) {
    }
  }
  // Reads one datagram; returns the statuses.
  std::vector<ReadStatus> read(std::span<const std::uint8_t> datagram,
                               Error* last_error = nullptr) {
    std::vector<ReadStatus> statuses;
    DatagramReader reader(decoder, datagram);
    Decoded m;
    for (auto s = reader.next(m); s != ReadStatus::kEnd; s = reader.next(m)) {
      statuses.push_back(s);
      if (last_error) *last_error = reader.error();
    }
    return statuses;
  }
};

std::vector<std::uint8_t> pos_quat_datagram(const PosQuat& report, std::int32_t sender = 1,
                                            std::int32_t type = 4) {
  std::vector<std::uint8_t> buffer(88);
  MessageWriter writer(buffer);
  const auto payload = writer.append_uninitialized({0, {}, sender, type, 0}, 64);
  encode_pos_quat(report, payload.first<64>());
  return buffer;
}

void set_u32(std::vector<std::uint8_t>& bytes, std::size_t at, std::uint32_t value) {
  std::array<std::uint8_t, kHeaderSize> header{};
  write_header({value, {}, 0, 0, 0}, header);
  std::memcpy(bytes.data() + at, header.data(), 4);
}

}  // namespace

TEST_CASE("malformed datagrams are rejected with their reason and counted") {
  Fixture f;
  const PosQuat good{0, {1, 2, 3}, {0, 0, 0, 1}};
  Error error = Error::kNone;
  const auto expect = [&](std::vector<std::uint8_t> bytes, Error reason) {
    const auto before = f.decoder.counters().rejected[reason];
    const auto statuses = f.read(bytes, &error);
    INFO("reason " << to_string(reason));
    REQUIRE(statuses.size() == 1);
    CHECK(statuses[0] == ReadStatus::kRejected);
    CHECK(error == reason);
    CHECK(f.decoder.counters().rejected[reason] == before + 1);
  };

  expect({}, Error::kTruncatedHeader);
  expect(std::vector<std::uint8_t>(10, 0), Error::kTruncatedHeader);
  auto bytes = pos_quat_datagram(good);
  set_u32(bytes, 0, 20);
  expect(bytes, Error::kLengthTooSmall);
  set_u32(bytes, 0, 200);  // says 200, has 88
  expect(bytes, Error::kTruncatedMessage);
  set_u32(bytes, 0, 0xffffffffu);
  expect(bytes, Error::kLengthTooLarge);
  bytes = pos_quat_datagram(good);
  set_u32(bytes, 0, 80);  // a 56-byte Pos_Quat
  bytes.resize(80);
  expect(bytes, Error::kBadTrackerSize);
  expect(pos_quat_datagram(good, 1, 99), Error::kUndescribedType);
  expect(pos_quat_datagram(good, 7, 4), Error::kUndescribedSender);
  expect(pos_quat_datagram(good, 1, -9), Error::kUnknownSystemType);
  for (const double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    PosQuat report = good;
    report.quat[3] = bad;
    expect(pos_quat_datagram(report), Error::kNonFinite);
    report = good;
    report.pos[0] = bad;
    expect(pos_quat_datagram(report), Error::kNonFinite);
  }
  {
    std::vector<std::uint8_t> buffer(96);
    MessageWriter writer(buffer);
    Velocity v;
    v.dt = std::numeric_limits<double>::quiet_NaN();
    encode_velocity(v, writer.append_uninitialized({0, {}, 1, 5, 0}, 72).first<72>());
    expect(buffer, Error::kNonFinite);
  }

  // System messages.
  const auto system = [](std::int32_t type, std::int32_t sender,
                         std::vector<std::uint8_t> payload) {
    std::vector<std::uint8_t> buffer(24 + payload.size() + 8);
    MessageWriter writer(buffer);
    writer.append({0, {}, sender, type, 0}, payload);
    buffer.resize(writer.size());
    return buffer;
  };
  const std::vector<std::uint8_t> name{0, 0, 0, 7, 'd', 'r', 'o', 'n', 'e', '1', 0};
  expect(system(system_type::kSenderDescription, 100000, name), Error::kIdOutOfRange);
  expect(system(system_type::kSenderDescription, -1, name), Error::kIdOutOfRange);
  auto lying = name;
  lying[3] = 9;  // N says 9, 7 bytes follow
  expect(system(system_type::kSenderDescription, 2, lying), Error::kBadDescription);
  auto unterminated = name;
  unterminated.back() = 'x';
  expect(system(system_type::kTypeDescription, 2, unterminated), Error::kBadDescription);
  expect(system(system_type::kTypeDescription, 2, {0, 0, 0}), Error::kBadDescription);
  auto control = name;
  control[5] = '\n';
  expect(system(system_type::kTypeDescription, 2, control), Error::kBadDescription);
  const std::vector<std::uint8_t> host{'1', '2', '7', '.', '0', '.', '0', '.', '1', 0};
  expect(system(system_type::kUdpDescription, 0, host), Error::kBadUdpDescription);
  expect(system(system_type::kUdpDescription, 70000, host), Error::kBadUdpDescription);
  expect(system(system_type::kUdpDescription, 4000, {'1', '2', '7'}), Error::kBadUdpDescription);
  expect(system(system_type::kLogDescription, 0, {0, 0, 0, 9, 0, 0, 0, 0, 'a', 0, 0}),
         Error::kBadLogDescription);
  expect(system(system_type::kLogDescription, 0, {0xff, 0xff, 0xff, 0xff, 0, 0, 0, 0, 0, 0}),
         Error::kBadLogDescription);

  // The names are intact and a good report still decodes.
  const auto statuses = f.read(pos_quat_datagram(good));
  CHECK(statuses == std::vector<ReadStatus>{ReadStatus::kMessage});
  CHECK(f.decoder.senders().name(1) == "drone1");
  CHECK(f.decoder.senders().size() == 1);
  const auto& c = f.decoder.counters();
  CHECK(c.rejected.total() == 27);
  CHECK(c.kind(MessageKind::kPosQuat) == 1);
}

TEST_CASE("a bad message inside a datagram does not hide the next good one") {
  Fixture f;
  auto first = pos_quat_datagram({0, {std::nan(""), 0, 0}, {0, 0, 0, 1}});
  const auto second = pos_quat_datagram({1, {4, 5, 6}, {0, 0, 0, 1}});
  first.insert(first.end(), second.begin(), second.end());
  CHECK(f.read(first) == std::vector<ReadStatus>{ReadStatus::kRejected, ReadStatus::kMessage});
  CHECK(f.decoder.counters().rejected[Error::kNonFinite] == 1);
}

TEST_CASE("seeded random mutations of real traffic never crash or grow the decoder") {
  const auto datagrams = quadtrack::test::datagrams_to(kUdpCapture, 37804);
  // docs/protocols/vrpn.md E8: pos+vel+acc datagrams of capture d.
  REQUIRE(datagrams.size() == 400);
  const auto stream_bytes = quadtrack::test::tcp_stream_from(
      QUADTRACK_DATA_DIR "/vrpn/c_tcp_only_vel_acc.pcap", 3883);
  REQUIRE(stream_bytes.size() > 10000);

  std::mt19937 rng(20240531);
  const auto mutate = [&](std::vector<std::uint8_t> bytes) {
    std::uniform_int_distribution<int> op(0, 5);
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !bytes.empty(); ++e) {
      const std::size_t at = rng() % bytes.size();
      switch (op(rng)) {
        case 0:
          bytes[at] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
          break;
        case 1:
          bytes[at] = static_cast<std::uint8_t>(rng());
          break;
        case 2:
          bytes.resize(at);
          break;
        case 3:
          bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(at),
                       static_cast<std::uint8_t>(rng()));
          break;
        case 4:  // a random word where a header field might be
          for (int i = 0; i < 4 && at + i < bytes.size(); ++i)
            bytes[at + i] = static_cast<std::uint8_t>(rng());
          break;
        case 5:
          bytes.erase(bytes.begin() + static_cast<std::ptrdiff_t>(at));
          break;
      }
    }
    return bytes;
  };

  Fixture f;
  std::uint64_t framed = 0;
  for (int i = 0; i < 20000; ++i) {
    const auto bytes = mutate(datagrams[rng() % datagrams.size()]);
    for (const auto s : f.read(bytes)) {
      REQUIRE((s == ReadStatus::kMessage || s == ReadStatus::kRejected));
      ++framed;
    }
  }
  const auto& c = f.decoder.counters();
  CHECK(c.datagrams == 20000 + 1);  // + the fixture's descriptions
  CHECK(c.messages + c.rejected.total() == framed + 4);
  CHECK(c.rejected.total() > 1000);             // the mutations did hit
  CHECK(c.kind(MessageKind::kPosQuat) > 1000);  // and many reports survived intact
  CHECK(f.decoder.senders().size() <= static_cast<std::size_t>(f.decoder.senders().capacity()));

  // TCP: mutated chunks of the real stream, fed in random pieces.
  std::uint64_t fatal = 0;
  for (int i = 0; i < 300; ++i) {
    const std::size_t start = rng() % (stream_bytes.size() - 4000);
    std::vector<std::uint8_t> chunk(
        stream_bytes.begin() + static_cast<std::ptrdiff_t>(start),
        stream_bytes.begin() + static_cast<std::ptrdiff_t>(start + 4000));
    if (i % 2 == 0) chunk.insert(chunk.begin(), stream_bytes.begin(), stream_bytes.begin() + 1216);
    chunk = mutate(chunk);
    LinkDecoder decoder;
    StreamReader stream(decoder, {i % 3 == 0});
    std::span<const std::uint8_t> rest(chunk);
    bool dead = false;
    while (!rest.empty() && !dead) {
      const std::size_t piece = std::min<std::size_t>(rest.size(), 1 + rng() % 700);
      const std::size_t taken = stream.feed(rest.first(piece));
      rest = rest.subspan(taken);
      for (Decoded m;;) {
        const auto s = stream.next(m);
        if (s == ReadStatus::kEnd) break;
        if (s == ReadStatus::kFatal) {
          dead = true;
          ++fatal;
          break;
        }
      }
      if (taken == 0 && !dead) break;  // buffer full of one incomplete message
      REQUIRE(stream.buffered() <= kMaxMessageLength + 65536 + 8);
    }
  }
  CHECK(fatal > 0);
}
