#include "quadtrack/ardrone/session/session_core.hpp"

#include <algorithm>
#include <cmath>

#include "quadtrack/ardrone/navdata_state.hpp"
#include "quadtrack/ardrone/pcmd_mapping.hpp"

namespace quadtrack::ardrone {
namespace {

using std::chrono::duration;
using std::chrono::milliseconds;

bool has_bit(const Navdata& n, std::uint32_t mask) { return state_bits::has(n.state, mask); }

CtrlState major_of(const Navdata& n) {
  return n.has_demo ? static_cast<CtrlState>(n.demo.major()) : CtrlState::kDefault;
}

}  // namespace

SessionCore::SessionCore(const SessionSettings& settings)
    : settings_(settings), handshake_(settings) {}

void SessionCore::start(TimePoint now) {
  status_.link = LinkState::kConnecting;
  status_.has_navdata = false;
  status_.configured = false;
  status_.degraded = false;
  connect_start_ = now;
  trigger_due_ = true;
  connect_error_raised_ = false;
  accept_any_sequence_ = true;
  retriggered_ = false;
  stale_run_ = 0;
  rate_window_start_ = now;
  rate_window_packets_ = 0;
  sequence_.reset();
  status_.at_sequence = 0;
}

void SessionCore::clear_error() {
  status_.error = SessionError::kNone;
  status_.error_key = nullptr;
}

void SessionCore::raise(SessionError error, TimePoint now, const char* key) {
  ++status_.counters.errors_by_kind[static_cast<std::size_t>(error)];
  status_.error = error;
  status_.error_key = key;
  status_.error_state = status_.navdata.state;
  status_.error_ctrl_major = status_.navdata.has_demo ? status_.navdata.demo.major() : 0;
  status_.error_time = now;
  ++status_.counters.errors;
}

void SessionCore::restart_link(TimePoint now, SessionError reason) {
  ++status_.counters.reconnects;
  raise(reason, now);
  // Land and emergency survive the reconnect (applied once navdata is read again);
  // a take-off or an emergency clear must be asked for again.
  if (op_ == Op::kLand || op_ == Op::kEmergency) {
    pending_ = op_ == Op::kLand ? FlightRequest::kLand : FlightRequest::kEmergency;
    request_new_ = true;
    status_.request_state = RequestState::kPending;
  } else if (op_ != Op::kNone) {
    status_.request_state = RequestState::kFailed;
  }
  op_ = Op::kNone;
  emergency_bit_ = false;
  start(now);
}

std::uint32_t SessionCore::request(FlightRequest request, TimePoint /*now*/, std::uint32_t id) {
  const bool emergency_standing =
      (request_new_ && pending_ == FlightRequest::kEmergency) || op_ == Op::kEmergency;
  if (emergency_standing && request != FlightRequest::kEmergency) {
    ++status_.counters.requests_superseded;
    return id != 0 ? id : status_.request_id + 1;
  }
  pending_ = request;
  request_new_ = request != FlightRequest::kNone;
  status_.request = request;
  status_.request_state = RequestState::kPending;
  status_.request_id = id != 0 ? id : status_.request_id + 1;
  return status_.request_id;
}

bool SessionCore::airborne_now() const {
  const Navdata& n = status_.navdata;
  return n.has_demo ? is_airborne(n.demo.major()) : has_bit(n, state_bits::kFlying);
}

bool SessionCore::flying_under_command() const {
  const CtrlState major = major_of(status_.navdata);
  return status_.link == LinkState::kReady && takeoff_ && op_ == Op::kNone &&
         (major == CtrlState::kHovering || major == CtrlState::kFlying);
}

bool SessionCore::may_send_now(TimePoint now) const {
  if (!flying_under_command() || status_.degraded) return false;
  return !has_sent_at_ || now - last_at_sent_ >= milliseconds(settings_.min_at_interval_ms);
}

bool SessionCore::landed_now() const {
  const Navdata& n = status_.navdata;
  if (has_bit(n, state_bits::kFlying)) return false;
  return !n.has_demo || major_of(n) == CtrlState::kLanded;
}

bool SessionCore::accept_sequence(const Navdata& navdata, TimePoint now) {
  const bool connected = status_.link != LinkState::kConnecting;
  bool renumbered = false;
  // A repeat of the last number is a duplicated datagram even while the com
  // watchdog lets the numbering restart (found by tools/scenarios).
  const bool repeat = connected && navdata.sequence == last_sequence_;
  if (accept_any_sequence_ && !repeat) {
    // A lower number right after a re-trigger: the drone started a new link for us.
    renumbered = connected && retriggered_ && navdata.sequence < last_sequence_;
  } else if (navdata.sequence <= last_sequence_) {
    ++status_.counters.navdata_stale;
    if (!connected || ++stale_run_ < kRenumberedAfterStalePackets) return false;
    renumbered = true;
  } else if (navdata.sequence > last_sequence_ + 1) {
    // A packet the decoder rejected left a gap too: it is counted as rejected
    // already, so only the numbers no packet came for are missing.
    const std::uint64_t gap = navdata.sequence - last_sequence_ - 1;
    status_.counters.navdata_missing += gap > rejected_since_valid_ ? gap - rejected_since_valid_ : 0;
  }
  rejected_since_valid_ = 0;
  if (renumbered) restart_link(now, SessionError::kDroneRestarted);
  last_sequence_ = navdata.sequence;
  stale_run_ = 0;
  retriggered_ = false;
  // ARDroneTool resets its expected number on the com watchdog (docs/protocols/ardrone.md §3.8).
  accept_any_sequence_ = state_bits::has(navdata.state, state_bits::kComWatchdog);
  return true;
}

void SessionCore::on_navdata(std::span<const std::uint8_t> packet, TimePoint now) {
  if (status_.link == LinkState::kIdle) return;
  Navdata navdata;
  const NavdataError error = decode_navdata(packet, navdata);
  status_.counters.navdata.count(error);
  if (error != NavdataError::kOk) {
    ++rejected_since_valid_;
    return;
  }
  if (!accept_sequence(navdata, now)) return;

  // Back in bootstrap after leaving it: the drone rebooted (or dropped us).
  if (status_.link != LinkState::kConnecting && seen_non_bootstrap_ && navdata.bootstrap())
    restart_link(now, SessionError::kDroneRestarted);

  status_.navdata = navdata;
  status_.has_navdata = true;
  status_.navdata_time = now;
  status_.degraded = false;
  last_valid_ = now;
  ++rate_window_packets_;
  update_rate(now);
  if (!navdata.bootstrap()) seen_non_bootstrap_ = true;
  if (status_.link == LinkState::kConnecting) adopt(navdata, now);
}

void SessionCore::adopt(const Navdata& navdata, TimePoint /*now*/) {
  // Never impose a state on a drone we just (re)connected to
  // (docs/protocols/ardrone.md §7 step 3).
  const bool emergency = state_bits::has(navdata.state, state_bits::kEmergency);
  // ... unless the caller asked it to land: a reconnect must not undo that.
  takeoff_ = airborne_now() && !emergency && !want_landed_;
  airborne_confirmed_ = takeoff_;
  emergency_bit_ = false;
  seen_non_bootstrap_ = !navdata.bootstrap();
  sequence_.reset();
  HandshakeStart start;
  start.bootstrap = navdata.bootstrap();
  start.navdata_demo = state_bits::has(navdata.state, state_bits::kNavdataDemo);
  start.airborne = airborne_now();
  // Airborne and out of bootstrap, it kept what we configured (a pause or a
  // drop without reboot): only what changed. Back in bootstrap it may have
  // restarted (a software restart in the air): its multi-config session, and
  // with it our limits, may be gone, so the ids and limits go again.
  start.configured_before = configured_once_ && start.airborne && !start.bootstrap;
  handshake_.restart(start);
  status_.link = LinkState::kConfiguring;
  status_.configured = false;
  status_.config_failed_key = nullptr;
}

void SessionCore::update_rate(TimePoint now) {
  const double elapsed = duration<double>(now - rate_window_start_).count();
  if (elapsed < 1.0) return;
  status_.counters.navdata_rate_hz = static_cast<double>(rate_window_packets_) / elapsed;
  rate_window_start_ = now;
  rate_window_packets_ = 0;
}

void SessionCore::track_jitter(TimePoint now) {
  ++status_.counters.ticks;
  if (has_last_tick_) {
    const double interval_ms = duration<double, std::milli>(now - last_tick_).count();
    const double jitter = std::abs(interval_ms - settings_.period_ms);
    auto& c = status_.counters;
    c.tick_jitter_max_ms = std::max(c.tick_jitter_max_ms, jitter);
    const double n = static_cast<double>(c.ticks - 1);
    c.tick_jitter_mean_ms += (jitter - c.tick_jitter_mean_ms) / n;
  }
  last_tick_ = now;
  has_last_tick_ = true;
}

void SessionCore::send_trigger(TimePoint now, SessionOutput& out) {
  out.send_trigger = true;
  last_trigger_ = now;
  trigger_due_ = false;
  // docs/protocols/ardrone.md §5.3: reset the expected number on re-trigger.
  accept_any_sequence_ = true;
  ++status_.counters.triggers_sent;
}

void SessionCore::update_connecting(TimePoint now, SessionOutput& out) {
  if (trigger_due_ || now - last_trigger_ >= milliseconds(settings_.trigger_interval_ms))
    send_trigger(now, out);
  if (!connect_error_raised_ && now - connect_start_ > milliseconds(settings_.connect_timeout_ms)) {
    raise(SessionError::kNoNavdata, now);
    connect_error_raised_ = true;
  }
}

void SessionCore::finish_op(RequestState result, SessionError error, TimePoint now) {
  status_.request_state = result;
  if (error != SessionError::kNone) raise(error, now);
  // A confirmed landing ends what went before: the drone is down and idle.
  if (result == RequestState::kDone && status_.request == FlightRequest::kLand) clear_error();
  op_ = Op::kNone;
}

void SessionCore::begin_request(TimePoint now) {
  const FlightRequest r = pending_;
  const Navdata& n = status_.navdata;
  const bool emergency = has_bit(n, state_bits::kEmergency);
  const bool linked = status_.link != LinkState::kConnecting && status_.has_navdata;
  if (!linked && (r == FlightRequest::kLand || r == FlightRequest::kEmergency)) {
    status_.request_state = RequestState::kPending;  // applied once navdata is read
    return;
  }
  request_new_ = false;
  if (op_ == Op::kEmergency || op_ == Op::kClearEmergency) emergency_bit_ = false;
  op_ = Op::kNone;
  op_start_ = now;
  status_.request_state = RequestState::kInProgress;
  switch (r) {
    case FlightRequest::kNone:
      return;
    case FlightRequest::kLand:
      want_landed_ = true;
      takeoff_ = false;
      airborne_confirmed_ = false;
      if (landed_now()) return finish_op(RequestState::kDone, SessionError::kNone, now);
      op_ = Op::kLand;
      return;
    case FlightRequest::kEmergency:
      takeoff_ = false;
      airborne_confirmed_ = false;
      if (emergency) return finish_op(RequestState::kDone, SessionError::kNone, now);
      emergency_bit_ = true;  // held until bit 31 shows it (an edge for the drone)
      op_ = Op::kEmergency;
      return;
    case FlightRequest::kClearEmergency:
      if (!linked) return finish_op(RequestState::kFailed, SessionError::kNotReady, now);
      if (!emergency) return finish_op(RequestState::kFailed, SessionError::kNotInEmergency, now);
      takeoff_ = false;  // never leave emergency with the take-off bit set
      emergency_bit_ = true;
      op_ = Op::kClearEmergency;
      return;
    case FlightRequest::kTakeoff:
      if (status_.link == LinkState::kConfigFailed) {
        status_.request_state = RequestState::kFailed;
        op_ = Op::kNone;
        return raise(SessionError::kConfigNotAcknowledged, now, handshake_.failed_key());
      }
      if (status_.link != LinkState::kReady || !status_.configured)
        return finish_op(RequestState::kFailed, SessionError::kNotReady, now);
      if ((n.state & state_bits::kPreflightFaults) != 0)
        return finish_op(RequestState::kFailed, SessionError::kTakeoffRefused, now);
      if (airborne_now()) {
        want_landed_ = false;
        takeoff_ = true;
        airborne_confirmed_ = true;
        return finish_op(RequestState::kDone, SessionError::kNone, now);
      }
      if (!landed_now())
        return finish_op(RequestState::kFailed, SessionError::kTakeoffRefused, now);
      if (!n.has_demo ||
          n.demo.battery_pct < static_cast<std::uint32_t>(settings_.min_takeoff_battery_pct))
        return finish_op(RequestState::kFailed, SessionError::kBatteryLow, now);
      // Flat trim on the ground first (docs/protocols/ardrone.md §3.4, §7 step 7); the take-off
      // bit follows.
      want_landed_ = false;
      takeoff_ = false;
      ftrim_ticks_left_ = kFtrimTicks;
      airborne_confirmed_ = false;
      takeoff_started_ = false;
      op_ = Op::kTakeoff;
      return;
  }
}

void SessionCore::track_op(TimePoint now) {
  const Navdata& n = status_.navdata;
  const bool emergency = has_bit(n, state_bits::kEmergency);
  const CtrlState major = major_of(n);
  const auto elapsed = now - op_start_;
  switch (op_) {
    case Op::kNone:
      return;
    case Op::kTakeoff:
      if (ftrim_ticks_left_ > 0) return;  // time-outs run from the take-off bit
      if (emergency) {
        takeoff_ = false;
        return finish_op(RequestState::kFailed, SessionError::kUnexpectedEmergency, now);
      }
      if (!takeoff_started_) {
        takeoff_started_ = major == CtrlState::kTakingOff || airborne_now();
        if (!takeoff_started_ && elapsed > milliseconds(settings_.takeoff_start_timeout_ms)) {
          takeoff_ = false;
          return finish_op(RequestState::kFailed, SessionError::kTakeoffTimeout, now);
        }
      }
      if (takeoff_started_) {
        if (major == CtrlState::kHovering || major == CtrlState::kFlying) {
          airborne_confirmed_ = true;
          return finish_op(RequestState::kDone, SessionError::kNone, now);
        }
        if (elapsed > milliseconds(settings_.takeoff_timeout_ms)) {
          takeoff_ = false;  // report what navdata showed, and do not leave it half done
          return finish_op(RequestState::kFailed, SessionError::kTakeoffTimeout, now);
        }
      }
      return;
    case Op::kLand:
      if (emergency)
        return finish_op(RequestState::kFailed, SessionError::kUnexpectedEmergency, now);
      if (landed_now()) return finish_op(RequestState::kDone, SessionError::kNone, now);
      if (elapsed > milliseconds(settings_.land_timeout_ms))
        return finish_op(RequestState::kFailed, SessionError::kLandTimeout, now);
      return;
    case Op::kEmergency:
      // Blind (degraded), bit 8 is held: a lost link keeps the request across
      // the reconnect rather than giving it up here.
      if (emergency ||
          (!status_.degraded && elapsed > milliseconds(settings_.emergency_timeout_ms))) {
        emergency_bit_ = false;
        return finish_op(emergency ? RequestState::kDone : RequestState::kFailed,
                         emergency ? SessionError::kNone : SessionError::kEmergencyTimeout, now);
      }
      return;
    case Op::kClearEmergency:
      if (!emergency || elapsed > milliseconds(settings_.emergency_timeout_ms)) {
        emergency_bit_ = false;
        return finish_op(!emergency ? RequestState::kDone : RequestState::kFailed,
                         !emergency ? SessionError::kNone : SessionError::kEmergencyClearTimeout,
                         now);
      }
      return;
  }
}

void SessionCore::watch_unrequested_changes(TimePoint now) {
  if (op_ != Op::kNone || !takeoff_ || !status_.has_navdata) return;
  const Navdata& n = status_.navdata;
  if (has_bit(n, state_bits::kEmergency)) {
    takeoff_ = false;
    airborne_confirmed_ = false;
    raise(SessionError::kUnexpectedEmergency, now);
    return;
  }
  const CtrlState major = major_of(n);
  if (airborne_confirmed_ && (major == CtrlState::kLanding || major == CtrlState::kLanded)) {
    takeoff_ = false;  // it lands by itself (low battery): do not take off again after
    airborne_confirmed_ = false;
    raise(SessionError::kUnexpectedLanding, now);
  }
}

void SessionCore::build_stream(TimePoint now, const SessionCommand& command, TimePoint command_time,
                               AtBatch& stream) {
  const Navdata& n = status_.navdata;
  const bool fresh = now - command_time <= milliseconds(settings_.command_timeout_ms);
  // Motion only when flying and healthy; everything else is position hold.
  const bool move = !command.hover && fresh && !status_.degraded && flying_under_command();
  const Pcmd pcmd = move ? pcmd_from_control(command.u) : Pcmd::hover();
  const bool trimming = op_ == Op::kTakeoff && ftrim_ticks_left_ > 0 && landed_now();
  if (trimming) sequence_.append([&](std::uint32_t seq) { return stream.ftrim(seq); });
  const std::uint32_t ref = ref_bits::make(takeoff_, emergency_bit_);
  sequence_.append([&](std::uint32_t seq) { return stream.ref(seq, ref); });
  sequence_.append([&](std::uint32_t seq) { return stream.pcmd(seq, pcmd); });
  if (op_ == Op::kTakeoff && ftrim_ticks_left_ > 0 && (!trimming || --ftrim_ticks_left_ == 0)) {
    ftrim_ticks_left_ = 0;
    takeoff_ = true;  // from the next tick on
    op_start_ = now;
  }
  if (has_bit(n, state_bits::kComWatchdog) && !n.bootstrap()) {
    if (sequence_.append([&](std::uint32_t seq) { return stream.comwdg(seq); }))
      ++status_.counters.comwdg_sent;
  }
  status_.ref_takeoff = takeoff_;
  status_.ref_emergency = emergency_bit_;
  status_.pcmd_hover = pcmd.is_hover();
}

void SessionCore::update(TimePoint now, const SessionCommand& command, TimePoint command_time,
                         SessionOutput& out) {
  out.send_trigger = false;
  out.at_count = 0;
  out.at[0].clear();
  out.at[1].clear();
  if (status_.link == LinkState::kIdle) return;
  track_jitter(now);
  update_rate(now);

  if (status_.link != LinkState::kConnecting) {
    const auto silence = now - last_valid_;
    if (silence > milliseconds(settings_.link_lost_ms)) {
      restart_link(now, SessionError::kLinkLost);
    } else {
      status_.degraded = silence > milliseconds(settings_.link_degraded_ms);
      if (status_.degraded && now - last_trigger_ >= milliseconds(settings_.trigger_interval_ms)) {
        send_trigger(now, out);
        retriggered_ = true;
      }
    }
  }
  if (request_new_) begin_request(now);
  if (status_.link == LinkState::kConnecting) return update_connecting(now, out);

  track_op(now);
  watch_unrequested_changes(now);

  AtBatch& stream = out.at[0];
  AtBatch& config = out.at[1];
  build_stream(now, command, command_time, stream);
  // Every configuring tick ends in the promotion check, also when the plan is
  // empty: a drone that kept its configuration across a drop (airborne,
  // configured by us before) has nothing left to send (issue 24).
  if (status_.link == LinkState::kConfiguring) update_configuring(now, stream, config);
  out.at_count = config.empty() ? 1 : 2;
  count_sent(out, now);
}

void SessionCore::update_configuring(TimePoint now, AtBatch& stream, AtBatch& config) {
  handshake_.update(now, status_.navdata.state, sequence_, stream, config);  // no-op when done
  if (const char* key = handshake_.take_new_failure())
    raise(SessionError::kConfigNotAcknowledged, now, key);
  status_.counters.config_retries = handshake_.retries();
  if (!handshake_.done()) return;
  status_.configured = handshake_.failed_key() == nullptr;
  status_.config_failed_key = handshake_.failed_key();
  status_.link = status_.configured ? LinkState::kReady : LinkState::kConfigFailed;
  if (!status_.configured) return;
  configured_once_ = true;
  // Recovered: the link errors that led here no longer stand.
  const SessionError e = status_.error;
  if (e == SessionError::kNoNavdata || e == SessionError::kLinkLost ||
      e == SessionError::kDroneRestarted || e == SessionError::kConfigNotAcknowledged)
    clear_error();
}

void SessionCore::count_sent(const SessionOutput& out, TimePoint now) {
  if (out.at_count > 0) {
    last_at_sent_ = now;
    has_sent_at_ = true;
  }
  status_.counters.at_datagrams_sent += out.at_count;
  for (const AtBatch& datagram : out.datagrams())
    status_.counters.at_commands_sent += datagram.command_count();
  status_.at_sequence = sequence_.last();
}

void SessionCore::stop(TimePoint now, SessionOutput& out) {
  out.send_trigger = false;
  out.at_count = 0;
  out.at[0].clear();
  out.at[1].clear();
  // AT commands go out only once navdata was read (never in kConnecting).
  if (status_.link == LinkState::kConfiguring || status_.link == LinkState::kReady ||
      status_.link == LinkState::kConfigFailed) {
    AtBatch& last = out.at[0];
    const std::uint32_t ref = ref_bits::make(takeoff_, emergency_bit_);
    sequence_.append([&](std::uint32_t seq) { return last.ref(seq, ref); });
    sequence_.append([&](std::uint32_t seq) { return last.pcmd(seq, Pcmd::hover()); });
    status_.pcmd_hover = true;
    out.at_count = 1;
    count_sent(out, now);
  }
  status_.link = LinkState::kIdle;
}

}  // namespace quadtrack::ardrone
