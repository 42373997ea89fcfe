// The simulator's VRPN server checked byte by byte against what the reference
// library does (docs/protocols/vrpn.md): handshake, names and their order, which channel
// carries what, pings, learned names, call-back requests, and the ICMP drop.
#include <catch2/catch.hpp>

#include "loopback.hpp"
#include "quadtrack/mocap/vrpn_connection_request.hpp"
#include "raw_peer.hpp"

using namespace quadtrack;
namespace vrpn = quadtrack::mocap::vrpn;
using loopback::run_until;
using raw::Message;
using vrpn::MessageKind;

namespace {

// Every type the reference tracker server describes, in its order (capture c).
const std::vector<std::string> kReferenceTypes = {"VRPN_Connection_Got_First_Connection",
                                                  "VRPN_Connection_Got_Connection",
                                                  "VRPN_Connection_Dropped_Connection",
                                                  "VRPN_Connection_Dropped_Last_Connection",
                                                  "vrpn_Tracker Pos_Quat",
                                                  "vrpn_Tracker Velocity",
                                                  "vrpn_Tracker Acceleration",
                                                  "vrpn_Tracker To_Room",
                                                  "vrpn_Tracker Unit_To_Sensor",
                                                  "vrpn_Tracker Request_Tracker_To_Room",
                                                  "vrpn_Tracker Request_Unit_To_Sensor",
                                                  "vrpn_Tracker Workspace",
                                                  "vrpn_Tracker Request_Tracker_Workspace",
                                                  "vrpn_Tracker set_update_rate",
                                                  "vrpn_Tracker Reset_Origin",
                                                  "vrpn_Base text_message",
                                                  "vrpn_Base ping_message",
                                                  "vrpn_Base pong_message"};

std::unique_ptr<raw::TcpPeer> connect_raw(asio::io_context& io, std::uint16_t port) {
  asio::ip::tcp::socket socket(io);
  socket.connect({asio::ip::make_address_v4("127.0.0.1"), port});
  auto peer = std::make_unique<raw::TcpPeer>(std::move(socket));
  peer->start_reading();
  return peer;
}

std::size_t count_pos_quat(const raw::TcpPeer& peer) {
  return raw::count(peer.messages(), MessageKind::kPosQuat);
}

}  // namespace

TEST_CASE("tcp-only: cookie, then senders and types in the reference's order, then reports") {
  loopback::quiet_logs();
  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  server.start();
  auto peer = connect_raw(io, server.port());
  peer->send_cookie();
  REQUIRE(run_until(io, [&] { return count_pos_quat(*peer) >= 3; }));

  const auto& bytes = peer->received();
  const vrpn::Cookie cookie = vrpn::make_cookie();
  REQUIRE(bytes.size() > cookie.size());
  CHECK(std::equal(cookie.begin(), cookie.end(), bytes.begin()));  // "vrpn: ver. 07.38  0"

  const auto messages = peer->messages();
  std::vector<std::pair<std::int32_t, std::string>> senders;
  std::vector<std::string> types;
  for (const auto& m : messages) {
    if (m.kind == MessageKind::kSenderDescription) senders.emplace_back(m.id, m.name);
    if (m.kind == MessageKind::kTypeDescription) {
      CHECK(m.id == static_cast<std::int32_t>(types.size()));
      types.push_back(m.name);
    }
  }
  CHECK(raw::count(messages, MessageKind::kUdpDescription) == 0);  // TCP-only: none
  REQUIRE(senders.size() == 2);
  CHECK(senders[0] == std::make_pair(0, std::string("VRPN Control")));
  CHECK(senders[1] == std::make_pair(1, std::string("drone1")));
  CHECK(types == kReferenceTypes);
  // Every description precedes the first report; seqnos count from 0 by 1.
  for (std::size_t i = 0; i < messages.size(); ++i) {
    CHECK(messages[i].header.seqno == i);
    if (i < senders.size() + types.size()) CHECK(messages[i].kind != MessageKind::kPosQuat);
  }
  const auto& report = messages.back();
  CHECK(report.kind == MessageKind::kPosQuat);
  CHECK(report.sender == "drone1");
  CHECK(report.type == "vrpn_Tracker Pos_Quat");
  CHECK(report.header.length == 88);
  CHECK(report.header.sender == 1);
  CHECK(report.header.type == 4);
}

