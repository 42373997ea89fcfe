// The AR.Drone session without sockets: a state machine driven by navdata
// packets and ticks, each with the time it happens, so tests can run it on a
// virtual clock. The Session (session.hpp) runs it over Asio.
//
// Start-up (docs/protocols/ardrone.md §7): trigger navdata until a valid packet arrives; adopt the
// drone's state from it (an airborne drone keeps the take-off bit, so
// connecting never lands it); then stream REF + PCMD (+ COMWDG when bit 30 is
// set) every tick while the CONFIG handshake runs. Take-off, land and
// emergency are REF bit changes confirmed by navdata, with time-outs. A silent
// link first hovers and re-triggers, then is re-established from scratch.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "quadtrack/ardrone/at_encoder.hpp"
#include "quadtrack/ardrone/navdata.hpp"
#include "quadtrack/ardrone/session/config_handshake.hpp"
#include "quadtrack/ardrone/session/sequence_counter.hpp"
#include "quadtrack/ardrone/session/session_settings.hpp"
#include "quadtrack/ardrone/session/session_status.hpp"
#include "quadtrack/model/quadrotor_model.hpp"

namespace quadtrack::ardrone {

// The caller's latest command.
struct SessionCommand {
  model::Control u = model::Control::Zero();  // normalized [-1, 1], controller frame
  bool hover = true;                          // true: PCMD flag 0 (position hold), u ignored
};

// What one tick sends, in this order: the trigger (to the navdata port), then
// the AT datagrams (to the AT port).
struct SessionOutput {
  bool send_trigger = false;
  std::array<AtBatch, 2> at;  // [0] REF + PCMD (+ COMWDG, CTRL 5); [1] CONFIG_IDS + CONFIG
  std::size_t at_count = 0;

  std::span<const AtBatch> datagrams() const { return {at.data(), at_count}; }
};

class SessionCore {
 public:
  // Consecutive packets below the last sequence after which the drone is taken
  // to have renumbered its navdata (rebooted or dropped us): node-ar-drone
  // drops such a stream for ever (docs/protocols/ardrone.md §5.3); we re-establish the session.
  static constexpr int kRenumberedAfterStalePackets = 5;
  // FTRIM is not acknowledged; clients repeat it (node-ar-drone 10 times). We
  // send it on this many ticks before setting the take-off bit.
  static constexpr int kFtrimTicks = 3;

  explicit SessionCore(const SessionSettings& settings);

  // Begins (or restarts) connecting at `now`.
  void start(TimePoint now);
  // One datagram received on the navdata socket from the drone.
  void on_navdata(std::span<const std::uint8_t> packet, TimePoint now);
  // Latches a flight request; returns its id (status().request_id): `id`, or
  // the next one if 0. An emergency is never lost or overtaken: while one is
  // latched or in progress, any other request is dropped (counted as
  // requests_superseded).
  std::uint32_t request(FlightRequest request, TimePoint now, std::uint32_t id = 0);
  // One tick: `command` was set at `command_time` (older than
  // command_timeout_ms decays to hover). Fills `out` with what to send now.
  void update(TimePoint now, const SessionCommand& command, TimePoint command_time,
              SessionOutput& out);
  // The last datagram before stopping: REF with the bits as sent now and a
  // hover PCMD, so the drone holds position rather than its last motion
  // until its own watchdog (empty if no AT command was ever sent). Then idle.
  void stop(TimePoint now, SessionOutput& out);
  // The socket refused a datagram (counted; the next tick resends full state).
  void on_send_error() { ++status_.counters.send_errors; }
  // The drone flies and takes motion commands (take-off confirmed, no request running).
  bool flying_under_command() const;
  // A control tick may send at `now`: flying under command, navdata not late,
  // and min_at_interval_ms since the last AT datagram (the send-rate ceiling).
  bool may_send_now(TimePoint now) const;
  // A control tick that may not send because of the ceiling (counted).
  void on_send_deferred() { ++status_.counters.at_sends_deferred; }

  const SessionStatus& status() const { return status_; }
  const SessionSettings& settings() const { return settings_; }

 private:
  enum class Op : std::uint8_t { kNone, kTakeoff, kLand, kEmergency, kClearEmergency };

  bool accept_sequence(const Navdata& navdata, TimePoint now);
  void adopt(const Navdata& navdata, TimePoint now);
  void restart_link(TimePoint now, SessionError reason);
  void raise(SessionError error, TimePoint now, const char* key = nullptr);
  void clear_error();
  void count_sent(const SessionOutput& out, TimePoint now);
  void begin_request(TimePoint now);
  void finish_op(RequestState result, SessionError error, TimePoint now);
  void track_op(TimePoint now);
  void watch_unrequested_changes(TimePoint now);
  void update_rate(TimePoint now);
  void track_jitter(TimePoint now);
  void update_connecting(TimePoint now, SessionOutput& out);
  // The CONFIG handshake's tick, then ready (or config_failed) once it is done.
  void update_configuring(TimePoint now, AtBatch& stream, AtBatch& config);
  void send_trigger(TimePoint now, SessionOutput& out);
  void build_stream(TimePoint now, const SessionCommand& command, TimePoint command_time,
                    AtBatch& stream);
  bool airborne_now() const;
  bool landed_now() const;

  SessionSettings settings_;
  SessionStatus status_;
  ConfigHandshake handshake_;
  SequenceCounter sequence_;

  // Link.
  TimePoint connect_start_{};
  TimePoint last_trigger_{};
  bool trigger_due_ = false;
  bool connect_error_raised_ = false;
  TimePoint last_valid_{};
  bool accept_any_sequence_ = true;  // after a (re)trigger or state bit 30
  bool retriggered_ = false;         // a re-trigger was sent since the last valid packet
  std::uint32_t last_sequence_ = 0;
  bool seen_non_bootstrap_ = false;  // this connection has left bootstrap
  int stale_run_ = 0;
  std::uint64_t rejected_since_valid_ = 0;  // decoder rejects since the last accepted packet
  TimePoint rate_window_start_{};
  std::uint64_t rate_window_packets_ = 0;
  TimePoint last_tick_{};
  bool has_last_tick_ = false;
  TimePoint last_at_sent_{};
  bool has_sent_at_ = false;

  // Flight.
  bool takeoff_ = false;
  bool emergency_bit_ = false;
  bool airborne_confirmed_ = false;  // we saw it hover/fly since the take-off bit was set
  bool want_landed_ = false;         // a land request stands (until a take-off request)
  Op op_ = Op::kNone;
  bool takeoff_started_ = false;
  int ftrim_ticks_left_ = 0;
  TimePoint op_start_{};
  bool configured_once_ = false;  // a handshake of this session completed without a failure
  FlightRequest pending_ = FlightRequest::kNone;  // latched, not yet begun
  bool request_new_ = false;
};

}  // namespace quadtrack::ardrone
