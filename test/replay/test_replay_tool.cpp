// quadtrack-replay as a user runs it: the JSON summary, captures it cannot
// replay (one line naming the problem, a non-zero exit) and --send.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "replay_support.hpp"
#include "support/process.hpp"

using namespace quadtrack;
using namespace quadtrack::test;
using namespace std::chrono_literals;

namespace {

const std::string kReplay = QUADTRACK_BINARY_DIR "/quadtrack-replay";
const std::string kSimConfig = QUADTRACK_SOURCE_DIR "/config/sim.yaml";

const std::vector<std::string> kSquareSets = {
    "sim.drone.takeoff_s=1.0",       "mission.type=square",           "mission.square.side_m=0.5",
    "mission.square.speed_mps=0.25", "mission.square.altitude_m=1.3", "daemon.autostart=true"};

std::vector<std::string> args_for(const std::string& pcap, std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"--config", kSimConfig, "--pcap", pcap};
  for (const auto& s : kSquareSets) {
    args.push_back("--set");
    args.push_back(s);
  }
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

struct Capture {
  ~Capture() { std::filesystem::remove_all(dir); }
  std::string dir = temp_dir();
  std::string pcap = dir + "/flight.pcap";
  replay::VirtualFlightResult flight;
};

const Capture& capture() {
  static const Capture c = [] {
    Capture out;
    replay::VirtualFlightSettings s;
    s.duration_s = 15;
    s.pose_gap_every = 97;
    out.flight = replay::record_virtual_flight(square_config(), s, out.pcap);
    return out;
  }();
  return c;
}

void copy_prefix(const std::string& from, const std::string& to, std::size_t bytes) {
  std::ifstream in(from, std::ios::binary);
  std::vector<char> data(bytes);
  in.read(data.data(), static_cast<std::streamsize>(bytes));
  std::ofstream(to, std::ios::binary).write(data.data(), in.gcount());
}

// A capture of the same flight with the mocap datagrams left out.
std::string without_mocap(const Capture& c) {
  const std::string out = c.dir + "/no-mocap.pcap";
  char errbuf[PCAP_ERRBUF_SIZE] = {};
  pcap_t* src = pcap_open_offline(c.pcap.c_str(), errbuf);
  pcap_t* dead = pcap_open_dead(pcap_datalink(src), 65535);
  pcap_dumper_t* dumper = pcap_dump_open(dead, out.c_str());
  pcap_pkthdr* header = nullptr;
  const u_char* data = nullptr;
  while (pcap_next_ex(src, &header, &data) == 1) {
    const u_char* ip = data + 16;
    const bool tcp = ip[9] == 6;
    const unsigned src_port = ip[20] << 8 | ip[21];
    const unsigned dst_port = ip[22] << 8 | ip[23];
    const bool vrpn = tcp || src_port == 50010 || dst_port == 50004;  // virtual_flight's ports
    if (!vrpn) pcap_dump(reinterpret_cast<u_char*>(dumper), header, data);
  }
  pcap_dump_close(dumper);
  pcap_close(dead);
  pcap_close(src);
  return out;
}

// One line on stderr, nothing on stdout, the exit code `code`.
void check_refused(const RunResult& r, int code, const std::string& names) {
  INFO("stderr: " << r.err << "stdout: " << r.out);
  CHECK(r.status.exited);
  CHECK(r.status.code == code);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK(r.err.find(names) != std::string::npos);
  CHECK(r.out.empty());
}

}  // namespace

