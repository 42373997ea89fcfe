// Cookie, framing, system and tracker messages, name tables: round trips
// through the encoder and decoder, and the reference's bytes from docs/protocols/vrpn.md §13.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <vector>

#include "quadtrack/mocap/vrpn_connection_request.hpp"
#include "quadtrack/mocap/vrpn_cookie.hpp"
#include "quadtrack/mocap/vrpn_decoder.hpp"
#include "quadtrack/mocap/vrpn_encoder.hpp"
#include "quadtrack/mocap/vrpn_stream.hpp"

using namespace quadtrack::mocap::vrpn;

namespace {

std::vector<std::uint8_t> bytes_of(std::string_view text) { return {text.begin(), text.end()}; }

std::vector<std::uint8_t> from_hex(std::string_view hex) {
  std::vector<std::uint8_t> out;
  int nibbles = 0;
  std::uint8_t value = 0;
  for (const char c : hex) {
    int digit = -1;
    if (c >= '0' && c <= '9') digit = c - '0';
    if (c >= 'a' && c <= 'f') digit = c - 'a' + 10;
    if (digit < 0) continue;
    value = static_cast<std::uint8_t>(value << 4 | digit);
    if (++nibbles % 2 == 0) out.push_back(value);
  }
  return out;
}

// docs/protocols/vrpn.md E7: one Pos_Quat datagram, frame 25 of capture a.
const std::vector<std::uint8_t> kE7 = from_hex(
    "00 00 00 58 6b 1e 52 40 00 0e 4c d2 00 00 00 01 00 00 00 04 00 00 00 00 00 00 00 00 00 00 00 "
    "00 3f bc 28 f5 c2 8f 5c 2a 00 00 00 00 00 00 00 00 3f f8 00 00 00 00 00 00 00 00 00 00 00 00 "
    "00 00 00 00 00 00 00 00 00 00 3f b1 96 0d 2f 74 e0 d0 3f ef ec a5 ca b5 18 6d");

// A decoder that knows the server's names of capture a (sender 1 drone1, type 4 Pos_Quat...).
void describe_server(LinkDecoder& decoder) {
  std::vector<std::uint8_t> buffer(4096);
  MessageWriter writer(buffer);
  LinkEncoder server;
  server.add_sender(kControlSender);
  server.add_sender("drone1");
  for (const auto* name :
       {"VRPN_Connection_Got_First_Connection", "VRPN_Connection_Got_Connection",
        "VRPN_Connection_Dropped_Connection", "VRPN_Connection_Dropped_Last_Connection"})
    server.add_type(name);
  server.add_type(kPosQuatType);
  server.add_type(kVelocityType);
  server.add_type(kAccelerationType);
  REQUIRE(server.write_descriptions(writer, {1, 2}));
  StreamReader stream(decoder, {false});
  REQUIRE(stream.feed(writer.data()) == writer.size());
  Decoded m;
  int n = 0;
  while (stream.next(m) == ReadStatus::kMessage) ++n;
  REQUIRE(n == 9);
}

}  // namespace

