#include <pcap/pcap.h>

#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "quadtrack/ardrone/at_encoder.hpp"
#include "quadtrack/ardrone/navdata_encoder.hpp"
#include "quadtrack/inspect/dissector.hpp"

using namespace quadtrack;
using namespace quadtrack::ardrone;

namespace {
using Bytes = std::vector<std::uint8_t>;

constexpr std::uint32_t kClient = 0x7f000001;  // 127.0.0.1
constexpr std::uint32_t kDrone = 0x7f000002;   // 127.0.0.2

void be16(Bytes& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v >> 8));
  b.push_back(static_cast<std::uint8_t>(v));
}
void be32(Bytes& b, std::uint32_t v) {
  be16(b, static_cast<std::uint16_t>(v >> 16));
  be16(b, static_cast<std::uint16_t>(v));
}

// Ethernet II / IPv4 / UDP frame around `payload`.
Bytes udp_frame(std::uint32_t src, std::uint16_t sport, std::uint32_t dst, std::uint16_t dport,
                std::span<const std::uint8_t> payload) {
  Bytes f(12, 0);  // MAC addresses
  be16(f, 0x0800);
  be16(f, 0x4500);  // version 4, IHL 5
  be16(f, static_cast<std::uint16_t>(20 + 8 + payload.size()));
  be32(f, 0);  // id, flags, fragment offset
  f.push_back(64);
  f.push_back(17);  // UDP
  be16(f, 0);       // header checksum (not checked)
  be32(f, src);
  be32(f, dst);
  be16(f, sport);
  be16(f, dport);
  be16(f, static_cast<std::uint16_t>(8 + payload.size()));
  be16(f, 0);
  f.insert(f.end(), payload.begin(), payload.end());
  return f;
}

class PcapFile {
 public:
  explicit PcapFile(const std::string& path) : path_(path) {
    pcap_ = pcap_open_dead(DLT_EN10MB, 65535);
    dumper_ = pcap_dump_open(pcap_, path.c_str());
    REQUIRE(dumper_ != nullptr);
  }
  void add(const Bytes& frame) {
    pcap_pkthdr header{};
    header.ts.tv_sec = 1700000000;
    header.ts.tv_usec = static_cast<int>(30000 * ++count_);
    header.caplen = header.len = static_cast<bpf_u_int32>(frame.size());
    pcap_dump(reinterpret_cast<u_char*>(dumper_), &header, frame.data());
  }
  void close() {
    pcap_dump_close(dumper_);
    pcap_close(pcap_);
  }

 private:
  std::string path_;
  pcap_t* pcap_ = nullptr;
  pcap_dumper_t* dumper_ = nullptr;
  int count_ = 0;
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::span<const std::uint8_t> as_bytes(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}
}  // namespace

