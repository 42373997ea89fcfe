// quadtrackd flies the square against `quadtrack-sim serve` with --record;
// quadtrack-replay must then reproduce exactly the commands it sent, write the
// same CSV twice, replay a tcpdump-style re-framing of the capture the same,
// and agree with the daemon's own flight log in every column a replay can
// know. Processes on ephemeral loopback ports; every wait is bounded.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "daemon/integration/daemon_fixture.hpp"
#include "replay/replay_support.hpp"

using namespace quadtrack;
using namespace quadtrack::test;
using namespace std::chrono_literals;

namespace {

const std::string kReplay = QUADTRACK_BINARY_DIR "/quadtrack-replay";

const std::vector<std::string> kSquare = {"mission.type=square", "mission.square.side_m=0.5",
                                          "mission.square.speed_mps=0.25",
                                          "mission.square.altitude_m=1.3", "daemon.autostart=true"};

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::vector<std::string>> rows_of(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

}  // namespace

TEST_CASE("a capture quadtrackd recorded replays to the commands it sent - exactly") {
  World w;
  const std::string pcap = w.dir + "/flight.pcap";
  auto args = w.daemon_args(kSquare);
  args.insert(args.end(), {"--set", "daemon.exit_when_landed=true", "--record", pcap});
  Process daemon(kDaemon, args);
  const auto status = daemon.wait(90s);
  const std::string err = daemon.stderr_text();
  INFO(err);
  REQUIRE(status.has_value());
  REQUIRE(status->success());
  const std::string exit_line = err.substr(err.find("quadtrackd exits (landed): "));
  const double daemon_ticks = number_after(exit_line, "quadtrackd exits (landed): ");
  const double daemon_poses = number_after(exit_line, "ticks, ");

  // The replay is given what the daemon was given (without its I/O-only keys).
  std::vector<std::string> replay_args = {"--config", kSimConfig, "--pcap", pcap, "--diff"};
  std::vector<std::string> sets = w.serve.client_sets();
  sets.insert(sets.end(), kSquare.begin(), kSquare.end());
  for (const auto& s : sets) replay_args.insert(replay_args.end(), {"--set", s});
  const auto replay = [&](const std::string& capture, const std::string& csv) {
    auto a = replay_args;
    a[3] = capture;
    a.insert(a.end(), {"--out", csv});
    const auto r = run_process(kReplay, a, 120s);
    INFO(r.err);
    REQUIRE(r.status.success());
    return nlohmann::json::parse(r.out);
  };

  const auto first = replay(pcap, w.dir + "/a.csv");
  INFO(first.dump());
  std::printf("replay of the daemon's capture: %s\n", first.dump().c_str());
  CHECK(first["ticks"].get<double>() == daemon_ticks);
  CHECK(first["poses"].get<double>() == daemon_poses);
  CHECK(first["commands_compared"].get<int>() > 500);
  CHECK(first["commands_compared"] == first["sends"]);
  CHECK(first["sends_missing"] == 0);
  CHECK(first["flag_mismatches"] == 0);
  for (const char* axis : replay::kPcmdAxes) {
    INFO(axis);
    CHECK(first["max_abs_diff"][axis] == 0.0);
  }

  const auto second = replay(pcap, w.dir + "/b.csv");
  const std::string csv = read_file(w.dir + "/a.csv");
  CHECK(csv.size() > 10000);
  CHECK(read_file(w.dir + "/b.csv") == csv);

  for (const int link : {DLT_EN10MB, DLT_LINUX_SLL2}) {
    INFO("re-framed as link type " << link);
    const std::string framed = w.dir + "/framed-" + std::to_string(link) + ".pcap";
    REQUIRE(reframe(pcap, framed, link));
    const auto r = replay(framed, w.dir + "/framed.csv");
    CHECK(r["ticks"] == first["ticks"]);
    CHECK(r["commands_compared"] == first["commands_compared"]);
    CHECK(r["max_abs_diff"] == first["max_abs_diff"]);
    CHECK(read_file(w.dir + "/framed.csv") == csv);
  }

  // The daemon's flight log: the same rows, the same values but for what
  // depends on the machine (solve_us, compute_us) and on the real clock (jitter_us).
  std::string log;
  for (const auto& e : std::filesystem::directory_iterator(w.dir))
    if (e.path().filename().string().rfind("flight-", 0) == 0) log = e.path().string();
  REQUIRE(!log.empty());
  const auto daemon_rows = rows_of(read_file(log));
  const auto replay_rows = rows_of(csv);
  REQUIRE(daemon_rows.size() == replay_rows.size());
  const auto& header = daemon_rows.front();
  REQUIRE(header == replay_rows.front());
  std::size_t differing = 0;
  for (std::size_t i = 1; i < daemon_rows.size(); ++i) {
    for (std::size_t c = 0; c < header.size(); ++c) {
      if (header[c] == "solve_us" || header[c] == "compute_us" || header[c] == "jitter_us")
        continue;
      if (daemon_rows[i][c] != replay_rows[i][c]) {
        if (++differing <= 5)
          UNSCOPED_INFO("row " << i << " " << header[c] << ": daemon " << daemon_rows[i][c]
                               << " replay " << replay_rows[i][c]);
      }
    }
  }
  CHECK(differing == 0);
  bool exact = differing == 0 && first["sends_missing"] == 0;
  for (const char* axis : replay::kPcmdAxes) exact = exact && first["max_abs_diff"][axis] == 0.0;
  if (exact) {
    std::filesystem::remove_all(w.dir);
  } else {
    WARN("kept for a look: " << w.dir);
  }
}

TEST_CASE("quadtrack-replay --send drives a running daemon with the recorded mocap") {
  // A capture of the simulator's mocap, recorded by one daemon...
  World a;
  const std::string pcap = a.dir + "/mocap.pcap";
  auto args = a.daemon_args({});
  args.insert(args.end(), {"--record", pcap});
  Process recorder(kDaemon, args);
  REQUIRE(saw(recorder, "ardrone: link", 30s));
  std::this_thread::sleep_for(3s);
  recorder.signal(SIGTERM);
  REQUIRE(recorder.wait(30s).has_value());
  const std::string recorded = recorder.stderr_text();
  const double sent_poses = number_after(recorded, "mocap_datagrams=");
  REQUIRE(sent_poses > 100);

  // ... re-sent to another daemon whose VRPN server reports nothing itself (a
  // dropout without end): every pose it gets is one of the capture's.
  World b({"sim.vrpn.dropout_probability=1", "sim.vrpn.dropout_cycles=100000"});
  const int probe = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::bind(probe, reinterpret_cast<sockaddr*>(&local), sizeof local) == 0);
  socklen_t len = sizeof local;
  ::getsockname(probe, reinterpret_cast<sockaddr*>(&local), &len);
  const int port = ntohs(local.sin_port);
  ::close(probe);  // a free port for the daemon's mocap UDP socket
  Process driven(kDaemon, b.daemon_args({"mocap.local_udp_port=" + std::to_string(port)}));
  REQUIRE(saw(driven, "ardrone: link", 30s));
  std::this_thread::sleep_for(1s);  // its VRPN link is up and has described its names
  auto replay_args = std::vector<std::string>{
      "--config", kSimConfig, "--pcap", pcap, "--send", "127.0.0.1:" + std::to_string(port)};
  for (const auto& s : a.serve.client_sets()) replay_args.insert(replay_args.end(), {"--set", s});
  const auto send = run_process(kReplay, replay_args, 60s);
  INFO(send.err);
  REQUIRE(send.status.success());
  const auto j = nlohmann::json::parse(send.out);
  CHECK(j["sent"].get<double>() == sent_poses);
  driven.signal(SIGTERM);
  REQUIRE(driven.wait(30s).has_value());
  const std::string err = driven.stderr_text();
  INFO(err);
  const std::string exit_line = err.substr(err.find("quadtrackd exits"));
  const double poses = number_after(exit_line, "ticks, ");
  CHECK(poses >= 0.95 * sent_poses);  // loopback UDP: all of them, unless the kernel dropped some
  CHECK(poses <= sent_poses);
  std::filesystem::remove_all(a.dir);
  std::filesystem::remove_all(b.dir);
}
