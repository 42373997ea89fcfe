// The simulator's server against the reference server's own bytes: the
// reference client's TCP stream from a capture is replayed to our server,
// and what our server answers must be what the reference server answered,
// message by message (lengths, ids, seqnos and payload bytes; only the
// times, the UDP port numbers and the report values may differ).
#include <catch2/catch.hpp>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>

#include "loopback.hpp"
#include "quadtrack/inspect/vrpn_capture.hpp"
#include "quadtrack/mocap/vrpn_connection_request.hpp"
#include "raw_peer.hpp"

using namespace quadtrack;
namespace vrpn = quadtrack::mocap::vrpn;
using loopback::run_until;
using vrpn::MessageKind;

namespace {

struct Recorded {
  std::vector<std::uint8_t> client_bytes;  // the reference client's TCP stream, cookie included
  std::vector<std::uint8_t> server_bytes;  // the reference server's TCP stream, cookie included
  std::vector<raw::Message> server;        // the reference server's TCP messages, in order
};

Recorded record(const std::string& file) {
  Recorded recorded;
  const std::string path = QUADTRACK_DATA_DIR "/vrpn/" + file;
  std::string error;
  auto reader = inspect::PcapReader::open(path, error);
  REQUIRE(reader);
  // Pass 1: the server's messages on link 0, and its TCP endpoint.
  std::optional<inspect::Endpoint> server_end;
  inspect::VrpnCapture capture(3883);
  const auto handler = [&](const inspect::VrpnEvent& event) {
    if (event.link != 0 || event.channel != vrpn::Channel::kTcp) return;
    if (event.kind != inspect::VrpnEvent::Kind::kMessage || !event.from_server) return;
    if (!server_end) server_end = event.source;
    const auto& d = *event.message;
    raw::Message m;
    m.kind = d.kind;
    m.header = d.header;
    m.sender = std::string(d.sender);
    m.type = std::string(d.type);
    m.payload.assign(d.payload.begin(), d.payload.end());
    recorded.server.push_back(m);
  };
  inspect::CapturedPacket packet;
  while (reader->next(packet)) capture.feed(packet, handler);
  REQUIRE(server_end);
  // Pass 2: the bytes each side sent on that link (no
  // retransmissions on loopback), cookie included.
  reader = inspect::PcapReader::open(path, error);
  REQUIRE(reader);
  while (reader->next(packet)) {
    if (packet.transport != inspect::Transport::kTcp) continue;
    if (packet.destination == *server_end) {
      recorded.client_bytes.insert(recorded.client_bytes.end(), packet.payload.begin(),
                                   packet.payload.end());
    } else if (packet.source == *server_end) {
      recorded.server_bytes.insert(recorded.server_bytes.end(), packet.payload.begin(),
                                   packet.payload.end());
    }
  }
  return recorded;
}

std::string describe(const raw::Message& m) {
  std::ostringstream out;
  out << vrpn::to_string(m.kind) << " len=" << m.header.length << " sender=" << m.header.sender
      << " type=" << m.header.type << " seq=" << m.header.seqno << " '"
      << std::string(m.payload.begin(), m.payload.end()) << "'";
  return out.str();
}

std::vector<raw::Message> without_reports(const std::vector<raw::Message>& messages) {
  std::vector<raw::Message> rest;
  for (const auto& m : messages) {
    if (m.kind != MessageKind::kPosQuat && m.kind != MessageKind::kVelocity &&
        m.kind != MessageKind::kAcceleration) {
      rest.push_back(m);
    }
  }
  return rest;
}

}  // namespace

