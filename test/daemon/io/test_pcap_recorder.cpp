#include <pcap/pcap.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "control_test_support.hpp"
#include "mocap/client/loopback.hpp"
#include "quadtrack/ardrone/navdata_encoder.hpp"
#include "quadtrack/daemon/io/pcap_recorder.hpp"
#include "quadtrack/inspect/pcap_reader.hpp"
#include "support/allocation_counter.hpp"
#include "support/process.hpp"

using namespace quadtrack;
using namespace std::chrono_literals;

namespace {

constexpr std::uint32_t kLoopback = 0x7f000001;

struct Sent {
  TapTransport transport;
  TapDirection direction;
  TapEndpoint source, destination;
  TimePoint time;
  std::vector<std::uint8_t> bytes;
};

void tap(daemon::PcapRecorder& recorder, std::vector<Sent>& log, TapTransport transport,
         TapDirection direction, TapEndpoint source, TapEndpoint destination,
         std::vector<std::uint8_t> bytes, TimePoint time) {
  TapRecord r;
  r.transport = transport;
  r.direction = direction;
  r.source = source;
  r.destination = destination;
  r.time = time;
  r.payload = bytes;
  recorder.on_datagram(r);
  log.push_back({transport, direction, source, destination, time, std::move(bytes)});
}

std::vector<std::uint8_t> text_bytes(const std::string& s) { return {s.begin(), s.end()}; }

// Every packet of a pcap, payload copied.
struct Read {
  inspect::CapturedPacket packet;
  std::vector<std::uint8_t> bytes;
};
// Frames in the file, whatever they hold (libpcap directly).
std::size_t raw_frames(const std::string& path) {
  char error[PCAP_ERRBUF_SIZE];
  pcap_t* pcap = ::pcap_open_offline(path.c_str(), error);
  REQUIRE(pcap != nullptr);
  CHECK(::pcap_datalink(pcap) == DLT_LINUX_SLL);
  std::size_t n = 0;
  pcap_pkthdr* header = nullptr;
  const u_char* data = nullptr;
  while (::pcap_next_ex(pcap, &header, &data) == 1) ++n;
  ::pcap_close(pcap);
  return n;
}

std::vector<Read> read_all(const std::string& path, std::size_t skipped = 0) {
  std::string error;
  auto reader = inspect::PcapReader::open(path, error);
  INFO(error);
  REQUIRE(reader != nullptr);
  std::vector<Read> out;
  inspect::CapturedPacket p;
  while (reader->next(p)) out.push_back({p, {p.payload.begin(), p.payload.end()}});
  CHECK(raw_frames(path) == out.size() + skipped);
  return out;
}

}  // namespace

