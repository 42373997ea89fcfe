// VrpnCapture beyond its 64 kept links: the links it forgets to bound memory
// must still count in its totals (found by the pcap fuzz target's invariant
// "decoder.messages == messages reported").
#include <array>
#include <catch2/catch.hpp>
#include <cstdint>
#include <vector>

#include "quadtrack/inspect/vrpn_capture.hpp"
#include "quadtrack/mocap/vrpn_cookie.hpp"
#include "quadtrack/mocap/vrpn_message.hpp"
#include "quadtrack/mocap/vrpn_system.hpp"

using namespace quadtrack;

TEST_CASE("links the capture forgets still count in its message totals") {
  namespace vrpn = mocap::vrpn;
  // What a server sends first on each link: its cookie and one sender description.
  std::vector<std::uint8_t> hello(vrpn::kCookieSize);
  const auto cookie = vrpn::make_cookie();
  std::copy(cookie.begin(), cookie.end(), hello.begin());
  std::array<std::uint8_t, 256> buffer{};
  vrpn::MessageWriter writer(buffer);
  REQUIRE(vrpn::write_name_description(writer, vrpn::system_type::kSenderDescription, {1, 0}, 0, 0,
                                       "VRPN Control"));
  hello.insert(hello.end(), writer.data().begin(), writer.data().end());

  constexpr int kLinks = 70;  // more than VrpnCapture keeps
  inspect::VrpnCapture capture;
  std::uint64_t messages = 0;
  const auto handler = [&](const inspect::VrpnEvent& event) {
    if (event.kind == inspect::VrpnEvent::Kind::kMessage) ++messages;
  };
  for (int i = 0; i < kLinks; ++i) {
    const inspect::Endpoint client{0x7f000001, static_cast<std::uint16_t>(40000 + i)};
    const inspect::Endpoint server{0x7f000001, 3883};
    inspect::CapturedPacket syn;
    syn.frame = 3 * i + 1;
    syn.transport = inspect::Transport::kTcp;
    syn.source = client;
    syn.destination = server;
    syn.tcp_sequence = 100;
    syn.tcp_flags = inspect::tcp_flags::kSyn;
    capture.feed(syn, handler);
    inspect::CapturedPacket syn_ack = syn;
    syn_ack.frame = 3 * i + 2;
    syn_ack.source = server;
    syn_ack.destination = client;
    syn_ack.tcp_sequence = 500;
    syn_ack.tcp_flags = inspect::tcp_flags::kSyn | inspect::tcp_flags::kAck;
    capture.feed(syn_ack, handler);
    inspect::CapturedPacket data = syn_ack;
    data.frame = 3 * i + 3;
    data.tcp_sequence = 501;
    data.tcp_flags = inspect::tcp_flags::kAck | inspect::tcp_flags::kPsh;
    data.payload = hello;
    capture.feed(data, handler);
  }
  capture.finish(handler);
  const auto counters = capture.counters();
  CHECK(messages == kLinks);
  CHECK(counters.links == kLinks);
  CHECK(counters.links_forgotten == kLinks - 64);
  CHECK(counters.decoder.messages == messages);
  CHECK(counters.decoder.kind(vrpn::MessageKind::kSenderDescription) == messages);
}