TEST_CASE("tcp-only: our server answers the reference client as the reference server did") {
  loopback::quiet_logs();
  const Recorded reference = record("c_tcp_only_vel_acc.pcap");
  REQUIRE(reference.client_bytes.size() > vrpn::kCookieSize);
  REQUIRE(!reference.server.empty());

  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  server.start();
  asio::ip::tcp::socket socket(io);
  socket.connect({asio::ip::make_address_v4("127.0.0.1"), server.port()});
  raw::TcpPeer peer(std::move(socket));
  peer.start_reading();
  peer.send(reference.client_bytes);
  const auto expected = without_reports(reference.server);
  REQUIRE(
      run_until(io, [&] { return without_reports(peer.messages()).size() >= expected.size(); }));
  loopback::run_for(io, std::chrono::milliseconds(50));  // nothing more may come
  const auto ours = without_reports(peer.messages());
  INFO(expected.size() << " set-up messages from the reference server");
  REQUIRE(ours.size() == expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    INFO("reference: " << describe(expected[i]));
    INFO("ours:      " << describe(ours[i]));
    CHECK(ours[i].kind == expected[i].kind);
    CHECK(ours[i].header.length == expected[i].header.length);
    CHECK(ours[i].header.sender == expected[i].header.sender);
    CHECK(ours[i].header.type == expected[i].header.type);
    CHECK(ours[i].payload == expected[i].payload);
  }
  // The reports themselves: same layout and ids (their values are the trajectory's).
  const auto first_report =
      std::find_if(reference.server.begin(), reference.server.end(),
                   [](const auto& m) { return m.kind == MessageKind::kPosQuat; });
  REQUIRE(first_report != reference.server.end());
  bool checked = false;
  for (const auto& m : peer.messages()) {
    if (m.kind != MessageKind::kPosQuat) continue;
    CHECK(m.header.length == first_report->header.length);
    CHECK(m.header.sender == first_report->header.sender);
    CHECK(m.header.type == first_report->header.type);
    checked = true;
  }
  CHECK(checked);
}

TEST_CASE("call-back: our server answers vrpn_print_devices as the reference server did") {
  loopback::quiet_logs();
  Recorded reference = record("a_full_session_udp.pcap");
  REQUIRE(reference.client_bytes.size() > vrpn::kCookieSize + vrpn::kHeaderSize);
  const auto loop = asio::ip::make_address_v4("127.0.0.1");

  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  server.start();
  asio::ip::tcp::acceptor listener(io, {loop, 0});
  std::unique_ptr<raw::TcpPeer> peer;
  listener.async_accept([&](asio::error_code error, asio::ip::tcp::socket socket) {
    if (!error) peer = std::make_unique<raw::TcpPeer>(std::move(socket));
  });
  asio::ip::udp::socket requester(io, {loop, 0});
  std::array<std::uint8_t, 32> request{};
  const auto size =
      vrpn::encode_connection_request("127.0.0.1", listener.local_endpoint().port(), request);
  requester.send_to(asio::buffer(request.data(), size), {loop, server.port()});
  REQUIRE(run_until(io, [&] { return peer != nullptr; }));
  peer->start_reading();

  // The client's first message is its UDP_DESCRIPTION: point it at our own
  // open socket (the capture's port is not ours), then replay everything.
  asio::ip::udp::socket reports(io, {loop, 0});
  auto& bytes = reference.client_bytes;
  const auto first = vrpn::read_header(std::span<const std::uint8_t, vrpn::kHeaderSize>(
      bytes.data() + vrpn::kCookieSize, vrpn::kHeaderSize));
  REQUIRE(first.type == vrpn::system_type::kUdpDescription);
  vrpn::MessageHeader patched = first;
  patched.sender = reports.local_endpoint().port();
  vrpn::write_header(patched, std::span<std::uint8_t, vrpn::kHeaderSize>(
                                  bytes.data() + vrpn::kCookieSize, vrpn::kHeaderSize));
  peer->send(bytes);

  const auto expected = without_reports(reference.server);
  REQUIRE(
      run_until(io, [&] { return without_reports(peer->messages()).size() >= expected.size(); }));
  loopback::run_for(io, std::chrono::milliseconds(50));
  const auto ours = without_reports(peer->messages());
  INFO(expected.size() << " set-up messages from the reference server");
  REQUIRE(ours.size() == expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    INFO("reference: " << describe(expected[i]));
    INFO("ours:      " << describe(ours[i]));
    CHECK(ours[i].kind == expected[i].kind);
    CHECK(ours[i].header.length == expected[i].header.length);
    if (expected[i].kind != MessageKind::kUdpDescription) {  // its sender is a port number
      CHECK(ours[i].header.sender == expected[i].header.sender);
    }
    CHECK(ours[i].header.type == expected[i].header.type);
    CHECK(ours[i].payload == expected[i].payload);
  }
  CHECK(server.counters().reports_udp > 0);
}