TEST_CASE("a ping for a served tracker is answered with a pong, others are not") {
  loopback::quiet_logs();
  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  server.start();
  auto peer = connect_raw(io, server.port());
  peer->send_cookie();
  auto& names = peer->encoder();
  const auto drone = *names.add_sender("drone1");
  const auto ghost = *names.add_sender("ghost");
  const auto ping = *names.add_type(vrpn::kPingType);
  const auto now = quadtrack::mocap::wall_time_now();
  peer->send_messages([&](vrpn::MessageWriter& w) {
    names.write_descriptions(w, now);
    names.write_user(w, vrpn::Channel::kTcp, now, ghost, ping, {});
    names.write_user(w, vrpn::Channel::kTcp, now, drone, ping, {});
  });
  REQUIRE(run_until(io, [&] { return raw::count(peer->messages(), MessageKind::kPong) >= 1; }));
  loopback::run_for(io, std::chrono::milliseconds(50));
  const auto messages = peer->messages();
  CHECK(raw::count(messages, MessageKind::kPong) == 1);
  for (const auto& m : messages) {
    if (m.kind != MessageKind::kPong) continue;
    CHECK(m.sender == "drone1");  // in the server's numbering
    CHECK(m.header.length == 24);
  }
  CHECK(server.counters().pings_answered == 1);
  // "ghost" was unknown: the server registered it and described it back (as the reference does).
  bool ghost_described = false;
  for (const auto& m : messages) {
    ghost_described |= m.kind == MessageKind::kSenderDescription && m.name == "ghost";
  }
  CHECK(ghost_described);
}

TEST_CASE("names a client describes are learned and described back to every link") {
  loopback::quiet_logs();
  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  server.start();
  auto first = connect_raw(io, server.port());
  auto second = connect_raw(io, server.port());
  first->send_cookie();
  second->send_cookie();
  REQUIRE(
      run_until(io, [&] { return count_pos_quat(*first) >= 1 && count_pos_quat(*second) >= 1; }));
  auto& names = first->encoder();
  const auto analog = *names.add_type("vrpn_Analog Channel");
  const auto known = *names.add_type(vrpn::kPosQuatType);
  const auto now = quadtrack::mocap::wall_time_now();
  first->send_messages([&](vrpn::MessageWriter& w) {
    names.write_type_description(w, now, analog);
    names.write_type_description(w, now, known);
  });
  const auto described = [](const raw::TcpPeer& peer) {
    std::vector<std::int32_t> ids;
    for (const auto& m : peer.messages()) {
      if (m.kind == MessageKind::kTypeDescription && m.name == "vrpn_Analog Channel") {
        ids.push_back(m.id);
      }
    }
    return ids;
  };
  REQUIRE(run_until(io, [&] { return !described(*first).empty() && !described(*second).empty(); }));
  // The next free type id, the same on both links; a known name is not repeated.
  CHECK(described(*first) == std::vector<std::int32_t>{18});
  CHECK(described(*second) == std::vector<std::int32_t>{18});
  CHECK(server.counters().names_learned == 1);
}

TEST_CASE("a cookie of another major version makes the server close the link") {
  loopback::quiet_logs();
  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  server.start();
  auto peer = connect_raw(io, server.port());
  peer->send_cookie("vrpn: ver. 08.00");
  REQUIRE(run_until(io, [&] { return peer->closed(); }));
  // It still wrote its own cookie first, and nothing after it.
  CHECK(peer->received().size() == vrpn::kCookieSize);
  CHECK(server.counters().rejected[vrpn::Error::kCookieMajorVersion] == 1);
  CHECK(server.link_count() == 0);

  // Another minor version is accepted.
  auto minor = connect_raw(io, server.port());
  minor->send_cookie("vrpn: ver. 07.30");
  REQUIRE(run_until(io, [&] { return count_pos_quat(*minor) >= 1; }));
}

