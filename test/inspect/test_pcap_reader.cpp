#include <pcap/pcap.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "quadtrack/inspect/pcap_reader.hpp"

using namespace quadtrack::inspect;

TEST_CASE("pcap reader walks the VRPN capture's UDP and TCP packets") {
  std::string error;
  auto reader = PcapReader::open(QUADTRACK_DATA_DIR "/vrpn/a_full_session_udp.pcap", error);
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

namespace {

// One UDP datagram 10.0.0.1:1000 -> 10.0.0.2:2000 ("hi") at 7 s + `fraction`
// (ns or us by `precision`), behind the link header `link` of `link_type`.
std::string write_one(const std::string& path, int link_type, std::vector<u_char> link,
                      unsigned precision, long fraction) {
  pcap_t* dead = pcap_open_dead_with_tstamp_precision(link_type, 65535, precision);
  pcap_dumper_t* dumper = pcap_dump_open(dead, path.c_str());
  std::vector<u_char> frame = std::move(link);
  const u_char ip_udp[] = {0x45, 0,  0, 30, 0, 1,    0x40, 0,    64,   17, 0,  0, 10, 0,   0,
                           1,    10, 0, 0,  2, 0x03, 0xe8, 0x07, 0xd0, 0,  10, 0, 0,  'h', 'i'};
  frame.insert(frame.end(), ip_udp, ip_udp + sizeof ip_udp);
  pcap_pkthdr h{};
  h.ts.tv_sec = 7;
  h.ts.tv_usec = static_cast<suseconds_t>(fraction);
  h.caplen = h.len = static_cast<bpf_u_int32>(frame.size());
  pcap_dump(reinterpret_cast<u_char*>(dumper), &h, frame.data());
  pcap_dump_close(dumper);
  pcap_close(dead);
  return path;
}

}  // namespace

TEST_CASE("pcap reader keeps nanoseconds - and reads the link layers tcpdump writes") {
  const std::string dir =
      std::filesystem::temp_directory_path() / ("quadtrack-pcap-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  struct Link {
    const char* name;
    int type;
    std::vector<u_char> header;
  };
  const std::vector<Link> links = {
      {"ethernet", DLT_EN10MB, {2, 0, 0, 0, 0, 1, 2, 0, 0, 0, 0, 2, 0x08, 0x00}},
      {"ethernet with a VLAN tag",
       DLT_EN10MB,
       {2, 0, 0, 0, 0, 1, 2, 0, 0, 0, 0, 2, 0x81, 0x00, 0, 5, 0x08, 0x00}},
      {"linux cooked v1", DLT_LINUX_SLL, {0, 0, 3, 4, 0, 6, 0, 0, 0, 0, 0, 0, 0, 0, 0x08, 0x00}},
      {"linux cooked v2", DLT_LINUX_SLL2, {0x08, 0x00, 0, 0, 0, 0, 0, 1, 3, 4,
                                           0,    6,    0, 0, 0, 0, 0, 0, 0, 0}},
      {"bsd loopback", DLT_NULL, {2, 0, 0, 0}},
      {"openbsd loopback", DLT_LOOP, {0, 0, 0, 2}},
      {"raw ip", DLT_RAW, {}},
  };
  for (const auto& link : links) {
    for (const bool nano : {true, false}) {
      INFO(link.name << (nano ? " (ns)" : " (us)"));
      const std::string path =
          write_one(dir + "/one.pcap", link.type, link.header,
                    nano ? PCAP_TSTAMP_PRECISION_NANO : PCAP_TSTAMP_PRECISION_MICRO,
                    nano ? 123456789 : 123456);
      std::string error;
      auto reader = PcapReader::open(path, error);
      REQUIRE(reader);
      CapturedPacket p;
      REQUIRE(reader->next(p));
      CHECK(p.ts_sec == 7);
      CHECK(p.ts_nsec == (nano ? 123456789 : 123456000));
      CHECK(p.ts_usec == 123456);
      CHECK(p.source.to_string() == "10.0.0.1:1000");
      CHECK(p.destination.to_string() == "10.0.0.2:2000");
      CHECK(std::string(p.payload.begin(), p.payload.end()) == "hi");
      CHECK_FALSE(reader->next(p));
      CHECK(reader->error().empty());
    }
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("pcap reader says why a truncated file ends") {
  const std::string dir =
      std::filesystem::temp_directory_path() / ("quadtrack-pcap-cut-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = write_one(dir + "/one.pcap", DLT_RAW, {}, PCAP_TSTAMP_PRECISION_NANO, 5);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 3);
  std::string error;
  auto reader = PcapReader::open(path, error);
  REQUIRE(reader);
  CapturedPacket p;
  CHECK_FALSE(reader->next(p));
  CHECK(reader->error().find("truncated") != std::string::npos);
  std::filesystem::remove_all(dir);
}
