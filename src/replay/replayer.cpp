#include "quadtrack/replay/replayer.hpp"

#include <arpa/inet.h>

#include <charconv>
#include <cmath>
#include <limits>

#include "quadtrack/ardrone/at_parser.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/daemon/flight_core.hpp"
#include "quadtrack/inspect/vrpn_capture.hpp"
#include "quadtrack/mocap/frames.hpp"

namespace quadtrack::replay {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kMaxOtherTrackers = 8;

bool parse_ipv4(std::string_view text, std::uint32_t& address) {
  const std::string s(text);
  in_addr a{};
  if (::inet_pton(AF_INET, s.c_str(), &a) != 1) return false;
  address = ntohl(a.s_addr);
  return true;
}

// What a datagram to the drone's AT port is: the REF + PCMD stream that every
// connected session tick sends (at[0]), or the CONFIG datagram that follows it.
bool is_stream_datagram(std::span<const std::uint8_t> bytes) {
  ardrone::AtDatagramReader reader(bytes);
  ardrone::AtCommand command;
  for (ardrone::AtParseStatus s; (s = reader.next(command)) != ardrone::AtParseStatus::kEnd;) {
    if (s != ardrone::AtParseStatus::kOk) continue;
    if (command.type == ardrone::AtCommandType::kRef) return true;
    if (command.type == ardrone::AtCommandType::kConfigIds) return false;
  }
  return false;
}

// The datagram's (last) PCMD; false if it has none.
bool find_pcmd(std::span<const std::uint8_t> bytes, ardrone::Pcmd& pcmd) {
  ardrone::AtDatagramReader reader(bytes);
  ardrone::AtCommand command;
  bool found = false;
  for (ardrone::AtParseStatus s; (s = reader.next(command)) != ardrone::AtParseStatus::kEnd;) {
    if (s != ardrone::AtParseStatus::kOk) continue;
    if (command.type == ardrone::AtCommandType::kPcmd ||
        command.type == ardrone::AtCommandType::kPcmdMag) {
      pcmd = command.pcmd();
      found = true;
    }
  }
  return found;
}

}  // namespace

bool parse_endpoint(std::string_view text, std::uint32_t& address, std::uint16_t& port) {
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos) return parse_ipv4(text, address);
  const std::string_view digits = text.substr(colon + 1);
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec != std::errc{} || end != digits.data() + digits.size() || value == 0 || value > 65535)
    return false;
  if (!parse_ipv4(text.substr(0, colon), address)) return false;
  port = static_cast<std::uint16_t>(value);
  return true;
}

CaptureEndpoints CaptureEndpoints::from_settings(const daemon::DaemonSettings& settings) {
  CaptureEndpoints e;
  if (!parse_ipv4(settings.session.host, e.drone_address))
    throw config::ConfigError(
        "drone.host",
        "'" + settings.session.host + "' is not an IPv4 address (give --drone HOST:PORT)");
  e.drone_at_port = static_cast<std::uint16_t>(settings.session.at_port);
  e.drone_navdata_port = static_cast<std::uint16_t>(settings.session.navdata_port);
  if (!parse_ipv4(settings.mocap.server.host, e.mocap_address))
    throw config::ConfigError(
        "mocap.tracker",
        "'" + settings.mocap.server.host + "' is not an IPv4 address (give --mocap HOST:PORT)");
  e.mocap_port = settings.mocap.server.port;
  return e;
}

struct Replayer::Impl {
  Impl(const daemon::DaemonSettings& s, const CaptureEndpoints& e)
      : settings(s),
        endpoints(e),
        core(daemon::make_flight_loop(s, TimePoint{}), s.session),
        vrpn(e.mocap_port),
        converter(s.mocap.frame) {
    tracker = s.mocap.subscriptions.front().tracker;
    sensor = s.mocap.subscriptions.front().sensor;
    poses.reserve(64);
  }

  daemon::DaemonSettings settings;
  CaptureEndpoints endpoints;
  daemon::FlightCore core;
  inspect::VrpnCapture vrpn;
  mocap::FrameConverter converter;
  std::string tracker;
  std::int32_t sensor = 0;
  TickHandler handler;
  TimePoint now{};  // of the packet being fed to `vrpn`
  const inspect::VrpnCapture::Handler vrpn_handler = [this](const inspect::VrpnEvent& e) {
    on_vrpn(e);
  };

  ReplayCounters counters;
  CommandDiff diff;
  std::vector<std::string> other_trackers;
  TimePoint first{}, last{};

  bool session_started = false;
  ardrone::SessionOutput session_out;

  // Poses of the packet at hand not ticked yet (a frame may hold several).
  std::vector<mocap::TrackedPose> poses;
  std::size_t next_pose = 0;