TEST_CASE("cookie is the reference's 24 bytes and is checked like the reference") {
  const Cookie cookie = make_cookie();
  const auto expected =
      from_hex("76 72 70 6e 3a 20 76 65 72 2e 20 30 37 2e 33 38 20 20 30 00 00 00 00 00");
  CHECK(std::vector<std::uint8_t>(cookie.begin(), cookie.end()) == expected);
  CHECK(make_cookie(LogMode::kBoth)[18] == '3');

  CookieInfo info;
  CHECK(check_cookie(cookie, info) == Error::kNone);
  CHECK(info.major == 7);
  CHECK(info.minor == 38);
  CHECK_FALSE(info.minor_mismatch);
  CHECK(info.log_mode == LogMode::kNone);

  auto other = cookie;
  for (const auto* minor : {"30", "99"}) {  // another minor version: accepted, flagged
    other[14] = static_cast<std::uint8_t>(minor[0]);
    other[15] = static_cast<std::uint8_t>(minor[1]);
    CHECK(check_cookie(other, info) == Error::kNone);
    CHECK(info.minor_mismatch);
    CHECK(info.minor == std::atoi(minor));
  }
  for (const auto* major : {"06", "08"}) {  // another major version: the link is dropped
    other = cookie;
    other[11] = static_cast<std::uint8_t>(major[0]);
    other[12] = static_cast<std::uint8_t>(major[1]);
    CHECK(check_cookie(other, info) == Error::kCookieMajorVersion);
  }
  other = cookie;
  other[18] = '4';
  CHECK(check_cookie(other, info) == Error::kCookieLogMode);
  other[18] = '3';
  CHECK(check_cookie(other, info) == Error::kNone);
  CHECK(info.log_mode == LogMode::kBoth);
  other = cookie;
  other[3] = 'm';
  CHECK(check_cookie(other, info) == Error::kCookieMagic);
  CHECK(check_cookie(std::span(cookie).first(23), info) == Error::kCookieShort);
  const auto http = bytes_of("GET / HTTP/1.1\r\nHost: x\r\n");
  CHECK(check_cookie(http, info) == Error::kCookieMagic);
}

TEST_CASE("the reference's Pos_Quat datagram decodes to the CSV row and re-encodes byte for byte") {
  LinkDecoder decoder;
  describe_server(decoder);
  DatagramReader reader(decoder, kE7);
  Decoded m;
  REQUIRE(reader.next(m) == ReadStatus::kMessage);
  CHECK(m.kind == MessageKind::kPosQuat);
  CHECK(m.sender == "drone1");
  CHECK(m.type == kPosQuatType);
  CHECK(m.header.length == 88);
  CHECK(m.header.time == TimeValue{1797149248, 937170});
  const auto& p = std::get<PosQuat>(m.body);
  CHECK(p.sensor == 0);
  // a_trajectory.csv row 55
  CHECK(p.pos == Vector3{0.11000000000000001, 0, 1.5});
  CHECK(p.quat == Quaternion{0, 0, 0.068695854269097412, 0.99763764945306621});
  CHECK(reader.next(m) == ReadStatus::kEnd);

  std::vector<std::uint8_t> buffer(kMaxDatagramSize);
  MessageWriter writer(buffer);
  LinkEncoder server;
  server.add_sender(kControlSender);
  const auto drone = server.add_sender("drone1");
  REQUIRE(drone == 1);
  REQUIRE(server.write_pos_quat(writer, Channel::kUdp, {1797149248, 937170}, *drone, 4, p));
  CHECK(std::vector<std::uint8_t>(writer.data().begin(), writer.data().end()) == kE7);
}

