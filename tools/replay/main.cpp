// quadtrack-replay: a capture (quadtrackd --record, or tcpdump on the ground
// laptop) through the daemon's own flight loop on the capture's clock
// (replay/replayer.hpp), or its mocap datagrams re-sent to a running daemon
// (--send). Wiring only: the command line, the daemon's layered config, the
// pcap, pacing, the flight CSV and one JSON summary line.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "quadtrack/config/config.hpp"
#include "quadtrack/daemon/app/daemon_settings.hpp"
#include "quadtrack/inspect/pcap_reader.hpp"
#include "quadtrack/inspect/vrpn_capture.hpp"
#include "quadtrack/replay/flight_csv.hpp"
#include "quadtrack/replay/replayer.hpp"

namespace {

using namespace quadtrack;

constexpr int kUsageExitCode = 64;    // EX_USAGE
constexpr int kDataExitCode = 65;     // EX_DATAERR: a capture that cannot be replayed
constexpr int kNoInputExitCode = 66;  // EX_NOINPUT: not a readable pcap
constexpr int kCantCreateExitCode = 73;
constexpr int kIoExitCode = 74;

constexpr const char* kUsage =
    "usage: quadtrack-replay --config FILE --pcap FILE [--set key=value ...] [--out flight.csv]\n"
    "                        [--diff] [--speed X | --max-speed] [--drone HOST:PORT]\n"
    "                        [--mocap HOST:PORT] [--send HOST:PORT]\n"
    "  Replays the capture's mocap and navdata through quadtrackd's flight loop on the\n"
    "  capture's clock, as fast as it can (--speed X: X times real time), and prints one\n"
    "  JSON line. --diff compares the PCMD the replay computes with the one recorded.\n"
    "  --send re-sends the capture's mocap UDP datagrams to HOST:PORT instead (real\n"
    "  time unless --speed or --max-speed).\n";

struct Args {
  std::string config;
  std::string pcap;
  std::vector<std::string> sets;
  std::string out;
  bool diff = false;
  double speed = 0;  // 0: as fast as possible
  bool speed_given = false;
  std::string drone, mocap, send;
};

bool parse(int argc, char** argv, Args& args) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&](std::string& target) {
      if (i + 1 >= argc) {
        std::cerr << "quadtrack-replay: " << a << " needs a value\n";
        return false;
      }
      target = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--config") {
      if (!value(args.config)) return false;
    } else if (a == "--pcap") {
      if (!value(args.pcap)) return false;
    } else if (a == "--set") {
      if (!value(v)) return false;
      args.sets.push_back(v);
    } else if (a == "--out") {
      if (!value(args.out)) return false;
    } else if (a == "--diff") {
      args.diff = true;
    } else if (a == "--speed") {
      if (!value(v)) return false;
      char* end = nullptr;
      args.speed = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(args.speed > 0) || !std::isfinite(args.speed)) {
        std::cerr << "quadtrack-replay: --speed '" << v << "' is not a positive number\n";
        return false;
      }
      if (args.speed_given) {
        std::cerr << "quadtrack-replay: give one of --speed and --max-speed\n";
        return false;
      }
      args.speed_given = true;
    } else if (a == "--max-speed") {
      if (args.speed_given) {
        std::cerr << "quadtrack-replay: give one of --speed and --max-speed\n";
        return false;
      }
      args.speed = 0;
      args.speed_given = true;
    } else if (a == "--drone") {
      if (!value(args.drone)) return false;
    } else if (a == "--mocap") {
      if (!value(args.mocap)) return false;
    } else if (a == "--send") {
      if (!value(args.send)) return false;
    } else if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else {
      std::cerr << "quadtrack-replay: unknown argument '" << a << "'\n";
      return false;
    }
  }
  if (args.config.empty() || args.pcap.empty()) {
    std::cerr << "quadtrack-replay: --config and --pcap are required\n";
    return false;
  }
  if (!args.send.empty() && (!args.out.empty() || args.diff)) {
    std::cerr << "quadtrack-replay: --send replays nothing: no --out or --diff with it\n";
    return false;
  }
  if (!args.send.empty() && !args.speed_given) args.speed = 1.0;
  return true;
}

// Sleeps until capture time `t` is due at `speed` times real time (0: never waits).
class Pacer {
 public:
  explicit Pacer(double speed) : speed_(speed) {}
  void wait(TimePoint t) {
    if (speed_ <= 0) return;
    if (!started_) {
      started_ = true;
      first_ = t;
      wall_start_ = std::chrono::steady_clock::now();
      return;
    }
    const auto due =
        wall_start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          std::chrono::duration<double>(seconds_since(first_, t) / speed_));
    std::this_thread::sleep_until(due);
  }

 private:
  double speed_;
  bool started_ = false;
  TimePoint first_{};
  std::chrono::steady_clock::time_point wall_start_{};
};

