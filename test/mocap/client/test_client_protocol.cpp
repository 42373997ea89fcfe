// The client against byte-level fake servers and foreign senders: what it
// sends, how it answers pings, and how it survives bad input, timeouts and
// packets from addresses other than the server's.
#include <catch2/catch.hpp>

#include "loopback.hpp"
#include "quadtrack/mocap/vrpn_connection_request.hpp"
#include "raw_peer.hpp"
#include "support/skip.hpp"

using namespace quadtrack;
namespace vrpn = quadtrack::mocap::vrpn;
using loopback::run_until;
using vrpn::MessageKind;

namespace {

const auto kLoop = asio::ip::make_address_v4("127.0.0.1");
const auto kOtherLoop = asio::ip::make_address_v4("127.0.0.2");

// A fake TCP-only server: accepts every connection the client makes.
struct FakeServer {
  explicit FakeServer(asio::io_context& io) : acceptor(io, {kLoop, 0}) { accept(); }
  void accept() {
    acceptor.async_accept([this](asio::error_code error, asio::ip::tcp::socket socket) {
      if (error) return;
      peers.push_back(std::make_unique<raw::TcpPeer>(std::move(socket)));
      peers.back()->start_reading();
      accept();
    });
  }
  std::uint16_t port() const { return acceptor.local_endpoint().port(); }
  asio::ip::tcp::acceptor acceptor;
  std::vector<std::unique_ptr<raw::TcpPeer>> peers;
};

bool can_bind(asio::io_context& io, const asio::ip::address_v4& address) {
  asio::ip::udp::socket probe(io);
  asio::error_code error;
  probe.open(asio::ip::udp::v4(), error);
  if (!error) probe.bind({address, 0}, error);
  return !error;
}

}  // namespace

TEST_CASE("the client sends its cookie and names - pings - and answers the server's pings") {
  loopback::quiet_logs();
  asio::io_context io;
  FakeServer fake(io);
  mocap::VrpnClient client(io, loopback::client_settings(fake.port(), true));
  client.start();
  REQUIRE(run_until(io, [&] { return !fake.peers.empty(); }));
  raw::TcpPeer& peer = *fake.peers.front();
  peer.send_cookie();
  REQUIRE(run_until(io, [&] { return client.state() == mocap::LinkState::kLinked; }));

  auto& names = peer.encoder();
  const auto drone = *names.add_sender("drone1");
  const auto other = *names.add_sender("other");
  const auto ping = *names.add_type(vrpn::kPingType);
  const auto pong = *names.add_type(vrpn::kPongType);
  const auto now = mocap::wall_time_now();
  peer.send_messages([&](vrpn::MessageWriter& w) {
    names.write_descriptions(w, now);
    names.write_user(w, vrpn::Channel::kTcp, now, drone, ping, {});
    names.write_user(w, vrpn::Channel::kTcp, now, other, ping, {});
    names.write_user(w, vrpn::Channel::kTcp, now, drone, pong, {});  // answers the client's ping
  });
  REQUIRE(run_until(io, [&] { return raw::count(peer.messages(), MessageKind::kPong) == 2; }));

  const vrpn::Cookie cookie = vrpn::make_cookie();
  REQUIRE(peer.received().size() > cookie.size());
  CHECK(std::equal(cookie.begin(), cookie.end(), peer.received().begin()));
  const auto messages = peer.messages();
  CHECK(raw::count(messages, MessageKind::kUdpDescription) == 0);  // TCP-only
  std::vector<std::string> pong_senders, ping_senders, senders;
  for (const auto& m : messages) {
    if (m.kind == MessageKind::kPong) pong_senders.push_back(m.sender);
    if (m.kind == MessageKind::kPing) ping_senders.push_back(m.sender);
    if (m.kind == MessageKind::kSenderDescription) senders.push_back(m.name);
  }
  // Each pong names the pinged device in the client's numbering; "other" was
  // described by the client before its pong.
  CHECK(pong_senders == std::vector<std::string>{"drone1", "other"});
  CHECK(senders == std::vector<std::string>{"drone1", "other"});
  REQUIRE_FALSE(ping_senders.empty());
  CHECK(ping_senders.front() == "drone1");  // liveness ping names the tracker
  const auto c = client.counters();
  CHECK(c.pings_answered == 2);
  CHECK(c.pongs_received == 1);
  CHECK(c.pings_sent >= 1);
}

TEST_CASE("the client's pings are answered by the project's server") {
  loopback::quiet_logs();
  const bool tcp_only = GENERATE(false, true);
  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  server.start();
  mocap::VrpnClient client(io, loopback::client_settings(server.port(), tcp_only));
  client.start();
  REQUIRE(run_until(io, [&] { return client.counters().pongs_received >= 2; }));
  CHECK(client.counters().pings_sent >= 2);
  CHECK(server.counters().pings_answered >= 2);
}