TEST_CASE("every message type survives encode then decode") {
  std::vector<std::uint8_t> buffer(8192);
  MessageWriter writer(buffer);
  LinkEncoder side;
  REQUIRE(side.add_sender(kControlSender) == 0);
  REQUIRE(side.add_sender("drone1") == 1);
  REQUIRE(side.add_sender("drone1") == 1);  // registering again keeps the id
  REQUIRE(side.add_sender("Rigid Body 2") == 2);
  const auto pos_type = side.add_type(kPosQuatType);
  const auto vel_type = side.add_type(kVelocityType);
  const auto acc_type = side.add_type(kAccelerationType);
  const auto ping_type = side.add_type(kPingType);
  const auto pong_type = side.add_type(kPongType);
  const auto text_type = side.add_type(kTextType);
  REQUIRE((pos_type == 0 && vel_type == 1 && acc_type == 2 && ping_type == 3 && pong_type == 4 &&
           text_type == 5));

  const PosQuat pos{2, {1.25, -2.5, 1e-300}, {0.1, -0.2, 0.3, -0.927361849549570}};
  const Velocity vel{1, {0.2, -0.0, 3.5}, {0, 0, 0.001249999674479192, 0.99999921875010167}, 0.01};
  const Acceleration acc{7, {-9.81, 0, 4.9e-324}, {0, 0, 0, 1}, 0.02};
  const TimeValue t{1797149248, 999999};
  REQUIRE(side.write_udp_description(writer, t, 46564, "127.0.0.1"));
  REQUIRE(side.write_descriptions(writer, t));
  REQUIRE(side.write_pos_quat(writer, Channel::kTcp, t, 2, *pos_type, pos));
  REQUIRE(side.write_velocity(writer, Channel::kTcp, t, 1, *vel_type, vel));
  REQUIRE(side.write_acceleration(writer, Channel::kTcp, t, 1, *acc_type, acc));
  REQUIRE(side.write_user(writer, Channel::kTcp, t, 1, *ping_type, {}));
  REQUIRE(side.write_user(writer, Channel::kTcp, t, 1, *pong_type, {}));
  const auto text = bytes_of("hello, with no padding needed?");
  REQUIRE(side.write_user(writer, Channel::kTcp, t, 0, *text_type, text));
  REQUIRE(
      write_log_description(writer, t, side.next_seqno(Channel::kTcp), 3, "in.vrpn", "out.vrpn"));
  REQUIRE(write_disconnect(writer, t, side.next_seqno(Channel::kTcp) + 1));
  CHECK(writer.size() % 8 == 0);

  LinkDecoder decoder;
  StreamReader stream(decoder, {false});
  REQUIRE(stream.feed(writer.data()) == writer.size());
  std::vector<MessageKind> kinds;
  std::uint32_t expected_seqno = 0;
  for (Decoded m;;) {
    const auto status = stream.next(m);
    if (status == ReadStatus::kEnd) break;
    REQUIRE(status == ReadStatus::kMessage);
    kinds.push_back(m.kind);
    CHECK(m.header.time == t);
    CHECK(m.header.seqno == expected_seqno++);
    switch (m.kind) {
      case MessageKind::kUdpDescription:
        CHECK(std::get<UdpDescription>(m.body).port == 46564);
        CHECK(std::get<UdpDescription>(m.body).host == "127.0.0.1");
        CHECK(m.header.length == 34);  // as in docs/protocols/vrpn.md E4
        break;
      case MessageKind::kSenderDescription: {
        const auto& d = std::get<NameDescription>(m.body);
        CHECK(side.senders().name(d.id) == d.name);
        if (d.name == "drone1") CHECK(m.header.length == 35);  // docs/protocols/vrpn.md §6
        break;
      }
      case MessageKind::kTypeDescription: {
        const auto& d = std::get<NameDescription>(m.body);
        CHECK(side.types().name(d.id) == d.name);
        if (d.name == kPosQuatType) CHECK(m.header.length == 50);  // docs/protocols/vrpn.md E5
        break;
      }
      case MessageKind::kPosQuat:
        CHECK(std::get<PosQuat>(m.body) == pos);
        CHECK(m.sender == "Rigid Body 2");
        CHECK(m.header.length == 88);
        break;
      case MessageKind::kVelocity:
        CHECK(std::get<Velocity>(m.body) == vel);
        CHECK(std::signbit(std::get<Velocity>(m.body).vel[1]));  // -0.0 kept
        CHECK(m.header.length == 96);
        break;
      case MessageKind::kAcceleration:
        CHECK(std::get<Acceleration>(m.body) == acc);
        CHECK(m.sender == "drone1");
        break;
      case MessageKind::kPing:
      case MessageKind::kPong:
        CHECK(m.payload.empty());
        break;
      case MessageKind::kOther:
        CHECK(m.type == kTextType);
        CHECK(std::equal(m.payload.begin(), m.payload.end(), text.begin(), text.end()));
        break;
      case MessageKind::kLogDescription: {
        const auto& l = std::get<LogDescription>(m.body);
        CHECK((l.mode == 3 && l.in_file == "in.vrpn" && l.out_file == "out.vrpn"));
        break;
      }
      case MessageKind::kDisconnect:
        break;
      case MessageKind::kCount:
        FAIL("no such kind");
        break;
    }
  }
  const std::vector<MessageKind> expected{MessageKind::kUdpDescription,
                                          MessageKind::kSenderDescription,
                                          MessageKind::kSenderDescription,
                                          MessageKind::kSenderDescription,
                                          MessageKind::kTypeDescription,
                                          MessageKind::kTypeDescription,
                                          MessageKind::kTypeDescription,
                                          MessageKind::kTypeDescription,
                                          MessageKind::kTypeDescription,
                                          MessageKind::kTypeDescription,
                                          MessageKind::kPosQuat,
                                          MessageKind::kVelocity,
                                          MessageKind::kAcceleration,
                                          MessageKind::kPing,
                                          MessageKind::kPong,
                                          MessageKind::kOther,
                                          MessageKind::kLogDescription,
                                          MessageKind::kDisconnect};
  CHECK(kinds == expected);
  CHECK(decoder.counters().messages == expected.size());
  CHECK(decoder.counters().rejected.total() == 0);
  CHECK(decoder.peer_udp().port == 46564);
  CHECK(decoder.peer_udp().host == "127.0.0.1");
  CHECK(decoder.senders().find("drone1") == 1);
  CHECK(decoder.types().kind(*pos_type) == TypeKind::kPosQuat);
}