// CPU time of this process (the replay is one thread).
double cpu_seconds() {
  timespec t{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::string ipv4_text(std::uint32_t address, std::uint16_t port) {
  return inspect::Endpoint{address, port}.to_string();
}

// --send: the mocap server's UDP datagrams (VRPN reports), re-sent in order at their timing.
int send_mocap(const Args& args, const replay::CaptureEndpoints& endpoints,
               inspect::PcapReader& reader) {
  std::uint32_t address = 0;
  std::uint16_t port = 0;
  if (!replay::parse_endpoint(args.send, address, port) || port == 0) {
    std::cerr << "quadtrack-replay: --send '" << args.send << "' is not IPV4:PORT\n";
    return kUsageExitCode;
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(address);
  to.sin_port = htons(port);
  if (fd < 0 || ::connect(fd, reinterpret_cast<const sockaddr*>(&to), sizeof to) != 0) {
    std::cerr << "quadtrack-replay: --send " << args.send << ": " << std::strerror(errno) << "\n";
    if (fd >= 0) ::close(fd);
    return 69;  // EX_UNAVAILABLE
  }
  inspect::VrpnCapture vrpn(endpoints.mocap_port);
  const inspect::VrpnCapture::Handler ignore = [](const inspect::VrpnEvent&) {};
  Pacer pacer(args.speed);
  const auto wall_start = std::chrono::steady_clock::now();
  std::uint64_t sent = 0, send_errors = 0;
  TimePoint first{}, last{};
  inspect::CapturedPacket packet;
  while (reader.next(packet)) {
    const TimePoint t = replay::capture_time(packet);
    if (first == TimePoint{}) first = t;
    last = t;
    const bool report = packet.transport == inspect::Transport::kUdp &&
                        packet.source.ipv4 == endpoints.mocap_address &&
                        packet.destination.port != endpoints.mocap_port;
    if (!vrpn.feed(packet, ignore) || !report) continue;
    pacer.wait(t);
    if (::send(fd, packet.payload.data(), packet.payload.size(), 0) < 0) {
      ++send_errors;
    } else {
      ++sent;
    }
  }
  ::close(fd);
  if (!reader.error().empty()) {
    std::cerr << "quadtrack-replay: " << args.pcap << ": unreadable after frame " << reader.frames()
              << ": " << reader.error() << "\n";
    return kDataExitCode;
  }
  if (sent + send_errors == 0) {
    std::cerr << "quadtrack-replay: " << args.pcap << ": no mocap UDP datagrams from "
              << ipv4_text(endpoints.mocap_address, endpoints.mocap_port)
              << " (give --mocap HOST:PORT)\n";
    return kDataExitCode;
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  nlohmann::json j;
  j["sent"] = sent;
  j["send_errors"] = send_errors;
  j["duration_s"] = seconds_since(first, last);
  j["wall_s"] = wall;
  std::cout << j.dump() << "\n";
  return send_errors == 0 ? 0 : kIoExitCode;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!parse(argc, argv, args)) {
    std::cerr << kUsage;
    return kUsageExitCode;
  }
  daemon::DaemonSettings settings;
  replay::CaptureEndpoints endpoints;
  try {
    const config::Config config = config::load_layered(args.config, args.sets);
    settings = daemon::DaemonSettings::from_config(config);
    for (const char* section : daemon::kDaemonSections) config.reject_unknown({section});
    if (!args.drone.empty() || !args.mocap.empty()) {
      // The capture's addresses differ from the config's: take them from the command line.
      if (!args.drone.empty()) settings.session.host = "0.0.0.0";
      if (!args.mocap.empty()) settings.mocap.server.host = "0.0.0.0";
    }
    endpoints = replay::CaptureEndpoints::from_settings(settings);
  } catch (const config::ConfigError& error) {
    std::cerr << "quadtrack-replay: config error: " << error.what() << "\n";
    return config::kConfigExitCode;
  } catch (const std::exception& error) {  // a defect in a reader: still one line and 78
    std::cerr << "quadtrack-replay: config error: config: "
              << config::detail::one_line(error.what()) << "\n";
    return config::kConfigExitCode;
  }
  if (!args.drone.empty() &&
      !replay::parse_endpoint(args.drone, endpoints.drone_address, endpoints.drone_at_port)) {
    std::cerr << "quadtrack-replay: --drone '" << args.drone << "' is not IPV4[:AT_PORT]\n";
    return kUsageExitCode;
  }
  if (!args.mocap.empty() &&
      !replay::parse_endpoint(args.mocap, endpoints.mocap_address, endpoints.mocap_port)) {
    std::cerr << "quadtrack-replay: --mocap '" << args.mocap << "' is not IPV4[:PORT]\n";
    return kUsageExitCode;
  }

  std::string error;
  auto reader = inspect::PcapReader::open(args.pcap, error);
  if (!reader) {
    std::cerr << "quadtrack-replay: " << args.pcap << ": not a readable pcap: " << error << "\n";
    return kNoInputExitCode;
  }
  if (!args.send.empty()) return send_mocap(args, endpoints, *reader);

  std::unique_ptr<std::FILE, int (*)(std::FILE*)> csv_file(nullptr, &std::fclose);
  std::unique_ptr<replay::FlightCsv> csv;
  if (!args.out.empty()) {
    csv_file.reset(std::fopen(args.out.c_str(), "w"));
    if (!csv_file) {
      std::cerr << "quadtrack-replay: --out " << args.out << ": " << std::strerror(errno) << "\n";
      return kCantCreateExitCode;
    }
    csv = std::make_unique<replay::FlightCsv>(csv_file.get());
  }

  replay::Replayer replayer(settings, endpoints);
  if (csv) replayer.on_tick([&csv](const replay::ReplayTick& tick) { csv->add(tick); });
  Pacer pacer(args.speed);
  const auto wall_start = std::chrono::steady_clock::now();
  const double cpu_start = cpu_seconds();
  inspect::CapturedPacket packet;
  while (reader->next(packet)) {
    pacer.wait(replay::capture_time(packet));
    replayer.feed(packet);
  }
  replayer.finish();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const double cpu = cpu_seconds() - cpu_start;

  const replay::ReplayCounters& c = replayer.counters();
  if (!reader->error().empty()) {
    std::cerr << "quadtrack-replay: " << args.pcap << ": unreadable after frame "
              << reader->frames() << " (truncated?): " << reader->error() << "\n";
    return kDataExitCode;
  }
  if (c.poses == 0) {
    std::string others;
    for (const auto& name : replayer.other_trackers())
      others += (others.empty() ? "" : ", ") + name;
    std::cerr << "quadtrack-replay: " << args.pcap << ": no mocap poses of tracker '"
              << settings.mocap.subscriptions.front().tracker << "' sensor "
              << settings.mocap.subscriptions.front().sensor << " from "
              << ipv4_text(endpoints.mocap_address, endpoints.mocap_port)
              << (others.empty() ? std::string(" (no VRPN tracker reports at all)")
                                 : " (reports of: " + others + ")")
              << "\n";
    return kDataExitCode;
  }
  if (c.session_ticks == 0) {
    std::cerr << "quadtrack-replay: " << args.pcap << ": no datagrams to the drone at "
              << ipv4_text(endpoints.drone_address, endpoints.drone_at_port)
              << " (give --drone HOST:PORT)\n";
    return kDataExitCode;
  }
  if (csv_file && std::fflush(csv_file.get()) != 0) {
    std::cerr << "quadtrack-replay: --out " << args.out << ": write failed\n";
    return kIoExitCode;
  }

  const double duration = seconds_since(replayer.first_time(), replayer.last_time());
  nlohmann::json j;
  j["ticks"] = c.ticks;
  j["pose_ticks"] = c.pose_ticks;
  j["deadline_ticks"] = c.deadline_ticks;
  j["poses"] = c.poses;
  j["navdata"] = c.navdata;
  j["session_ticks"] = c.session_ticks;
  j["sends"] = c.sends;
  j["sends_missing"] = c.sends_missing;
  j["airborne_ticks"] = c.airborne_ticks;
  j["duration_s"] = duration;
  j["wall_s"] = wall;
  j["speedup"] = wall > 0 ? duration / wall : 0.0;
  j["cpu_s"] = cpu;  // this process's CPU time: on a shared machine wall_s is more
  if (args.diff) {
    const replay::CommandDiff& d = replayer.diff();
    j["commands_compared"] = d.compared;
    j["flag_mismatches"] = d.flag_mismatches;
    nlohmann::json max = nlohmann::json::object(), rms = nlohmann::json::object();
    for (std::size_t i = 0; i < replay::kPcmdAxes.size(); ++i) {
      max[replay::kPcmdAxes[i]] = d.max_abs[i];
      rms[replay::kPcmdAxes[i]] =
          d.compared > 0 ? std::sqrt(d.sum_sq[i] / static_cast<double>(d.compared)) : 0.0;
    }
    j["max_abs_diff"] = max;
    j["rms_diff"] = rms;
  }
  std::cout << j.dump() << "\n";
  return 0;
}