TEST_CASE("an absurd length on TCP drops the link and the client reconnects") {
  loopback::quiet_logs();
  asio::io_context io;
  FakeServer fake(io);
  mocap::VrpnClient client(io, loopback::client_settings(fake.port(), true));
  client.start();
  REQUIRE(run_until(io, [&] { return !fake.peers.empty(); }));
  fake.peers.front()->send_cookie();
  REQUIRE(run_until(io, [&] { return client.state() == mocap::LinkState::kLinked; }));
  std::array<std::uint8_t, vrpn::kHeaderSize> header{};
  vrpn::MessageHeader lying;
  lying.length = 0x7fffffff;
  lying.type = 0;
  vrpn::write_header(lying, header);
  fake.peers.front()->send(header);
  REQUIRE(run_until(io, [&] { return fake.peers.size() >= 2; }));
  const auto c = client.counters();
  CHECK(c.drop(mocap::DropReason::kProtocol) == 1);
  CHECK(c.rejected[vrpn::Error::kLengthTooLarge] == 1);
  REQUIRE(run_until(io, [&] { return fake.peers.front()->closed(); }));
}

TEST_CASE("cookies: another minor version is accepted - another major version is not") {
  loopback::quiet_logs();
  asio::io_context io;
  FakeServer fake(io);
  mocap::VrpnClient client(io, loopback::client_settings(fake.port(), true));
  client.start();
  REQUIRE(run_until(io, [&] { return fake.peers.size() == 1; }));
  fake.peers[0]->send_cookie("vrpn: ver. 07.99");
  REQUIRE(run_until(io, [&] { return client.state() == mocap::LinkState::kLinked; }));
  CHECK(client.counters().minor_version_mismatch == 1);
  fake.peers[0]->close();
  REQUIRE(run_until(io, [&] { return fake.peers.size() == 2; }));
  fake.peers[1]->send_cookie("vrpn: ver. 06.38");
  REQUIRE(run_until(io, [&] { return fake.peers.size() == 3; }));
  const auto c = client.counters();
  CHECK(c.rejected[vrpn::Error::kCookieMajorVersion] == 1);
  CHECK(c.drop(mocap::DropReason::kProtocol) == 1);
  CHECK(c.links == 1);
}

TEST_CASE("handshake and link silence time out - and the client tries again") {
  loopback::quiet_logs();
  asio::io_context io;
  FakeServer fake(io);
  auto settings = loopback::client_settings(fake.port(), true);
  settings.handshake_timeout_ms = 250;
  settings.link_timeout_ms = 300;
  mocap::VrpnClient client(io, settings);
  client.start();
  // First connection: no cookie ever comes.
  REQUIRE(run_until(io, [&] { return fake.peers.size() == 2; }));
  CHECK(client.counters().drop(mocap::DropReason::kTimeout) == 1);
  CHECK(client.counters().links == 0);
  // Second: a cookie, then silence (the client's pings go unanswered).
  fake.peers[1]->send_cookie();
  REQUIRE(run_until(io, [&] { return client.counters().links == 1; }));
  REQUIRE(run_until(io, [&] { return fake.peers.size() == 3; }));
  const auto c = client.counters();
  CHECK(c.drop(mocap::DropReason::kTimeout) == 2);
  CHECK(c.pings_sent >= 1);
}

TEST_CASE("datagrams from another address - or the server's on another port - are refused") {
  loopback::quiet_logs();
  asio::io_context io;
  if (!can_bind(io, kOtherLoop))
    quadtrack::test::skip_test("cannot bind 127.0.0.2 here: the foreign-source check needs it");
  sim::VrpnServer server(io, loopback::server_settings());
  server.set_pose_source(loopback::fixed_source(loopback::world_pose(1, 2, 3, 0)));
  server.start();
  mocap::VrpnClient client(io, loopback::client_settings(server.port(), false));
  std::vector<double> xs;
  client.on_pose(
      [&](std::size_t, const mocap::TrackedPose& pose) { xs.push_back(pose.position[0]); });
  client.start();
  REQUIRE(run_until(io, [&] { return client.counters().udp_messages >= 3; }));

  // Well-formed reports in the server's numbering (drone1 = sender 1, Pos_Quat = type 4),
  // numbered ahead of the server's (a lower number would be dropped as late).
  const auto forge = [](double x, std::uint8_t seqno_high) {
    std::vector<std::uint8_t> bytes(128);
    vrpn::MessageWriter writer(bytes);
    vrpn::LinkEncoder encoder;
    vrpn::PosQuat report;
    report.pos = {x, 0, 0};
    REQUIRE(
        encoder.write_pos_quat(writer, vrpn::Channel::kUdp, mocap::wall_time_now(), 1, 4, report));
    bytes.resize(writer.size());
    bytes[20] = seqno_high;  // header seqno (big-endian, bytes 20-23)
    return bytes;
  };
  const asio::ip::udp::endpoint target(kLoop, client.udp_port());
  asio::ip::udp::socket foreign(io, {kOtherLoop, 0});
  foreign.send_to(asio::buffer(forge(99.0, 0x10)), target);
  // The server's own address, another port than the link's reports (issue
  // 25): refused unread, whatever its seqno (the true stream's next ones, or
  // far ahead of them).
  asio::ip::udp::socket local(io, {kLoop, 0});
  const auto poses = client.counters().poses;
  for (const std::uint8_t high : {0x00, 0x10, 0x7f})
    local.send_to(asio::buffer(forge(77.0, high)), target);
  REQUIRE(run_until(io, [&] {
    const auto c = client.counters();
    return c.rejected_source == 1 && c.udp_foreign == 3 && c.poses >= poses + 20;
  }));
  CHECK(std::find(xs.begin(), xs.end(), 77.0) == xs.end());
  CHECK(std::find(xs.begin(), xs.end(), 99.0) == xs.end());
  CHECK(client.counters().links == 1);  // the true stream goes on on the same link
}