TEST_CASE("padding bytes are skipped whatever they contain") {
  std::vector<std::uint8_t> buffer(512);
  MessageWriter writer(buffer);
  LinkEncoder side;
  side.add_sender("drone1");  // payload 4 + 7 = 11: 5 padding bytes
  side.add_type("vrpn_Tracker Pos_Quat");
  REQUIRE(side.write_descriptions(writer, {}));
  std::vector<std::uint8_t> bytes(writer.data().begin(), writer.data().end());
  const char* junk = "ection";  // what the reference leaves there (docs/protocols/vrpn.md §5)
  std::memcpy(&bytes[24 + 11], junk, 5);
  std::memcpy(&bytes[40 + 24 + 26], junk, 6);
  LinkDecoder decoder;
  DatagramReader reader(decoder, bytes);
  Decoded m;
  REQUIRE(reader.next(m) == ReadStatus::kMessage);
  CHECK(std::get<NameDescription>(m.body).name == "drone1");
  REQUIRE(reader.next(m) == ReadStatus::kMessage);
  CHECK(std::get<NameDescription>(m.body).name == kPosQuatType);
  CHECK(reader.next(m) == ReadStatus::kEnd);
}

TEST_CASE("several messages in one datagram and the last one without its padding") {
  LinkDecoder decoder;
  describe_server(decoder);
  std::vector<std::uint8_t> buffer(kMaxDatagramSize);
  MessageWriter writer(buffer);
  LinkEncoder server;
  int reports = 0;
  while (server.write_pos_quat(writer, Channel::kUdp, {1, 0}, 1, 4, {reports, {}, {0, 0, 0, 1}}))
    ++reports;
  CHECK(reports == 16);  // docs/protocols/vrpn.md §5: up to 16 Pos_Quat fit in 1472 bytes
  // Append an UDP text message with a 3-byte payload and drop its padding.
  std::vector<std::uint8_t> bytes(writer.data().begin(), writer.data().end());
  MessageHeader header{27, {1, 0}, 1, 5, 99};
  bytes.resize(bytes.size() + 27);
  write_header(header, std::span(bytes).subspan(bytes.size() - 27).first<kHeaderSize>());
  DatagramReader reader(decoder, bytes);
  Decoded m;
  for (int i = 0; i < reports; ++i) {
    REQUIRE(reader.next(m) == ReadStatus::kMessage);
    CHECK(std::get<PosQuat>(m.body).sensor == i);
  }
  // Type 5 is Velocity in describe_server: 3 bytes is not a velocity payload.
  CHECK(reader.next(m) == ReadStatus::kRejected);
  CHECK(reader.error() == Error::kBadTrackerSize);
  CHECK(reader.next(m) == ReadStatus::kEnd);
  CHECK(decoder.counters().udp_messages == 16);
  CHECK(decoder.counters().udp_lost == 99 - 16);  // seqno 0..15, then 99
}