TEST_CASE("quadtrack-replay: --diff prints one JSON line - zero on every axis") {
  const Capture& c = capture();
  const std::string csv = c.dir + "/replay.csv";
  const auto r = run_process(kReplay, args_for(c.pcap, {"--diff", "--out", csv}), 60s);
  INFO(r.err);
  REQUIRE(r.status.success());
  REQUIRE(std::count(r.out.begin(), r.out.end(), '\n') == 1);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["ticks"] == c.flight.ticks);
  CHECK(j["deadline_ticks"] == c.flight.deadline_ticks);
  CHECK(j["poses"] == c.flight.pose_ticks);
  CHECK(j["navdata"] == c.flight.navdata);
  CHECK(j["commands_compared"] == c.flight.sends);
  CHECK(j["commands_compared"].get<int>() > 500);
  for (const char* axis : replay::kPcmdAxes) CHECK(j["max_abs_diff"][axis] == 0.0);
  CHECK(j["duration_s"].get<double>() > 14.9);
  CHECK(j["wall_s"].get<double>() > 0);
  CHECK(j["speedup"].get<double>() > 0);
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  CHECK(header == daemon::flight_log_header());
}

TEST_CASE("quadtrack-replay: captures it cannot replay - one line and a non-zero exit") {
  const Capture& c = capture();
  SECTION("a truncated pcap") {
    const std::string cut = c.dir + "/truncated.pcap";
    copy_prefix(c.pcap, cut, 200000);
    check_refused(run_process(kReplay, args_for(cut), 60s), 65, "truncated");
  }
  SECTION("a pcap with no mocap in it") {
    check_refused(run_process(kReplay, args_for(without_mocap(c)), 60s), 65, "no mocap poses");
  }
  SECTION("a file that is not a pcap") {
    check_refused(run_process(kReplay, args_for(kSimConfig), 60s), 66, "not a readable pcap");
  }
  SECTION("a missing file") {
    check_refused(run_process(kReplay, args_for(c.dir + "/missing.pcap"), 60s), 66, "missing.pcap");
  }
  SECTION("another tracker's capture names what it holds") {
    check_refused(
        run_process(kReplay, args_for(c.pcap, {"--set", "mocap.tracker=drone7@127.0.0.1"}), 60s),
        65, "reports of: drone1");
  }
  SECTION("the drone elsewhere") {
    check_refused(run_process(kReplay, args_for(c.pcap, {"--drone", "10.0.0.9:5556"}), 60s), 65,
                  "10.0.0.9:5556");
  }
  SECTION("a bad config key") {
    check_refused(run_process(kReplay, args_for(c.pcap, {"--set", "daemon.autostrat=true"}), 60s),
                  78, "daemon.autostrat");
  }
}

TEST_CASE("quadtrack-replay: --send re-sends the mocap datagrams as recorded") {
  const Capture& c = capture();
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  REQUIRE(fd >= 0);
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const int buffer = 8 << 20;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);
  REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&local), sizeof local) == 0);
  socklen_t len = sizeof local;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len);
  const std::string to = "127.0.0.1:" + std::to_string(ntohs(local.sin_port));
  // Ten times real time: 1.5 s for the 15 s capture.
  const auto r = run_process(kReplay, args_for(c.pcap, {"--send", to, "--speed", "10"}), 60s);
  INFO(r.err);
  REQUIRE(r.status.success());
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["sent"] == c.flight.pose_ticks);
  CHECK(j["send_errors"] == 0);
  // What arrived is the capture's VRPN datagrams, byte for byte, in order.
  std::string error;
  auto reader = inspect::PcapReader::open(c.pcap, error);
  REQUIRE(reader);
  inspect::CapturedPacket p;
  std::uint64_t received = 0, same = 0;
  std::vector<std::uint8_t> datagram(65536);
  while (reader->next(p)) {
    if (p.transport != inspect::Transport::kUdp || p.source.port != 50010) continue;
    const ssize_t n = ::recv(fd, datagram.data(), datagram.size(), MSG_DONTWAIT);
    if (n < 0) break;
    ++received;
    if (static_cast<std::size_t>(n) == p.payload.size() &&
        std::equal(p.payload.begin(), p.payload.end(), datagram.begin()))
      ++same;
  }
  ::close(fd);
  CHECK(received == c.flight.pose_ticks);
  CHECK(same == received);
}
