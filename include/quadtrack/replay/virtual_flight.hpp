// quadtrackd on a virtual clock, for the replay's tests and benchmark: the
// real FlightLoop and SessionCore, run as Daemon and Session run them (a
// tick per pose at its receive time, a deadline tick when poses stop, the
// session's 30 ms keep-alive and its immediate send after each tick), against
// the real FakeDrone, with the vehicle's pose sent over a VRPN link. Every
// datagram goes to a DatagramTap as `quadtrackd --record` reports it, in the
// order one flight thread would handle them: a handler that runs long
// delays what arrives meanwhile (navdata then carries its handling time, a
// pose its arrival time, as the kernel stamps it). No sockets, threads or
// clock: a ten-minute flight takes about a second.
#pragma once

#include <cstdint>
#include <string>

#include "quadtrack/common/clock.hpp"
#include "quadtrack/common/datagram_tap.hpp"
#include "quadtrack/config/config.hpp"

namespace quadtrack::replay {

// Told around each piece of the daemon's own work (a flight-loop tick with the
// command handed to the session, a session tick, a navdata datagram handled),
// not the simulated drone's or the VRPN server's: a test counts allocations
// there, or samples memory at a virtual time. Called on the flight's thread.
class DaemonWorkObserver {
 public:
  virtual ~DaemonWorkObserver() = default;
  virtual void begin(TimePoint t) noexcept = 0;
  virtual void end(TimePoint t) noexcept = 0;
};

struct VirtualFlightSettings {
  double duration_s = 30;           // virtual time after the session's start
  double pose_period_s = 0.01;      // mocap report period
  int pose_gap_every = 0;           // every n-th pose (0: never) the next pose_gap poses are lost
  int pose_gap = 2;                 // (a gap longer than 1.5 periods: deadline ticks)
  double handler_s = 40e-6;         // a pose's receive time -> the datagram sent for it
  int slow_handler_every = 0;       // every n-th pose tick (0: never) takes slow_handler_s
  double slow_handler_s = 2e-3;     // (what arrives meanwhile waits)
  double navdata_delay_s = 150e-6;  // the drone's send -> the daemon's socket
  DaemonWorkObserver* observer = nullptr;  // not owned; may be null
};

struct VirtualFlightResult {
  std::uint64_t ticks = 0;
  std::uint64_t pose_ticks = 0;
  std::uint64_t deadline_ticks = 0;
  std::uint64_t sends = 0;          // datagrams sent at once after a tick (send_now)
  std::uint64_t session_ticks = 0;  // SessionCore::update calls
  std::uint64_t navdata = 0;
  std::uint64_t records = 0;        // reported to the tap
  std::uint64_t mission_ticks = 0;  // ticks flown on the mission
  bool landed_after_flight = false;
};

// The daemon's configuration (daemon.*, control.*, drone.*, mocap.*, ...)
// and the simulator's (sim.drone.*, plant.*) from `config`; quadtrackd with
// daemon.autostart flies the mission, lands and then idles to the end.
// Throws config::ConfigError on a bad configuration.
VirtualFlightResult run_virtual_flight(const config::Config& config,
                                       const VirtualFlightSettings& settings, DatagramTap& tap);

// The same, recorded by the daemon's own pcap recorder (daemon::PcapRecorder)
// into `pcap_path`, waiting for its writer rather than letting it drop (a
// virtual flight outruns it). Throws daemon::PcapRecorderError if the file
// cannot be written, std::runtime_error if the recorder dropped anyway.
VirtualFlightResult record_virtual_flight(const config::Config& config,
                                          const VirtualFlightSettings& settings,
                                          const std::string& pcap_path);

}  // namespace quadtrack::replay