namespace {
// One Pos_Quat datagram per call, numbered `seqno`; `late` is what the decoder said.
struct UdpSender {
  LinkDecoder& decoder;
  std::vector<std::uint8_t> buffer = std::vector<std::uint8_t>(128);
  bool late = false;
  void operator()(std::uint32_t seqno) {
    MessageWriter writer(buffer);
    REQUIRE(writer.append_uninitialized({0, {}, 1, 4, seqno}, 64).size() == 64);
    std::memcpy(buffer.data() + 24, kE7.data() + 24, 64);
    DatagramReader reader(decoder, writer.data());
    Decoded m;
    CHECK(reader.next(m) == ReadStatus::kMessage);
    late = m.late;
  }
};
}  // namespace

TEST_CASE("UDP sequence gaps are counted as loss and late datagrams as out of order") {
  LinkDecoder decoder;
  describe_server(decoder);
  UdpSender send{decoder};
  const bool& late = send.late;
  for (const std::uint32_t s : {10u, 11u, 12u, 15u, 16u}) {
    send(s);  // 13, 14 lost
    CHECK_FALSE(late);
  }
  CHECK(decoder.counters().udp_lost == 2);
  send(14);  // late: decoded, and marked so (the client drops it)
  CHECK(late);
  CHECK(decoder.counters().udp_out_of_order == 1);
  send(17);
  CHECK_FALSE(late);
  CHECK(decoder.counters().udp_lost == 2);
  send(17);  // a duplicate is late too
  CHECK(late);
  send(0xffffffffu);  // far "behind" (signed distance): out of order, not 4e9 lost
  CHECK(late);
  CHECK(decoder.counters().udp_lost == 2);
  CHECK(decoder.counters().udp_out_of_order == 3);
  decoder.reset();  // a new link starts its own count
  describe_server(decoder);
  send(0);
  send(1);
  CHECK_FALSE(late);
  CHECK(decoder.counters().udp_lost == 2);
  CHECK(decoder.counters().udp_messages == 11);
}

TEST_CASE("a UDP seqno far ahead is distrusted - the true numbering goes on (issue 25)") {
  LinkDecoder decoder;
  describe_server(decoder);
  UdpSender send{decoder};
  const bool& late = send.late;
  send(100);
  // Forged (or corrupted) seqnos far ahead, between the true ones: each is
  // dropped, the true stream is not taken for late, and no loss is invented.
  std::uint32_t s = 101;
  for (int i = 0; i < 50; ++i) {
    send(0x80000000u + static_cast<std::uint32_t>(i));
    CHECK(late);
    send(s++);
    CHECK_FALSE(late);
  }
  CHECK(decoder.counters().udp_jumps == 50);
  CHECK(decoder.counters().udp_lost == 0);
  CHECK(decoder.counters().udp_resyncs == 0);
  // A gap up to kMaxSeqnoJump is loss; one past it is distrusted.
  s += LinkDecoder::kMaxSeqnoJump;
  send(s++);
  CHECK_FALSE(late);
  CHECK(decoder.counters().udp_lost == static_cast<std::uint64_t>(LinkDecoder::kMaxSeqnoJump));
  send(s + LinkDecoder::kMaxSeqnoJump + 1);
  CHECK(late);
  CHECK(decoder.counters().udp_lost == static_cast<std::uint64_t>(LinkDecoder::kMaxSeqnoJump));
}