  // The last tick, until what the capture says about it is known.
  ReplayTick tick;
  bool pending = false;              // `tick` not reported yet
  bool awaiting_send = false;        // the session would send for it at once: the next datagram
  bool compare_next_stream = false;  // its datagrams began with a trigger: PCMD in the next one
  bool group_open = false;  // the last packet was a session datagram (a trigger or REF/PCMD)
  bool group_trigger_only = false;  // ... and it was a trigger

  void feed(const inspect::CapturedPacket& p) {
    const TimePoint t = capture_time(p);
    if (counters.frames == 0) first = t;
    last = t;
    ++counters.frames;
    const bool udp = p.transport == inspect::Transport::kUdp;
    // By address and port: on loopback the drone's address is ours too.
    const bool to_drone = udp && p.destination.ipv4 == endpoints.drone_address;
    if (to_drone && p.destination.port == endpoints.drone_at_port) {
      on_session_datagram(t, is_stream_datagram(p.payload) ? Kind::kStream : Kind::kConfig,
                          p.payload);
      return;
    }
    if (to_drone && p.destination.port == endpoints.drone_navdata_port) {
      on_session_datagram(t, Kind::kTrigger, p.payload);
      return;
    }
    // Anything else is input (or unrelated): what the session sent before it is complete.
    settle_missing();
    fire_deadlines(t, /*stop_at_send=*/false);
    if (udp && p.source.ipv4 == endpoints.drone_address &&
        p.source.port == endpoints.drone_navdata_port) {
      ++counters.navdata;
      if (!session_started) {
        ++counters.navdata_early;  // the daemon had no socket for it yet
        return;
      }
      core.on_navdata(p.payload, t);
      return;
    }
    now = t;
    vrpn.feed(p, vrpn_handler);
    tick_poses();
  }

  enum class Kind : std::uint8_t { kTrigger, kStream, kConfig };

  void on_session_datagram(TimePoint t, Kind kind, std::span<const std::uint8_t> bytes) {
    if (kind == Kind::kConfig) return;  // the CONFIG datagram of the tick before
    if (kind == Kind::kStream && group_open && group_trigger_only) {
      // The REF/PCMD datagram of the tick that sent the trigger just before.
      group_trigger_only = false;
      if (compare_next_stream) {
        compare_next_stream = false;
        compare(bytes);
      }
      return;
    }
    // A new session tick. Unless the last flight-loop tick waits for it, the
    // previous one is complete, and queued poses or a deadline may come
    // first: this is the session's keep-alive timer, and of two expired
    // timers asio runs the one due first (Session::schedule's due time).
    if (!awaiting_send) {
      settle();
      if (!awaiting_send && session_started)
        fire_deadlines(std::min(core.keepalive_due(), t), true);
    }
    const bool attributed = awaiting_send;
    awaiting_send = false;
    session_tick(t, attributed);
    group_open = true;
    group_trigger_only = kind == Kind::kTrigger;
    if (!attributed) return;  // the keep-alive
    tick.sent = true;
    // As the daemon computes it (to the same rounding).
    const daemon::FlightLoopInput& in = core.input();
    tick.latency_us =
        in.has_pose ? std::chrono::duration<double, std::micro>(t - in.pose.receive_time).count()
                    : kNaN;
    ++counters.sends;
    if (kind == Kind::kStream) {
      compare(bytes);
    } else {
      compare_next_stream = true;
    }
  }

  void compare(std::span<const std::uint8_t> recorded_bytes) {
    ardrone::Pcmd recorded;
    // The replayed session's datagram of this tick (parsed only when compared).
    ardrone::Pcmd group_replayed;
    if (session_out.at_count == 0 || !find_pcmd(session_out.at[0].bytes(), group_replayed) ||
        !find_pcmd(recorded_bytes, recorded))
      return;
    tick.compared = true;
    tick.recorded = recorded;
    tick.replayed = group_replayed;
    ++diff.compared;
    if (recorded.is_hover() != group_replayed.is_hover()) ++diff.flag_mismatches;
    const std::array<float, 4> a = {group_replayed.roll, group_replayed.pitch, group_replayed.gaz,
                                    group_replayed.yaw};
    const std::array<float, 4> b = {recorded.roll, recorded.pitch, recorded.gaz, recorded.yaw};
    for (std::size_t i = 0; i < 4; ++i) {
      const double d = std::abs(static_cast<double>(a[i]) - static_cast<double>(b[i]));
      diff.max_abs[i] = std::max(diff.max_abs[i], d);
      diff.sum_sq[i] += d * d;
    }
  }

  // The session's datagrams of the last tick are all in: report it and tick
  // the poses that wait behind it (each may wait for its own datagram).
  void settle() {
    group_open = false;
    group_trigger_only = false;
    compare_next_stream = false;
    report();
    tick_poses();
  }