TEST_CASE("the AR.Drone dissector decodes a capture into JSON lines") {
  const std::string path = QUADTRACK_BINARY_DIR "/test_inspect_ardrone.pcap";
  // Non-default ports, as a test against the fake drone on ephemeral ports would use.
  inspect::Options options;
  options.json = true;
  options.at_port = 45556;
  options.navdata_port = 45554;

  PcapFile pcap(path);
  const std::uint8_t trigger[] = {1};
  pcap.add(udp_frame(kClient, 40001, kDrone, 45554, trigger));
  NavdataWriter writer;
  pcap.add(udp_frame(kDrone, 45554, kClient, 40001, writer.bootstrap(0x4f800c10u, 1)));
  AtBatch batch;
  batch.ref(1, ref_bits::kFly);
  batch.pcmd(2, Pcmd{pcmd_flags::kProgressive, 0.0f, -0.3f, 0.0f, 0.0f});
  pcap.add(udp_frame(kClient, 40000, kDrone, 45556, batch.bytes()));
  batch.clear();
  batch.config(3, "general:navdata_demo", ConfigValue::boolean(true));
  pcap.add(udp_frame(kClient, 40000, kDrone, 45556, batch.bytes()));
  pcap.add(udp_frame(kClient, 40000, kDrone, 45556, as_bytes("AT*REF=4,29x\rAT*COMWDG=5\r")));

  NavdataDemo demo;
  demo.ctrl_state = make_ctrl_state(CtrlState::kHovering);
  demo.battery_pct = 50;
  demo.altitude_mm = 1250;
  pcap.add(udp_frame(kDrone, 45554, kClient, 40001, writer.demo_packet(0x4f800491u, 7, demo)));
  Bytes corrupt(writer.bytes().begin(), writer.bytes().end());
  corrupt[30] ^= 0xff;
  pcap.add(udp_frame(kDrone, 45554, kClient, 40001, corrupt));
  pcap.add(udp_frame(kDrone, 45554, kClient, 40001, writer.full_packet(0x4f8000d0u, 8, demo, 0)));
  const std::uint8_t other[] = {9, 9};
  pcap.add(udp_frame(kClient, 50000, kDrone, 3883, other));  // not ours
  pcap.close();

  std::string error;
  auto reader = inspect::PcapReader::open(path, error);
  REQUIRE(reader);
  auto dissector = inspect::make_ardrone_dissector(options);
  std::ostringstream out, log;
  inspect::CapturedPacket packet;
  int claimed = 0;
  while (reader->next(packet)) claimed += dissector->feed(packet, out) ? 1 : 0;
  dissector->finish(out, log);
  CHECK(claimed == 8);

  const auto lines = lines_of(out.str());
  REQUIRE(lines.size() == 10);  // trigger, bootstrap, 2 + 1 + 2 AT, 3 navdata
  for (const auto& line : lines) {
    CHECK(line.front() == '{');
    CHECK(line.back() == '}');
  }
  CHECK(lines[0].find("\"protocol\":\"navdata_trigger\"") != std::string::npos);
  CHECK(lines[0].find("\"src\":\"127.0.0.1:40001\"") != std::string::npos);

  const std::string& boot = lines[1];
  CHECK(boot.find("\"protocol\":\"navdata\"") != std::string::npos);
  CHECK(boot.find("\"sequence\":1,") != std::string::npos);
  CHECK(boot.find("\"state\":1333791760,") != std::string::npos);  // 0x4f800c10
  CHECK(boot.find("\"navdata_bootstrap\"") != std::string::npos);
  CHECK(boot.find("\"ctrl_state\":null") != std::string::npos);
  CHECK(boot.find("\"battery_pct\":null") != std::string::npos);
  CHECK(boot.find("\"options\":[65535]") != std::string::npos);
  CHECK(boot.find("\"checksum_ok\":true") != std::string::npos);

  CHECK(lines[2].find("\"command\":\"REF\",\"sequence\":1,\"args\":[290718208],\"takeoff\":true") !=
        std::string::npos);
  CHECK(lines[3].find("\"command\":\"PCMD\",\"sequence\":2,\"args\":[1,0,-1097229926,0,0]") !=
        std::string::npos);
  CHECK(lines[3].find("\"pitch\":-0.3,") != std::string::npos);
  CHECK(lines[4].find("\"key\":\"general:navdata_demo\",\"value\":\"TRUE\"") != std::string::npos);
  CHECK(lines[5].find("\"error\":\"bad_integer\",\"text\":\"AT*REF=4,29x\"") != std::string::npos);
  CHECK(lines[6].find("\"command\":\"COMWDG\",\"sequence\":5") != std::string::npos);

  const std::string& nav = lines[7];
  CHECK(nav.find("\"sequence\":7,") != std::string::npos);
  CHECK(nav.find("\"state\":1333789841,") != std::string::npos);  // 0x4f800491
  CHECK(nav.find("\"ctrl_state\":\"hovering\"") != std::string::npos);
  CHECK(nav.find("\"battery_pct\":50,") != std::string::npos);
  CHECK(nav.find("\"altitude_m\":1.25,") != std::string::npos);
  CHECK(nav.find("\"options\":[0,16,65535]") != std::string::npos);
  CHECK(nav.find("\"checksum_ok\":true") != std::string::npos);

  CHECK(lines[8].find("\"error\":\"bad_checksum\"") != std::string::npos);
  CHECK(lines[8].find("\"checksum_ok\":false") != std::string::npos);
  CHECK(lines[9].find("\"sequence\":8,") != std::string::npos);
  CHECK(lines[9].find("\"size\":2120") != std::string::npos);
  CHECK(lines[9].find("\"ctrl_state\":\"hovering\"") != std::string::npos);

  const std::string counters = log.str();
  CHECK(counters.find("3 AT datagrams, 4 commands, 1 rejected (bad_integer: 1)") !=
        std::string::npos);
  CHECK(counters.find("4 navdata packets, 1 rejected (bad_checksum: 1)") != std::string::npos);
  CHECK(counters.find("1 navdata triggers") != std::string::npos);
}