TEST_CASE("UDP numbering that moved for good (a restarted peer) is followed after a run") {
  for (const std::uint32_t jump : {1u << 24, 0u}) {  // far ahead; back to the start
    INFO("new numbering from " << jump);
    LinkDecoder decoder;
    describe_server(decoder);
    UdpSender send{decoder};
    const bool& late = send.late;
    for (std::uint32_t s = 5000; s < 5010; ++s) send(s);
    std::uint32_t s = jump;
    for (int i = 1; i < LinkDecoder::kResyncAfterLate; ++i) {
      send(s++);
      CHECK(late);
    }
    send(s++);  // the run is long enough: the numbering is followed again
    CHECK_FALSE(late);
    CHECK(decoder.counters().udp_resyncs == 1);
    send(s++);
    CHECK_FALSE(late);
    CHECK(decoder.counters().udp_lost == 0);
  }
}

TEST_CASE("a run of the other numbering counts datagrams - not messages in one datagram") {
  LinkDecoder decoder;
  describe_server(decoder);
  UdpSender send{decoder};
  send(100);
  // One datagram of 20 messages numbered far ahead: all dropped, no resync.
  std::vector<std::uint8_t> buffer(4096);
  MessageWriter writer(buffer);
  for (std::uint32_t i = 0; i < 20; ++i) {
    const auto body = writer.append_uninitialized({0, {}, 1, 4, 0x40000000u + i}, 64);
    REQUIRE(body.size() == 64);
    std::memcpy(body.data(), kE7.data() + 24, 64);
  }
  int dropped = 0;
  {
    DatagramReader reader(decoder, writer.data());
    for (Decoded m; reader.next(m) == ReadStatus::kMessage;) dropped += m.late ? 1 : 0;
  }
  CHECK(dropped == 20);
  CHECK(decoder.counters().udp_resyncs == 0);
  send(101);
  CHECK_FALSE(send.late);
}

TEST_CASE(
    "descriptions can arrive at any time and messages before them are counted not crashed on") {
  LinkDecoder decoder;
  Decoded m;
  {
    DatagramReader reader(decoder, kE7);
    CHECK(reader.next(m) == ReadStatus::kRejected);
    CHECK(reader.error() == Error::kUndescribedType);
  }
  std::vector<std::uint8_t> buffer(256);
  MessageWriter writer(buffer);
  REQUIRE(write_name_description(writer, system_type::kTypeDescription, {}, 0, 4, kPosQuatType));
  StreamReader stream(decoder, {false});
  stream.feed(writer.data());
  REQUIRE(stream.next(m) == ReadStatus::kMessage);
  {
    DatagramReader reader(decoder, kE7);
    CHECK(reader.next(m) == ReadStatus::kRejected);
    CHECK(reader.error() == Error::kUndescribedSender);
  }
  writer.clear();
  REQUIRE(write_name_description(writer, system_type::kSenderDescription, {}, 1, 1, "drone1"));
  stream.feed(writer.data());
  REQUIRE(stream.next(m) == ReadStatus::kMessage);
  {
    DatagramReader reader(decoder, kE7);
    CHECK(reader.next(m) == ReadStatus::kMessage);
    CHECK(m.sender == "drone1");
  }
  writer.clear();  // the peer renames its sender 1
  REQUIRE(write_name_description(writer, system_type::kSenderDescription, {}, 2, 1, "drone2"));
  stream.feed(writer.data());
  REQUIRE(stream.next(m) == ReadStatus::kMessage);
  {
    DatagramReader reader(decoder, kE7);
    CHECK(reader.next(m) == ReadStatus::kMessage);
    CHECK(m.sender == "drone2");
  }
  const auto& c = decoder.counters();
  CHECK(c.rejected[Error::kUndescribedType] == 1);
  CHECK(c.rejected[Error::kUndescribedSender] == 1);
  CHECK(c.rejected.total() == 2);
  CHECK(c.redescriptions == 1);
  CHECK(c.kind(MessageKind::kPosQuat) == 2);
  CHECK(c.datagrams == 4);
}

