// A capture replayed through the daemon's own flight loop: the mocap poses
// (VRPN over UDP and TCP, followed as quadtrack-inspect follows them) and the
// navdata of a pcap go through the real daemon::FlightLoop (adapters,
// estimator, supervisor, Controller) and the real ardrone::SessionCore, on a
// virtual clock made of the capture's timestamps.
//
// Packets are taken in file order: a `quadtrackd --record` capture is written
// in the order the flight thread handled them, which is what makes the
// replay exact. The clock of each step is the daemon's:
//   - a pose tick at the pose's receive time (its timestamp), a deadline tick
//     at the previous tick + deadline_period() when no pose came before it
//     (deadline ticks are not in a capture: they are placed as the daemon's
//     timer places them; see docs/replay.md for the one race this leaves);
//   - navdata into SessionCore::on_navdata at its timestamp;
//   - the session's ticks where the capture shows them: each REF/PCMD
//     datagram (or navdata trigger) the daemon sent is one SessionCore::update
//     at its timestamp, with the latest command. After a flight-loop tick the
//     session sends at once if it flies under command (Session::send_now):
//     the datagram that follows is that tick's, and its PCMD is compared with
//     the one the replayed session builds (`--diff`, aligned by the pose).
// Operator requests (quadtrackctl) are not in a capture: a replayed flight
// flies only as far as the configuration (daemon.autostart) takes it.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "quadtrack/ardrone/at_command.hpp"
#include "quadtrack/common/clock.hpp"
#include "quadtrack/daemon/app/daemon_settings.hpp"
#include "quadtrack/daemon/flight_loop.hpp"
#include "quadtrack/inspect/pcap_reader.hpp"

namespace quadtrack::replay {

// Where the drone and the mocap server are in the capture (IPv4, host order).
struct CaptureEndpoints {
  std::uint32_t drone_address = 0;
  std::uint16_t drone_at_port = 5556;
  std::uint16_t drone_navdata_port = 5554;
  std::uint32_t mocap_address = 0;
  std::uint16_t mocap_port = 3883;  // the VRPN server's TCP port

  // From drone.host / drone.at_port / drone.navdata_port and mocap.tracker.
  // Throws config::ConfigError if a host is not an IPv4 address.
  static CaptureEndpoints from_settings(const daemon::DaemonSettings& settings);
};

// "a.b.c.d" or "a.b.c.d:port" (the port is left alone if absent). False if malformed.
bool parse_endpoint(std::string_view text, std::uint32_t& address, std::uint16_t& port);

// The PCMD axes, in the order of CommandDiff's arrays.
inline constexpr std::array<const char*, 4> kPcmdAxes = {"roll", "pitch", "gaz", "yaw"};

// Replayed minus recorded PCMD, over the ticks whose datagram the capture holds.
struct CommandDiff {
  std::uint64_t compared = 0;
  std::uint64_t flag_mismatches = 0;  // hover in one, motion in the other
  std::array<double, 4> max_abs{};    // |replayed - recorded| per axis
  std::array<double, 4> sum_sq{};
};

struct ReplayCounters {
  std::uint64_t frames = 0;          // packets read (UDP/TCP over IPv4)
  std::uint64_t poses = 0;           // of the main tracker, from the server
  std::uint64_t other_poses = 0;     // other trackers or sensors, or not from the server
  std::uint64_t rejected_poses = 0;  // not convertible (non-finite, zero quaternion)
  std::uint64_t navdata = 0;         // datagrams from the drone's navdata port
  std::uint64_t navdata_early = 0;   // before the session's first datagram (not fed)
  std::uint64_t session_ticks = 0;   // SessionCore::update calls
  std::uint64_t ticks = 0;           // flight-loop ticks
  std::uint64_t pose_ticks = 0;
  std::uint64_t deadline_ticks = 0;
  std::uint64_t sends = 0;          // ticks whose datagram followed in the capture
  std::uint64_t sends_missing = 0;  // ticks the replayed session would send for, with none there
  std::uint64_t airborne_ticks = 0;
  std::uint64_t transitions = 0;
};

// One flight-loop tick and what the capture says about it (valid during the call).
struct ReplayTick {
  const daemon::FlightLoopInput* in = nullptr;
  const daemon::FlightLoopOutput* out = nullptr;
  bool sent = false;      // the capture holds the datagram this tick sent
  double latency_us = 0;  // pose receive time -> that datagram (as the daemon logs it); NaN if none
  bool compared = false;  // recorded and replayed PCMD below are valid
  ardrone::Pcmd recorded;  // the PCMD the daemon sent
  ardrone::Pcmd replayed;  // the PCMD the replayed session built
};

class Replayer {
 public:
  using TickHandler = std::function<void(const ReplayTick&)>;

  Replayer(const daemon::DaemonSettings& settings, const CaptureEndpoints& endpoints);
  ~Replayer();
  Replayer(const Replayer&) = delete;
  Replayer& operator=(const Replayer&) = delete;

  // Called once per flight-loop tick, in order.
  void on_tick(TickHandler handler);
  // One packet of the capture, in file order.
  void feed(const inspect::CapturedPacket& packet);
  // After the last packet: settles the last tick.
  void finish();

  const ReplayCounters& counters() const;
  const CommandDiff& diff() const;
  TimePoint first_time() const;  // of the first / last packet (TimePoint{} if none)
  TimePoint last_time() const;
  // Tracker names seen in Pos_Quat reports that were not the main one (at most 8).
  const std::vector<std::string>& other_trackers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A packet's timestamp on the replay's virtual clock.
inline TimePoint capture_time(const inspect::CapturedPacket& packet) {
  return TimePoint{} +
         std::chrono::duration_cast<Duration>(std::chrono::seconds(packet.ts_sec) +
                                              std::chrono::nanoseconds(packet.ts_nsec));
}

}  // namespace quadtrack::replay
