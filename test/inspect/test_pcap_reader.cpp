#include <pcap/pcap.h>
#include <unistd.h>

#include <array>
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>
#include <string>
#include <utility>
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

// A pcap of one UDP datagram per timestamp (Linux cooked frames), written by
// libpcap itself at the given precision; `fraction` is in that precision's unit.
void write_udp_pcap(const std::string& path, int precision,
                    const std::vector<std::pair<long, long>>& stamps) {
  pcap_t* pcap =
      pcap_open_dead_with_tstamp_precision(DLT_LINUX_SLL, 65535, static_cast<u_int>(precision));
  REQUIRE(pcap != nullptr);
  pcap_dumper_t* dumper = pcap_dump_open(pcap, path.c_str());
  REQUIRE(dumper != nullptr);
  std::array<std::uint8_t, 16 + 20 + 8 + 4> frame{};
  frame[14] = 0x08;  // SLL protocol: IPv4
  std::uint8_t* ip = frame.data() + 16;
  ip[0] = 0x45;
  ip[3] = 20 + 8 + 4;  // total length
  ip[8] = 64;
  ip[9] = 17;  // UDP
  ip[12] = ip[16] = 127;
  ip[15] = ip[19] = 1;
  std::uint8_t* udp = ip + 20;
  udp[0] = 0x15, udp[1] = 0xb4;  // 5556
  udp[2] = 0x15, udp[3] = 0xb3;
  udp[5] = 8 + 4;
  for (const auto& [sec, fraction] : stamps) {
    pcap_pkthdr header{};
    header.ts.tv_sec = sec;
    header.ts.tv_usec = fraction;
    header.caplen = header.len = static_cast<bpf_u_int32>(frame.size());
    pcap_dump(reinterpret_cast<u_char*>(dumper), &header, frame.data());
  }
  pcap_dump_close(dumper);
  pcap_close(pcap);
}

std::vector<std::pair<std::int64_t, std::int64_t>> read_stamps(const std::string& path) {
  std::string error;
  auto reader = PcapReader::open(path, error);
  INFO(error);
  REQUIRE(reader);
  std::vector<std::pair<std::int64_t, std::int64_t>> out;
  CapturedPacket packet;
  while (reader->next(packet)) {
    CHECK(packet.destination.port == 5555);
    CHECK(packet.payload.size() == 4);
    out.emplace_back(packet.ts_sec, packet.ts_nsec);
  }
  return out;
}

std::string temp_path(const char* name) {
  return (std::filesystem::temp_directory_path() /
          (std::string("quadtrack-pcap-") + std::to_string(::getpid()) + "-" + name))
      .string();
}

}  // namespace

TEST_CASE("pcap reader reads the link layers tcpdump writes - at either precision") {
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

TEST_CASE("pcap reader keeps nanosecond timestamps - and reads microsecond files exactly") {
  const std::string nano = temp_path("nano.pcap");
  write_udp_pcap(nano, PCAP_TSTAMP_PRECISION_NANO,
                 {{1700000000, 123456789}, {1700000000, 123456790}, {1700000001, 999999999}});
  CHECK(read_stamps(nano) ==
        std::vector<std::pair<std::int64_t, std::int64_t>>{
            {1700000000, 123456789}, {1700000000, 123456790}, {1700000001, 999999999}});
  const std::string micro = temp_path("micro.pcap");
  write_udp_pcap(micro, PCAP_TSTAMP_PRECISION_MICRO, {{1700000000, 123456}, {1700000002, 999999}});
  CHECK(read_stamps(micro) == std::vector<std::pair<std::int64_t, std::int64_t>>{
                                  {1700000000, 123456000}, {1700000002, 999999000}});
  std::remove(nano.c_str());
  std::remove(micro.c_str());
}

TEST_CASE("pcap reader carries a sub-second field of a second or more into the seconds") {
  // Nothing stops a file from holding usec >= 10^6 or a negative one (the pcap
  // fuzz target wrote such); consumers print ts_nsec as the digits after the point.
  const std::string micro = temp_path("micro-overflow.pcap");
  write_udp_pcap(micro, PCAP_TSTAMP_PRECISION_MICRO, {{1700000000, 1500000}, {1700000000, -1}});
  CHECK(read_stamps(micro) == std::vector<std::pair<std::int64_t, std::int64_t>>{
                                  {1700000001, 500000000}, {1699999999, 999999000}});
  const std::string nano = temp_path("nano-overflow.pcap");
  write_udp_pcap(nano, PCAP_TSTAMP_PRECISION_NANO, {{1700000000, 2000000001}});
  CHECK(read_stamps(nano) == std::vector<std::pair<std::int64_t, std::int64_t>>{{1700000002, 1}});
  std::remove(micro.c_str());
  std::remove(nano.c_str());
}

TEST_CASE("pcap reader reads a capture in memory as from its file") {
  const std::string path = QUADTRACK_DATA_DIR "/vrpn/f_raw_tcp.pcap";
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  REQUIRE(bytes.size() > 1000);
  std::string error;
  auto file = PcapReader::open(path, error);
  auto memory = PcapReader::open_memory(bytes, error);
  REQUIRE(file);
  REQUIRE(memory);
  CapturedPacket a, b;
  std::size_t packets = 0;
  while (file->next(a)) {
    REQUIRE(memory->next(b));
    CHECK((a.frame == b.frame && a.ts_sec == b.ts_sec && a.ts_nsec == b.ts_nsec &&
           a.source == b.source && a.destination == b.destination &&
           std::equal(a.payload.begin(), a.payload.end(), b.payload.begin(), b.payload.end())));
    ++packets;
  }
  CHECK_FALSE(memory->next(b));
  CHECK(packets > 100);
  // A truncated header and no bytes at all: refused with a reason.
  CHECK_FALSE(PcapReader::open_memory(std::span(bytes).first(10), error));
  CHECK_FALSE(error.empty());
  CHECK_FALSE(PcapReader::open_memory({}, error));
}