TEST_CASE("text lines carry the same fields") {
  inspect::Options options;  // default ports, text output
  NavdataWriter writer;
  NavdataDemo demo;
  demo.ctrl_state = make_ctrl_state(CtrlState::kLanded);
  demo.battery_pct = 64;
  inspect::CapturedPacket packet;
  packet.frame = 3;
  packet.source = {kDrone, 5554};
  packet.destination = {kClient, 40001};
  packet.payload =
      writer.demo_packet(state_bits::kNavdataDemo | state_bits::kComWatchdog, 12, demo);
  auto dissector = inspect::make_ardrone_dissector(options);
  std::ostringstream out;
  REQUIRE(dissector->feed(packet, out));
  const std::string line = out.str();
  CHECK(line.find("protocol=navdata") != std::string::npos);
  CHECK(line.find("sequence=12") != std::string::npos);
  CHECK(line.find("state=0x40000400") != std::string::npos);
  CHECK(line.find("state_bits=navdata_demo|com_watchdog") != std::string::npos);
  CHECK(line.find("ctrl_state=landed") != std::string::npos);
  CHECK(line.find("battery_pct=64") != std::string::npos);
  CHECK(line.find("options=[0,16,65535]") != std::string::npos);
  CHECK(line.find("checksum_ok=true") != std::string::npos);
}

TEST_CASE("navdata file mode (--navdata) decodes a raw packet file") {
  const std::string good = QUADTRACK_BINARY_DIR "/test_inspect_navdata_good.bin";
  const std::string bad = QUADTRACK_BINARY_DIR "/test_inspect_navdata_bad.bin";
  NavdataWriter writer;
  NavdataDemo demo;
  demo.ctrl_state = make_ctrl_state(CtrlState::kFlying);
  demo.battery_pct = 33;
  demo.altitude_mm = -20;
  const auto packet = writer.full_packet(0x4f800491u, 99, demo, 0);
  std::ofstream(good, std::ios::binary)
      .write(reinterpret_cast<const char*>(packet.data()),
             static_cast<std::streamsize>(packet.size()));
  std::ofstream(bad, std::ios::binary)
      .write(reinterpret_cast<const char*>(packet.data()), 100);  // cut inside the demo block

  inspect::Options options;
  options.json = true;
  std::ostringstream out;
  CHECK(inspect::inspect_navdata_file(good, options, out) == 0);
  CHECK(out.str().find("\"sequence\":99,") != std::string::npos);
  CHECK(out.str().find("\"ctrl_state\":\"flying\"") != std::string::npos);
  CHECK(out.str().find("\"battery_pct\":33,") != std::string::npos);
  CHECK(out.str().find("\"altitude_m\":-0.02,") != std::string::npos);
  CHECK(out.str().find("\"checksum_ok\":true") != std::string::npos);
  CHECK(out.str().find("\"frame\"") == std::string::npos);  // no packet fields for a file

  std::ostringstream bad_out;
  CHECK(inspect::inspect_navdata_file(bad, options, bad_out) == 65);
  CHECK(bad_out.str().find("\"error\":\"option_overrun\"") != std::string::npos);
  CHECK(bad_out.str().find("\"sequence\":99,") != std::string::npos);
  std::ostringstream missing_out;
  CHECK(inspect::inspect_navdata_file("/nonexistent/navdata.bin", options, missing_out) == 66);
}
