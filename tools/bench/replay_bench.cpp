// quadtrack-replay's speed: a ten-minute flight (the square without end at
// 100 Hz mocap, quadtrackd's loop and session against the fake drone on a
// virtual clock, recorded by the daemon's pcap recorder) replayed through the
// daemon's flight loop as fast as it goes, without and with the flight CSV.
// The issue asks for at least 1000x real time; this prints what it is.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>

#include "bench.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/daemon/app/daemon_settings.hpp"
#include "quadtrack/inspect/pcap_reader.hpp"
#include "quadtrack/replay/flight_csv.hpp"
#include "quadtrack/replay/replayer.hpp"
#include "quadtrack/replay/virtual_flight.hpp"

namespace quadtrack::bench {
namespace {

constexpr const char* kFlight = R"(
drone: {host: 127.0.0.1, local_address: 127.0.0.1}
mocap: {tracker: drone1@127.0.0.1:3883}
daemon: {autostart: true}
mission: {type: square, square: {laps: 0}}
sim: {drone: {takeoff_s: 1.0, battery_drain_pct_per_min: 1}}
)";

double cpu_seconds() {
  timespec t{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Run {
  double wall_s = 0, cpu_s = 0;
  std::uint64_t ticks = 0, frames = 0, compared = 0;
  double max_diff = 0;
};

Run replay_once(const daemon::DaemonSettings& settings, const std::string& pcap, bool csv) {
  std::string error;
  auto reader = inspect::PcapReader::open(pcap, error);
  Run run;
  if (!reader) return run;
  replay::Replayer replayer(settings, replay::CaptureEndpoints::from_settings(settings));
  std::FILE* null = csv ? std::fopen("/dev/null", "w") : nullptr;
  replay::FlightCsv out(null);
  if (null != nullptr) replayer.on_tick([&out](const replay::ReplayTick& t) { out.add(t); });
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = cpu_seconds();
  inspect::CapturedPacket packet;
  while (reader->next(packet)) replayer.feed(packet);
  replayer.finish();
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.cpu_s = cpu_seconds() - cpu_start;
  if (null != nullptr) std::fclose(null);
  run.ticks = replayer.counters().ticks;
  run.frames = replayer.counters().frames;
  run.compared = replayer.diff().compared;
  for (const double d : replayer.diff().max_abs) run.max_diff = std::max(run.max_diff, d);
  return run;
}

void run_replay(std::ostream& out) {
  const double duration_s = 600;
  const auto config = config::Config::from_string(kFlight, "replay bench");
  const auto settings = daemon::DaemonSettings::from_config(config);
  const std::string pcap = (std::filesystem::temp_directory_path() /
                            ("quadtrack-replay-bench-" + std::to_string(::getpid()) + ".pcap"))
                               .string();
  replay::VirtualFlightSettings vs;
  vs.duration_s = duration_s;
  const auto record_start = std::chrono::steady_clock::now();
  const auto flight = replay::record_virtual_flight(config, vs, pcap);
  const double record_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - record_start).count();
  char line[200];
  std::snprintf(line, sizeof line,
                "capture: %.0f s of flight, %llu ticks (%llu on the mission), %llu records, "
                "%.1f MB, written in %.2f s\n",
                duration_s, static_cast<unsigned long long>(flight.ticks),
                static_cast<unsigned long long>(flight.mission_ticks),
                static_cast<unsigned long long>(flight.records),
                static_cast<double>(std::filesystem::file_size(pcap)) / 1e6, record_s);
  out << line;
  // The summary's speedup is by wall time; on a machine shared with other
  // work the CPU time says what the replay itself costs.
  std::snprintf(line, sizeof line, "%-24s %8s %9s %8s %9s %8s %9s %9s\n", "replay", "wall s",
                "speedup", "cpu s", "by cpu", "us/tick", "compared", "max diff");
  out << line;
  for (const bool csv : {false, true}) {
    Run best;
    for (int i = 0; i < 3; ++i) {  // the best of three: the machine is shared
      const Run r = replay_once(settings, pcap, csv);
      if (i == 0 || r.wall_s < best.wall_s) best = r;
    }
    std::snprintf(line, sizeof line, "%-24s %8.3f %8.0fx %8.3f %8.0fx %8.2f %9llu %9.3g\n",
                  csv ? "--max-speed --out csv" : "--max-speed", best.wall_s,
                  duration_s / best.wall_s, best.cpu_s, duration_s / best.cpu_s,
                  1e6 * best.cpu_s / static_cast<double>(best.ticks),
                  static_cast<unsigned long long>(best.compared), best.max_diff);
    out << line;
  }
  std::filesystem::remove(pcap);
}

const Registration registration("replay", run_replay);

}  // namespace
}  // namespace quadtrack::bench