TEST_CASE("pcap_recorder: a synthetic session reads back with the same count - bytes and flows") {
  test::TempDir dir;
  const std::string path = dir.file("session.pcap");
  std::vector<Sent> sent;
  const TapEndpoint drone{0xc0a80101, 5556}, drone_nav{0xc0a80101, 5554};
  const TapEndpoint laptop{0xc0a80102, 40000}, laptop_nav{0xc0a80102, 40001};
  const TapEndpoint vrpn_server{kLoopback, 3883}, vrpn_client{kLoopback, 50123};
  const TapEndpoint vrpn_udp{kLoopback, 50124};
  std::mt19937 gen(42);
  const auto random_bytes = [&gen](std::size_t n) {
    std::vector<std::uint8_t> v(n);
    for (auto& b : v) b = static_cast<std::uint8_t>(gen());
    return v;
  };
  std::map<int, std::vector<std::uint8_t>> tcp_stream;  // 0: client->server, 1: back
  const TimePoint t0 = Clock::now();
  std::size_t expected_frames = 0;
  {
    daemon::PcapRecorder recorder(path, 256);
    for (int i = 0; i < 100; ++i) {
      const TimePoint t = t0 + std::chrono::milliseconds(10 * i);
      tap(recorder, sent, TapTransport::kUdp, TapDirection::kOut, laptop, drone,
          text_bytes("AT*PCMD=" + std::to_string(i + 1) + ",1,0,0,0,0\r"), t);
      tap(recorder, sent, TapTransport::kUdp, TapDirection::kIn, drone_nav, laptop_nav,
          random_bytes(i == 7 ? 2120 : 500), t + 1ms);
      tap(recorder, sent, TapTransport::kUdp, TapDirection::kIn, vrpn_server, vrpn_udp,
          random_bytes(80), t + 2ms);
      auto out = random_bytes(1 + static_cast<std::size_t>(gen() % 100));
      auto in = random_bytes(i == 50 ? 10000 : 1 + static_cast<std::size_t>(gen() % 300));
      tcp_stream[0].insert(tcp_stream[0].end(), out.begin(), out.end());
      tcp_stream[1].insert(tcp_stream[1].end(), in.begin(), in.end());
      tap(recorder, sent, TapTransport::kTcp, TapDirection::kOut, vrpn_client, vrpn_server,
          std::move(out), t + 3ms);
      tap(recorder, sent, TapTransport::kTcp, TapDirection::kIn, vrpn_server, vrpn_client,
          std::move(in), t + 4ms);
      expected_frames += i == 50 ? 7 : 5;  // 10000 bytes: 3 segments of <= 4096
      REQUIRE(recorder.drain(10s));        // a small ring: let the writer keep up
    }
    // An oversized UDP datagram is truncated, not dropped.
    tap(recorder, sent, TapTransport::kUdp, TapDirection::kIn, drone_nav, laptop_nav,
        random_bytes(5000), t0 + 2s);
    ++expected_frames;
    REQUIRE(recorder.drain(10s));
    CHECK(recorder.dropped() == 0);
    CHECK(recorder.truncated() == 1);
    CHECK(recorder.records() == expected_frames);
  }
  // The truncated frame is in the file; quadtrack-inspect's reader skips truncated frames.
  const auto packets = read_all(path, 1);
  REQUIRE(packets.size() == expected_frames - 1);

  std::map<int, std::vector<std::uint8_t>> read_stream;
  std::map<int, std::uint32_t> next_seq;
  std::size_t udp = 0;
  const auto to_inspect = [](const TapEndpoint& e) { return inspect::Endpoint{e.address, e.port}; };
  double last_time = 0;
  for (const auto& r : packets) {
    CHECK(r.packet.time_s() >= last_time);
    last_time = r.packet.time_s();
    if (r.packet.transport == inspect::Transport::kTcp) {
      const int dir = r.packet.source == to_inspect(vrpn_client) ? 0 : 1;
      CHECK(r.packet.destination == to_inspect(dir == 0 ? vrpn_server : vrpn_client));
      if (next_seq.count(dir) != 0) CHECK(r.packet.tcp_sequence == next_seq[dir]);
      next_seq[dir] = r.packet.tcp_sequence + static_cast<std::uint32_t>(r.bytes.size());
      read_stream[dir].insert(read_stream[dir].end(), r.bytes.begin(), r.bytes.end());
      CHECK(r.bytes.size() <= daemon::PcapRecorder::kSlotBytes);
    } else {
      ++udp;
    }
  }
  CHECK(read_stream[0] == tcp_stream[0]);
  CHECK(read_stream[1] == tcp_stream[1]);
  // UDP in order, byte for byte, with the real endpoints.
  std::vector<const Sent*> sent_udp;
  for (const auto& s : sent)
    if (s.transport == TapTransport::kUdp) sent_udp.push_back(&s);
  REQUIRE(udp == sent_udp.size() - 1);
  std::size_t k = 0;
  for (const auto& r : packets) {
    if (r.packet.transport != inspect::Transport::kUdp) continue;
    const Sent& s = *sent_udp[k++];
    CHECK(r.packet.source == to_inspect(s.source));
    CHECK(r.packet.destination == to_inspect(s.destination));
    const std::size_t kept = std::min(s.bytes.size(), daemon::PcapRecorder::kSlotBytes);
    CHECK(r.bytes == std::vector<std::uint8_t>(s.bytes.begin(), s.bytes.begin() + kept));
  }
  // Timestamps: wall clock, the steady offsets kept (10 ms steps of the AT stream).
  const auto first_at = std::find_if(packets.begin(), packets.end(), [](const Read& r) {
    return r.packet.destination.port == 5556;
  });
  const auto second_at = std::find_if(
      first_at + 1, packets.end(), [](const Read& r) { return r.packet.destination.port == 5556; });
  CHECK(second_at->packet.time_s() - first_at->packet.time_s() == Approx(0.010).margin(2e-6));
}

TEST_CASE("pcap_recorder: a full ring drops and counts - on_datagram allocates nothing") {
  test::TempDir dir;
  daemon::PcapRecorder recorder(dir.file("burst.pcap"), 16);
  std::vector<std::uint8_t> bytes(200, 0xab);
  TapRecord r;
  r.source = {kLoopback, 1000};
  r.destination = {kLoopback, 2000};
  r.payload = bytes;
  const long before = test::allocation_count();
  for (int i = 0; i < 5000; ++i) {
    r.time = Clock::now();
    recorder.on_datagram(r);
  }
  CHECK(test::allocation_count() == before);
  REQUIRE(recorder.drain(10s));
  CHECK(recorder.records() + recorder.dropped() == 5000);
  CHECK(read_all(dir.file("burst.pcap")).size() == recorder.records());
}

TEST_CASE("pcap_recorder: an unwritable path is refused with its name") {
  CHECK_THROWS_WITH(daemon::PcapRecorder("/nonexistent-dir/x.pcap"),
                    Catch::Contains("/nonexistent-dir/x.pcap"));
}