TEST_CASE("a malformed datagram from the server's address on another port is refused unread") {
  loopback::quiet_logs();
  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  server.start();
  mocap::VrpnClient client(io, loopback::client_settings(server.port(), false));
  client.start();
  REQUIRE(run_until(io, [&] { return client.counters().udp_messages >= 3; }));
  asio::ip::udp::socket local(io, {kLoop, 0});
  const std::array<std::uint8_t, 10> garbage{1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  local.send_to(asio::buffer(garbage), {kLoop, client.udp_port()});
  std::vector<std::uint8_t> lying(24 + 64, 0);
  lying[3] = 200;  // length 200 in a datagram of 88 bytes
  local.send_to(asio::buffer(lying), {kLoop, client.udp_port()});
  // The link's reports come from the server's own port: these are foreign,
  // never framed (the decoder's own tests cover malformed framing).
  REQUIRE(run_until(io, [&] { return client.counters().udp_foreign == 2; }));
  const auto c = client.counters();
  CHECK(c.rejected.total() == 0);
  const auto poses = c.poses;
  REQUIRE(run_until(io, [&] { return client.counters().poses >= poses + 5; }));
  CHECK(client.counters().links == 1);
}

TEST_CASE("call-back: a connection from another address is refused - the server's accepted") {
  loopback::quiet_logs();
  asio::io_context io;
  if (!can_bind(io, kOtherLoop))
    quadtrack::test::skip_test("cannot bind 127.0.0.2 here: the foreign-source check needs it");
  // A fake call-back server: its UDP port takes the requests.
  asio::ip::udp::socket requests(io, {kLoop, 0});
  std::array<std::uint8_t, 64> request{};
  std::size_t request_size = 0;
  requests.async_receive(asio::buffer(request), [&](asio::error_code error, std::size_t n) {
    request_size = error ? 0 : n;
  });
  mocap::VrpnClient client(io, loopback::client_settings(requests.local_endpoint().port(), false));
  client.start();
  REQUIRE(run_until(io, [&] { return request_size > 0; }));
  vrpn::ConnectionRequest parsed;
  REQUIRE(vrpn::parse_connection_request({request.data(), request_size}, parsed) ==
          vrpn::Error::kNone);
  CHECK(parsed.host == "127.0.0.1");
  CHECK(parsed.port == client.tcp_listen_port());

  asio::ip::tcp::socket intruder(io);
  intruder.open(asio::ip::tcp::v4());
  intruder.bind({kOtherLoop, 0});
  intruder.connect({kLoop, parsed.port});
  raw::TcpPeer intruder_peer(std::move(intruder));
  intruder_peer.start_reading();
  REQUIRE(run_until(io, [&] { return intruder_peer.closed(); }));
  CHECK(client.counters().rejected_source == 1);
  CHECK(intruder_peer.received().empty());  // not even a cookie

  asio::ip::tcp::socket server_side(io);
  server_side.connect({kLoop, parsed.port});
  raw::TcpPeer peer(std::move(server_side));
  peer.start_reading();
  peer.send_cookie();
  REQUIRE(run_until(io, [&] { return client.state() == mocap::LinkState::kLinked; }));
  // The client announces its UDP port right after the cookie exchange.
  REQUIRE(run_until(
      io, [&] { return raw::count(peer.messages(), MessageKind::kUdpDescription) == 1; }));
  const auto messages = peer.messages();
  CHECK(messages.front().kind == MessageKind::kUdpDescription);
  CHECK(messages.front().name == "127.0.0.1");
  CHECK(messages.front().id == client.udp_port());

  // Linked: the listener is closed, so a second peer (even from the server's address)
  // cannot connect at all.
  asio::ip::tcp::socket second(io);
  asio::error_code refused;
  second.connect({kLoop, parsed.port}, refused);
  CHECK(refused == asio::error::connection_refused);
  CHECK(client.state() == mocap::LinkState::kLinked);
}
