// The AR.Drone session over Asio: its sockets (SessionSockets), a 30 ms
// timer, and the SessionCore state machine. The
// io_context thread that runs it is the one owner of the sequence counter
// and the sockets; other threads talk to it through lock-free slots:
//
//   Session session(io, SessionSettings::from_config(config));
//   session.start();                      // binds; the io thread then runs io.run()
//   session.set_command({u, false});      // each control tick (any one thread)
//   session.request(FlightRequest::kTakeoff);
//   SessionStatus s = session.status();   // link, request state, error, navdata
//
// Flight requests cross threads as a set of pending bits (one per kind, with
// the id of the latest of each kind), handed by the io thread every tick to
// its SessionDriver, which takes them in kRequestOrder (emergency first; of
// take-off and land in one tick, land wins), as the daemon's flight core does.
#pragma once

#include <array>
#include <asio/io_context.hpp>
#include <asio/ip/udp.hpp>
#include <asio/steady_timer.hpp>
#include <atomic>
#include <cstdint>

#include "quadtrack/ardrone/navdata.hpp"
#include "quadtrack/ardrone/session/session_core.hpp"
#include "quadtrack/ardrone/session/session_driver.hpp"
#include "quadtrack/ardrone/session/session_sockets.hpp"
#include "quadtrack/common/datagram_tap.hpp"
#include "quadtrack/common/latest_value.hpp"

namespace quadtrack::ardrone {

class Session {
 public:
  Session(asio::io_context& io, const SessionSettings& settings);
  // Destroy on the io thread or after io.run() returned (as stop()).
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // Opens and binds the sockets (throws std::system_error), starts connecting.
  // Call before io.run(), or on the io thread.
  void start();
  // Sends a last REF + hover PCMD (so the drone holds position, not its last
  // motion), then stops sending and receiving. Call on the io thread, or
  // after io.run() returned.
  void stop();

  // Thread-safe (one writer each): the latest setpoint, and flight requests.
  void set_command(const SessionCommand& command);
  std::uint32_t request(FlightRequest request);

  // io thread only. Stores `command` as set_command does; if the link is
  // ready and the drone flies under command, also runs a tick now (REF +
  // PCMD for this command in one AT datagram) and restarts the keep-alive
  // period from now, so a command computed from a pose leaves in the same
  // handler as the pose. Returns the send time, or TimePoint{} if nothing was sent.
  TimePoint send_now(const SessionCommand& command);
  // io thread (or before start()): every AT datagram sent and every navdata
  // datagram received is reported to `tap` (nullptr: none), with the local
  // and remote IPv4 endpoints and the read/send time.
  void set_tap(DatagramTap* tap) { sockets_.set_tap(tap); }
  // Thread-safe snapshot of the latest status (navdata included).
  SessionStatus status() const { return status_.load(); }

  std::uint16_t local_at_port() const { return sockets_.local_at_port(); }
  std::uint16_t local_navdata_port() const { return sockets_.local_navdata_port(); }
  const SessionSettings& settings() const { return driver_.settings(); }

 private:
  struct CommandSlot {
    std::array<double, 4> u{};
    bool hover = true;
    TimePoint time{};
  };

  void schedule();
  TimePoint tick(SessionTickCause cause);  // returns when its last AT datagram left ({}: none)
  void publish(double compute_time_s);

  SessionDriver driver_;  // the core, driven as the daemon's flight core drives it
  SessionSockets sockets_;
  asio::steady_timer timer_;
  SessionOutput output_;
  bool running_ = false;

  LatestValue<CommandSlot> command_;
  std::atomic<std::uint32_t> pending_requests_{0};                       // bit per FlightRequest
  std::array<std::atomic<std::uint32_t>, kRequestKinds> request_ids_{};  // latest id per kind
  std::atomic<std::uint32_t> request_counter_{0};
  double last_compute_time_s_ = 0.0;
  LatestValue<SessionStatus> status_;
  SessionChangeLog change_log_;  // io thread only
};

}  // namespace quadtrack::ardrone