TEST_CASE(
    "call-back: the server dials back, announces UDP, reports over UDP until an ICMP rejection "
    "drops the link") {
  loopback::quiet_logs();
  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  server.set_pose_source(loopback::fixed_source(loopback::world_pose(0.5, 0.25, 1.0, 0.0)));
  server.start();
  const auto loop = asio::ip::make_address_v4("127.0.0.1");

  asio::ip::tcp::acceptor listener(io, {loop, 0});
  std::unique_ptr<raw::TcpPeer> peer;
  listener.async_accept([&](asio::error_code error, asio::ip::tcp::socket socket) {
    if (!error) {
      peer = std::make_unique<raw::TcpPeer>(std::move(socket));
      peer->start_reading();
    }
  });
  asio::ip::udp::socket requester(io, {loop, 0});
  std::array<std::uint8_t, 32> request{};
  const auto size =
      vrpn::encode_connection_request("127.0.0.1", listener.local_endpoint().port(), request);
  REQUIRE(size == 11 + std::to_string(listener.local_endpoint().port()).size());  // "ip port\0"
  requester.send_to(asio::buffer(request.data(), size), {loop, server.port()});
  REQUIRE(run_until(io, [&] { return peer != nullptr; }));
  CHECK(peer->socket().remote_endpoint().address() == loop);
  CHECK(peer->socket().remote_endpoint().port() != server.port());  // from an ephemeral port
  peer->send_cookie();
  REQUIRE(run_until(io, [&] { return count_pos_quat(*peer) >= 2; }));
  auto messages = peer->messages();
  // Before the client's UDP_DESCRIPTION the reports go over TCP; the server's
  // own UDP_DESCRIPTION comes first, naming its inbound UDP port.
  REQUIRE(messages.size() > 3);
  CHECK(messages[0].kind == MessageKind::kUdpDescription);
  CHECK(messages[0].name == "127.0.0.1");
  CHECK(messages[0].id != 0);
  CHECK(messages[1].kind == MessageKind::kSenderDescription);

  // Announce a UDP port: the reports move there, in datagrams from an ephemeral port.
  asio::ip::udp::socket reports(io, {loop, 0});
  auto& names = peer->encoder();
  peer->send_messages([&](vrpn::MessageWriter& w) {
    names.write_udp_description(w, quadtrack::mocap::wall_time_now(),
                                reports.local_endpoint().port(), "127.0.0.1");
  });
  std::array<std::uint8_t, 2048> datagram{};
  asio::ip::udp::endpoint from;
  std::size_t received = 0;
  reports.async_receive_from(asio::buffer(datagram), from,
                             [&](asio::error_code error, std::size_t n) {
                               if (!error) received = n;
                             });
  REQUIRE(run_until(io, [&] { return received > 0; }));
  CHECK(received == 88);  // one Pos_Quat per cycle: one tracker, one sensor
  CHECK(from.address() == loop);
  CHECK(from.port() != server.port());
  // The datagram's ids are the TCP channel's.
  const auto report = vrpn::frame_datagram_message({datagram.data(), received});
  REQUIRE(report.status == vrpn::FrameStatus::kMessage);
  CHECK(report.message.header.sender == 1);
  CHECK(report.message.header.type == 4);
  vrpn::PosQuat pos_quat;
  REQUIRE(vrpn::decode_pos_quat(report.message.payload, pos_quat) == vrpn::Error::kNone);
  CHECK(pos_quat.pos == vrpn::Vector3{0.5, 0.25, 1.0});

  // Closing the UDP port makes the kernel answer with ICMP port-unreachable:
  // the server's next send fails and it closes the whole link (docs/protocols/vrpn.md §12).
  reports.close();
  REQUIRE(run_until(io, [&] { return peer->closed(); }));
  CHECK(server.counters().drops_udp_error == 1);
  CHECK(server.link_count() == 0);
}

TEST_CASE("malformed or foreign call-back requests are ignored and counted") {
  loopback::quiet_logs();
  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  server.start();
  const auto loop = asio::ip::make_address_v4("127.0.0.1");
  asio::ip::udp::socket requester(io, {loop, 0});
  const auto send = [&](std::string_view text) {
    requester.send_to(asio::buffer(text.data(), text.size()), {loop, server.port()});
  };
  send(std::string_view("127.0.0.1 80\0", 13));       // privileged port
  send(std::string_view("no-dash.host 5000\0", 18));  // '-' in the host
  send("garbage");
  send(std::string_view("127.0.0.2 5000\0", 15));  // not the sender's address
  REQUIRE(run_until(io, [&] { return server.counters().requests == 4; }));
  CHECK(server.counters().requests_ignored == 4);
  CHECK(server.counters().callbacks_failed == 0);
  CHECK(server.link_count() == 0);
}