TEST_CASE("the client reads the reference server's TCP stream as the reference client did") {
  loopback::quiet_logs();
  const Recorded reference = record("c_tcp_only_vel_acc.pcap");
  // What the reference client decoded: kind,tv_sec,tv_usec,sensor,a0..a2,q0..q3,dt.
  struct Row {
    std::uint32_t sec, usec;
    std::int32_t sensor;
    std::array<double, 3> pos;
    std::array<double, 4> quat;
  };
  std::vector<Row> rows;
  std::ifstream csv(QUADTRACK_DATA_DIR "/vrpn/c_client_decoded.csv");
  REQUIRE(csv);
  std::string line;
  std::getline(csv, line);  // header
  while (std::getline(csv, line)) {
    if (line.rfind("pos,", 0) != 0) continue;
    std::vector<std::string> cells;
    std::stringstream fields(line);
    for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
    REQUIRE(cells.size() >= 11);
    const auto number = [&](std::size_t i) { return std::strtod(cells[i].c_str(), nullptr); };
    rows.push_back({static_cast<std::uint32_t>(std::stoul(cells[1])),
                    static_cast<std::uint32_t>(std::stoul(cells[2])),
                    std::stoi(cells[3]),
                    {number(4), number(5), number(6)},
                    {number(7), number(8), number(9), number(10)}});
  }
  REQUIRE(rows.size() >= 100);

  asio::io_context io;
  asio::ip::tcp::acceptor acceptor(io, {asio::ip::make_address_v4("127.0.0.1"), 0});
  std::unique_ptr<raw::TcpPeer> fake;
  acceptor.async_accept([&](asio::error_code error, asio::ip::tcp::socket socket) {
    if (error) return;
    fake = std::make_unique<raw::TcpPeer>(std::move(socket));
    fake->start_reading();
    fake->send(reference.server_bytes);  // the whole recorded session at once
  });
  mocap::VrpnClient client(io, loopback::client_settings(acceptor.local_endpoint().port(), true));
  std::vector<mocap::TrackedPose> poses;
  client.on_pose([&](std::size_t, const mocap::TrackedPose& pose) { poses.push_back(pose); });
  client.start();
  REQUIRE(run_until(io, [&] { return poses.size() >= 400; }));
  loopback::run_for(io, std::chrono::milliseconds(20));
  // The capture holds 400 Pos_Quat on TCP (docs/protocols/vrpn.md §10); the reference client
  // logged all but the last, which was in flight when it stopped.
  REQUIRE(poses.size() == 400);
  REQUIRE(rows.size() == 399);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    INFO("report " << i);
    CHECK(poses[i].server_time.sec == rows[i].sec);
    CHECK(poses[i].server_time.usec == rows[i].usec);
    CHECK(poses[i].sensor == rows[i].sensor);
    CHECK(poses[i].position == rows[i].pos);  // z-up, no offset: bit for bit
    for (int k = 0; k < 4; ++k) {
      CHECK(poses[i].orientation[k] == Approx(rows[i].quat[k]).margin(1e-15));
    }
    CHECK(poses[i].channel == vrpn::Channel::kTcp);
  }
  const auto c = client.counters();
  CHECK(c.rejected_total() == 0);
  CHECK(c.velocity_reports == 400);
  CHECK(c.acceleration_reports == 400);
}
