// What the AR.Drone session reports: link state, the flight request in
// progress, the last error (with the navdata that showed it), the latest
// decoded navdata and the link counters. Trivially copyable, so it crosses
// threads through a LatestValue slot without locks or allocation.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <string>

#include "quadtrack/ardrone/navdata.hpp"
#include "quadtrack/common/clock.hpp"

namespace quadtrack::ardrone {

enum class LinkState : std::uint8_t {
  kIdle,          // not started
  kConnecting,    // triggering navdata; no AT command is sent before navdata is read
  kConfiguring,   // REF + PCMD streaming; CONFIG handshakes (navdata_demo, ids, limits) running
  kReady,         // configured: take-off and motion commands are accepted
  kConfigFailed,  // streaming, but a CONFIG was not acknowledged (error_key): no take-off
};

enum class FlightRequest : std::uint8_t { kNone, kTakeoff, kLand, kEmergency, kClearEmergency };

enum class RequestState : std::uint8_t {
  kNone,        // no request yet
  kPending,     // waiting for navdata (the link is connecting)
  kInProgress,  // REF bits changed, waiting for navdata to confirm
  kDone,        // confirmed by navdata
  kFailed,      // refused or timed out: see SessionStatus::error
};

enum class SessionError : std::uint8_t {
  kNone,
  kNoNavdata,              // no valid navdata within connect_timeout_ms (still trying)
  kConfigNotAcknowledged,  // a CONFIG got no ACK (or the ACK did not clear): error_key
  kNotReady,               // request refused: link not connected or not configured
  kTakeoffRefused,         // not landed, or a pre-flight fault bit is set (error_state)
  kTakeoffTimeout,         // no TAKING OFF / HOVERING in time; the take-off bit was cleared
  kLandTimeout,            // not LANDED within land_timeout_ms
  kEmergencyTimeout,       // bit 31 did not set while REF bit 8 was held
  kEmergencyClearTimeout,  // bit 31 did not clear while REF bit 8 was held
  kNotInEmergency,         // clear-emergency refused: bit 31 is not set
  kUnexpectedLanding,      // the drone landed by itself (low battery?) while asked to fly
  kUnexpectedEmergency,    // the drone went into emergency by itself
  kLinkLost,               // no valid navdata for link_lost_ms: session re-established
  kDroneRestarted,         // navdata renumbered or back in bootstrap: session re-established
  kBatteryLow,             // take-off refused: battery below min_takeoff_battery_pct (or unknown)
};
inline constexpr std::size_t kSessionErrorCount = 15;

std::string_view to_string(LinkState state);
std::string_view to_string(FlightRequest request);
std::string_view to_string(RequestState state);
std::string_view to_string(SessionError error);

struct SessionCounters {
  NavdataCounters navdata;            // decoded / rejected by reason
  std::uint64_t navdata_foreign = 0;  // datagrams on the navdata socket not from the drone
  std::uint64_t navdata_stale = 0;    // sequence not above the last one (dropped)
  // Sequence numbers no packet came for (the gaps, less the packets the
  // decoder rejected in them: each packet is counted once).
  std::uint64_t navdata_missing = 0;
  double navdata_rate_hz = 0.0;       // valid packets per second, over the last second
  std::uint64_t triggers_sent = 0;
  std::uint64_t at_datagrams_sent = 0;
  std::uint64_t at_commands_sent = 0;
  std::uint64_t comwdg_sent = 0;
  std::uint64_t send_errors = 0;  // datagrams the socket refused (dropped, never queued)
  std::uint64_t at_sends_deferred = 0;  // control ticks held back by min_at_interval_ms
  std::uint64_t config_retries = 0;
  std::uint64_t reconnects = 0;
  std::uint64_t errors = 0;                                        // every SessionError raised
  std::array<std::uint32_t, kSessionErrorCount> errors_by_kind{};  // by SessionError
  std::uint64_t requests_superseded = 0;  // dropped for an emergency pending or in progress
  std::uint64_t ticks = 0;
  double tick_jitter_max_ms = 0.0;   // largest |interval - period| between two sends
  double tick_jitter_mean_ms = 0.0;  // running mean of |interval - period|
};

struct SessionStatus {
  LinkState link = LinkState::kIdle;
  bool degraded = false;       // navdata silent > link_degraded_ms: hovering and re-triggering
  bool configured = false;     // every CONFIG of this connection acknowledged
  // kConfigFailed: the first key the drone did not acknowledge (a literal), else nullptr.
  const char* config_failed_key = nullptr;
  bool ref_takeoff = false;    // REF bit 9 as currently sent
  bool ref_emergency = false;  // REF bit 8 as currently sent
  bool pcmd_hover = true;      // the last PCMD was a hover (flag 0)

  FlightRequest request = FlightRequest::kNone;  // the latest request
  RequestState request_state = RequestState::kNone;
  std::uint32_t request_id = 0;

  // The standing error: the latest one raised, cleared when the link is
  // configured again (after link errors) and when a landing is confirmed.
  // counters.errors_by_kind keeps the history.
  SessionError error = SessionError::kNone;
  const char* error_key = nullptr;     // the drone config key, for kConfigNotAcknowledged
  std::uint32_t error_state = 0;       // navdata state word when the error was raised
  std::uint16_t error_ctrl_major = 0;  // navdata ctrl_state (major) then
  TimePoint error_time{};

  bool has_navdata = false;  // `navdata` holds a valid packet of this connection
  Navdata navdata;           // the latest valid packet
  TimePoint navdata_time{};

  std::uint32_t at_sequence = 0;  // the last sequence number sent
  SessionCounters counters;
  double compute_time_s = 0.0;  // time the last tick took (Session only)
};

// One line for logs and error messages, e.g. "takeoff_timeout (ctrl_state
// taking_off, state 0x4f800491)" or "config_not_acknowledged: control:altitude_max".
std::string describe_error(const SessionStatus& status);

}  // namespace quadtrack::ardrone