TEST_CASE("pcap_recorder: real VRPN traffic - AT and navdata decode with quadtrack-inspect") {
  loopback::quiet_logs();
  const bool tcp_only = GENERATE(false, true);
  INFO((tcp_only ? "tcp-only" : "call-back"));
  test::TempDir dir;
  const std::string path = dir.file("flight.pcap");
  std::uint64_t poses = 0, datagrams = 0;
  std::uint16_t vrpn_port = 0;
  const int kAt = 40, kNavdata = 30;
  {
    daemon::PcapRecorder recorder(path);
    asio::io_context io;
    sim::VrpnServer server(io, loopback::server_settings());
    server.set_pose_source(loopback::fixed_source(loopback::world_pose(1, 2, 1.5, 0.3)));
    server.start();
    vrpn_port = server.port();
    mocap::VrpnClient client(io, loopback::client_settings(server.port(), tcp_only));
    client.set_tap(&recorder);
    client.start();
    REQUIRE(loopback::run_until(io, [&] { return client.counters().poses >= 50; }));
    client.stop();
    server.stop();
    poses = client.counters().poses;
    datagrams = client.counters().datagrams;

    // The drone's side, as the session's tap would report it.
    std::vector<Sent> log;
    const TapEndpoint laptop{kLoopback, 45000}, drone_at{kLoopback, 5556},
        drone_nav{kLoopback, 5554};
    ardrone::NavdataWriter writer;
    ardrone::NavdataDemo demo{};
    for (int i = 0; i < kAt; ++i) {
      tap(recorder, log, TapTransport::kUdp, TapDirection::kOut, laptop, drone_at,
          text_bytes("AT*REF=" + std::to_string(i + 1) + ",290717696\r"), Clock::now());
    }
    for (int i = 0; i < kNavdata; ++i) {
      const auto packet = writer.demo_packet(0, static_cast<std::uint32_t>(i + 1), demo);
      tap(recorder, log, TapTransport::kUdp, TapDirection::kIn, drone_nav, laptop,
          std::vector<std::uint8_t>(packet.begin(), packet.end()), Clock::now());
    }
    REQUIRE(recorder.drain(10s));
    CHECK(recorder.dropped() == 0);
  }
  const auto result =
      test::run_process(QUADTRACK_BINARY_DIR "/quadtrack-inspect",
                        {"--json", "--vrpn-port", std::to_string(vrpn_port), path}, 60s);
  INFO(result.err.substr(0, 2000));
  REQUIRE(result.status.success());
  std::map<std::string, int> kinds;
  int pose_lines = 0, at_lines = 0, navdata_lines = 0, bad = 0;
  std::stringstream lines(result.out);
  for (std::string line; std::getline(lines, line);) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded()) {
      ++bad;
      continue;
    }
    const std::string text = j.dump();
    if (text.find("pos_quat") != std::string::npos || text.find("\"PosQuat\"") != std::string::npos)
      ++pose_lines;
    if (j.value("proto", std::string()) == "at" || j.contains("command")) ++at_lines;
    if (j.value("proto", std::string()) == "navdata" || j.contains("state_bits")) ++navdata_lines;
  }
  INFO(result.out.substr(0, 1500));
  CHECK(bad == 0);
  CHECK(pose_lines == static_cast<int>(poses));
  CHECK(at_lines == kAt);
  CHECK(navdata_lines == kNavdata);
  if (!tcp_only) CHECK(datagrams > 0);
}

TEST_CASE("pcap_recorder: nanosecond pcap - the receive times kept to the nanosecond") {
  test::TempDir dir;
  const std::string path = dir.file("nano.pcap");
  const TimePoint t0 = Clock::now();
  // Offsets that a microsecond pcap would round away.
  const std::vector<std::chrono::nanoseconds> offsets = {0ns,    1ns,          999ns,
                                                         1001ns, 10'000'007ns, 2'000'000'003ns};
  {
    daemon::PcapRecorder recorder(path);
    std::vector<Sent> log;
    for (const auto offset : offsets)
      tap(recorder, log, TapTransport::kUdp, TapDirection::kIn, {kLoopback, 1000},
          {kLoopback, 2000}, text_bytes("x"), t0 + offset);
    REQUIRE(recorder.drain(10s));
  }
  // The file says nanoseconds (libpcap's magic 0xa1b23c4d, native byte order).
  std::FILE* f = std::fopen(path.c_str(), "rb");
  REQUIRE(f != nullptr);
  std::uint32_t magic = 0;
  CHECK(std::fread(&magic, sizeof magic, 1, f) == 1);
  std::fclose(f);
  CHECK(magic == 0xa1b23c4du);
  const auto packets = read_all(path);
  REQUIRE(packets.size() == offsets.size());
  const auto ns = [](const inspect::CapturedPacket& p) {
    return p.ts_sec * 1'000'000'000LL + p.ts_nsec;
  };
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    INFO("frame " << i);
    CHECK(ns(packets[i].packet) - ns(packets[0].packet) == offsets[i].count());
  }
}
