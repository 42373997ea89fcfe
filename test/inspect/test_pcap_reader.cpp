#include <catch2/catch.hpp>

#include "quadtrack/inspect/pcap_reader.hpp"

using namespace quadtrack::inspect;

TEST_CASE("pcap reader walks the VRPN capture's UDP and TCP packets") {
  std::string error;
  auto reader =
      PcapReader::open(QUADTRACK_DATA_DIR "/vrpn/a_full_session_udp.pcap", error);
  REQUIRE(reader);
  CapturedPacket packet;
  int udp = 0, tcp = 0, syn = 0;
  bool saw_3883 = false;
  while (reader->next(packet)) {
    (packet.transport == Transport::kUdp ? udp : tcp)++;
    if (packet.tcp_flags & tcp_flags::kSyn) ++syn;
    if (packet.destination.port == 3883 || packet.source.port == 3883) saw_3883 = true;
    CHECK(packet.source.ipv4 == 0x7f000001);
  }
  CHECK(udp > 10);
  CHECK(tcp > 5);
  CHECK(syn >= 2);  // SYN and SYN-ACK of the call-back connection
  CHECK(saw_3883);
  CHECK(Endpoint{0x7f000001, 3883}.to_string() == "127.0.0.1:3883");
}

TEST_CASE("pcap reader reports a missing file") {
  std::string error;
  CHECK_FALSE(PcapReader::open("/nonexistent.pcap", error));
  CHECK_FALSE(error.empty());
}