  // Before an input: a tick still waiting for its datagram sent none.
  void settle_missing() {
    for (;;) {
      settle();
      if (!awaiting_send) return;
      awaiting_send = false;
      ++counters.sends_missing;
    }
  }

  void report() {
    if (!pending) return;
    pending = false;
    if (handler) handler(tick);
  }

  void tick_poses() {
    while (!awaiting_send && next_pose < poses.size()) {
      report();
      const mocap::TrackedPose& pose = poses[next_pose++];
      flight_tick(daemon::TickCause::kPose, &pose);
    }
    if (next_pose == poses.size()) {
      poses.clear();
      next_pose = 0;
    }
  }

  // Deadline ticks due before `t` (at `t` itself the socket's handler runs
  // first: asio's reactor queues ready descriptors before expired timers).
  // Before a session datagram (stop_at_send) a deadline tick that sends
  // stops here: that datagram is its.
  void fire_deadlines(TimePoint t, bool stop_at_send) {
    while (core.deadline_before(t) && next_pose >= poses.size()) {
      report();
      flight_tick(daemon::TickCause::kDeadline, nullptr);
      if (!awaiting_send) continue;
      if (stop_at_send) return;
      awaiting_send = false;
      ++counters.sends_missing;
    }
  }

  void on_vrpn(const inspect::VrpnEvent& e) {
    const TimePoint t = now;
    if (e.kind != inspect::VrpnEvent::Kind::kMessage ||
        e.message->kind != mocap::vrpn::MessageKind::kPosQuat)
      return;
    const auto& report = std::get<mocap::vrpn::PosQuat>(e.message->body);
    const bool main = e.message->sender == tracker && report.sensor == sensor;
    if (!e.from_server || e.source.ipv4 != endpoints.mocap_address || !main) {
      ++counters.other_poses;
      if (!main && other_trackers.size() < kMaxOtherTrackers) {
        const std::string name(e.message->sender);
        bool seen = false;
        for (const auto& n : other_trackers) seen = seen || n == name;
        if (!seen) other_trackers.push_back(name);
      }
      return;
    }
    mocap::WorldPose world;
    if (!converter.to_world(report, world)) {
      ++counters.rejected_poses;
      return;
    }
    mocap::TrackedPose pose;
    pose.position = {world.position.x(), world.position.y(), world.position.z()};
    pose.orientation = {world.orientation.x(), world.orientation.y(), world.orientation.z(),
                        world.orientation.w()};
    pose.yaw = world.yaw;
    pose.sensor = report.sensor;
    pose.channel = e.message->channel;
    pose.server_time = e.message->header.time;
    pose.receive_time = t;
    pose.sequence = ++counters.poses;
    poses.push_back(pose);
  }

  // One session tick: the first is the session's start (the daemon arms its
  // deadline right after); then the keep-alive, or the send of the tick
  // before (`at_once`).
  void session_tick(TimePoint t, bool at_once) {
    if (!session_started) {
      core.start(t, session_out);
      session_started = true;
      core.begin_deadlines(t);
    } else if (at_once) {
      core.send_now(t, session_out);
    } else {
      core.keepalive(t, session_out);
    }
    ++counters.session_ticks;
  }

  void flight_tick(daemon::TickCause cause, const mocap::TrackedPose* pose) {
    daemon::FlightTickInput in;
    in.cause = cause;
    in.pose = pose;
    const daemon::FlightLoopOutput& out = core.tick(in);
    ++counters.ticks;
    ++(pose != nullptr ? counters.pose_ticks : counters.deadline_ticks);
    if (out.airborne) ++counters.airborne_ticks;
    if (out.result == daemon::SupervisorResult::kTransition) ++counters.transitions;
    tick = ReplayTick{};
    tick.in = &core.input();
    tick.out = &out;
    tick.latency_us = kNaN;
    pending = true;
    // Session::send_now: it sends at once if the drone flies under command.
    awaiting_send = core.hand_over(out.now) && session_started;
  }

  void finish() {
    vrpn.finish([](const inspect::VrpnEvent&) {});
    settle_missing();
  }
};

Replayer::Replayer(const daemon::DaemonSettings& settings, const CaptureEndpoints& endpoints)
    : impl_(std::make_unique<Impl>(settings, endpoints)) {}

Replayer::~Replayer() = default;

void Replayer::on_tick(TickHandler handler) { impl_->handler = std::move(handler); }
void Replayer::feed(const inspect::CapturedPacket& packet) { impl_->feed(packet); }
void Replayer::finish() { impl_->finish(); }
const ReplayCounters& Replayer::counters() const { return impl_->counters; }
const CommandDiff& Replayer::diff() const { return impl_->diff; }
TimePoint Replayer::first_time() const { return impl_->first; }
TimePoint Replayer::last_time() const { return impl_->last; }
const std::vector<std::string>& Replayer::other_trackers() const { return impl_->other_trackers; }

}  // namespace quadtrack::replay
