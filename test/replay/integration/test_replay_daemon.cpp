// quadtrackd flies the square against `quadtrack-sim serve` with --record;
// quadtrack-replay must then reproduce exactly the commands it sent, write the
// same CSV twice, replay a tcpdump-style re-framing of the capture the same,
// and agree with the daemon's own flight log in every column a replay can
// know. Processes on ephemeral loopback ports; every wait is bounded.
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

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