TEST_CASE("connection request is the reference's lob datagram") {
  std::array<std::uint8_t, 64> out{};
  const std::size_t n = encode_connection_request("127.0.0.1", 34921, out);
  // docs/protocols/vrpn.md E2.
  const auto expected = from_hex("31 32 37 2e 30 2e 30 2e 31 20 33 34 39 32 31 00");
  REQUIRE(n == expected.size());
  CHECK(std::equal(expected.begin(), expected.end(), out.begin()));
  ConnectionRequest request;
  REQUIRE(parse_connection_request(std::span(out).first(n), request) == Error::kNone);
  CHECK(request.host == "127.0.0.1");
  CHECK(request.port == 34921);
  CHECK(parse_connection_request(bytes_of("10.0.0.2 4000"), request) == Error::kNone);  // no NUL
  CHECK(request.port == 4000);
  for (const auto* bad : {"127.0.0.1 80", "my-host 4000", "127.0.0.1", "127.0.0.1 4000x", " 4000",
                          "127.0.0.1 70000", ""})
    CHECK(parse_connection_request(bytes_of(bad), request) == Error::kBadConnectionRequest);
  CHECK(encode_connection_request("my-host", 4000, out) == 0);  // the server would ignore it
  CHECK(encode_connection_request("127.0.0.1", 80, out) == 0);
  CHECK(encode_connection_request("127.0.0.1", 34921, std::span(out).first(15)) == 0);
}

TEST_CASE("name tables are bounded and reject bad names") {
  NameTable table(4);
  CHECK(table.set(3, "x") == Error::kNone);
  CHECK(table.set(4, "y") == Error::kIdOutOfRange);
  CHECK(table.set(-1, "y") == Error::kIdOutOfRange);
  CHECK(table.set(0, "") == Error::kBadDescription);
  CHECK(table.set(0, std::string(100, 'a')) == Error::kBadDescription);
  CHECK(table.set(0, std::string(99, 'a')) == Error::kNone);
  CHECK(table.name(0)->size() == 99);
  CHECK(table.end_id() == 4);
  CHECK(table.size() == 2);
  CHECK_FALSE(table.add("z"));  // full: ids are assigned after end_id
  CHECK(table.find("x") == 3);
  table.clear();
  CHECK_FALSE(table.known(3));
  CHECK(table.add("z") == 0);
  CHECK(table.add("w") == 1);
  CHECK(table.add("z") == 0);
}

TEST_CASE("writers never write a message that does not fit") {
  std::vector<std::uint8_t> buffer(100);
  MessageWriter writer(buffer);
  LinkEncoder side;
  side.add_sender("drone1");
  side.add_type(kPosQuatType);
  side.add_type(kVelocityType);
  REQUIRE(side.write_pos_quat(writer, Channel::kUdp, {}, 0, 0, {}));
  CHECK(writer.size() == 88);
  CHECK_FALSE(side.write_pos_quat(writer, Channel::kUdp, {}, 0, 0, {}));
  CHECK(writer.size() == 88);
  CHECK(side.next_seqno(Channel::kUdp) == 1);        // the failed write used no seqno
  CHECK_FALSE(side.write_descriptions(writer, {}));  // all or nothing
  CHECK(writer.size() == 88);
  CHECK(side.next_seqno(Channel::kTcp) == 0);
  CHECK_FALSE(write_name_description(writer, system_type::kSenderDescription, {}, 0, 0, ""));
  CHECK_FALSE(write_udp_description(writer, {}, 0, 0, "127.0.0.1"));
  CHECK(writer.message_count() == 1);
}
