#include "quadtrack/replay/virtual_flight.hpp"

#include <algorithm>
#include <array>
#include <deque>
#include <stdexcept>
#include <vector>

#include "quadtrack/daemon/app/daemon_settings.hpp"
#include "quadtrack/daemon/flight_core.hpp"
#include "quadtrack/daemon/io/pcap_recorder.hpp"
#include "quadtrack/mocap/vrpn_cookie.hpp"
#include "quadtrack/mocap/vrpn_encoder.hpp"
#include "quadtrack/replay/replayer.hpp"
#include "quadtrack/sim/drone/fake_drone.hpp"
#include "quadtrack/sim/drone/fake_drone_settings.hpp"
#include "quadtrack/sim/mocap/vrpn_server_frame.hpp"

namespace quadtrack::replay {

namespace {

namespace vrpn = mocap::vrpn;

constexpr std::uint32_t kLocal = 0x7f000001;  // 127.0.0.1: the daemon's sockets
constexpr std::uint16_t kLocalAt = 50001, kLocalNavdata = 50002;
constexpr std::uint16_t kClientTcp = 50003, kClientUdp = 50004, kServerUdp = 50010;

Duration seconds(double s) { return from_seconds(s); }

vrpn::TimeValue time_value(TimePoint t) {
  const auto us =
      std::chrono::duration_cast<std::chrono::microseconds>(t.time_since_epoch()).count();
  return {static_cast<std::uint32_t>(us / 1000000), static_cast<std::uint32_t>(us % 1000000)};
}

class VirtualDaemon {
 public:
  VirtualDaemon(const config::Config& config, const VirtualFlightSettings& vs, DatagramTap& tap)
      : vs_(vs),
        tap_(tap),
        settings_(daemon::DaemonSettings::from_config(config)),
        drone_settings_(sim::FakeDroneEndpointSettings::from_config(config)),
        endpoints_(CaptureEndpoints::from_settings(settings_)),
        t0_(TimePoint{} + std::chrono::seconds(1000)),
        core_(daemon::make_flight_loop(settings_, t0_), settings_.session),
        drone_(drone_settings_.drone, t0_),
        to_mocap_(settings_.mocap.frame),
        from_mocap_(settings_.mocap.frame),
        drone_period_(seconds(1.0 / drone_settings_.update_rate_hz)),
        pose_period_(seconds(vs.pose_period_s)),
        end_(t0_ + seconds(vs.duration_s)) {
    sender_ = *server_.add_sender(settings_.mocap.subscriptions.front().tracker);
    type_ = *server_.add_type(vrpn::kPosQuatType);
    buffer_.resize(4096);
  }

  VirtualFlightResult run() {
    // Session::start (its first tick at once), then the deadline armed.
    busy_until_ = t0_;
    next_drone_ = t0_;
    session_tick(t0_, [this](TimePoint t, ardrone::SessionOutput& o) { core_.start(t, o); });
    core_.begin_deadlines(t0_);
    connect_vrpn(t0_ + std::chrono::milliseconds(1));
    next_pose_ = t0_ + std::chrono::milliseconds(3);
    for (;;) {
      // What the thread takes next: sockets (navdata, poses) in arrival order
      // before timers when both are ready; the drone runs on its own.
      const TimePoint navdata_at = navdata_.empty() ? TimePoint::max() : navdata_.front().arrival;
      const TimePoint socket_at = std::min(navdata_at, next_pose_);
      const TimePoint timer_at = std::min(core_.deadline(), core_.keepalive_due());
      const TimePoint ready =
          std::min(std::max(socket_at, busy_until_), std::max(timer_at, busy_until_));
      if (next_drone_ <= ready && next_drone_ <= end_) {
        run_drone(next_drone_);
        next_drone_ += drone_period_;
        continue;
      }
      if (ready > end_) break;
      if (std::max(socket_at, busy_until_) <= std::max(timer_at, busy_until_)) {
        if (navdata_at <= next_pose_) {
          on_navdata(std::max(navdata_at, busy_until_));
        } else {
          on_pose(next_pose_);
        }
      } else if (core_.deadline() < core_.keepalive_due()) {
        on_deadline(std::max(core_.deadline(), busy_until_));
      } else {
        on_session_timer(std::max(core_.keepalive_due(), busy_until_));
      }
    }
    result_.landed_after_flight =
        flew_ && core_.output().supervisor.state == daemon::SupervisorState::kLanded;
    return result_;
  }

 private:
  struct PendingNavdata {
    TimePoint arrival;
    std::vector<std::uint8_t> bytes;
  };

  void record(TapTransport transport, TapDirection direction, TapEndpoint from, TapEndpoint to,
              TimePoint t, std::span<const std::uint8_t> bytes) {
    TapRecord r;
    r.transport = transport;
    r.direction = direction;
    r.source = from;
    r.destination = to;
    r.time = t;
    r.payload = bytes;
    tap_.on_datagram(r);
    ++result_.records;
  }

  TapEndpoint drone_at() const { return {endpoints_.drone_address, endpoints_.drone_at_port}; }
  TapEndpoint drone_navdata() const {
    return {endpoints_.drone_address, endpoints_.drone_navdata_port};
  }
  TapEndpoint server_tcp() const { return {endpoints_.mocap_address, endpoints_.mocap_port}; }

  // A TCP-connected VRPN link: cookies, the server's descriptions, the
  // client's UDP port; then each pose is one UDP datagram.
  void connect_vrpn(TimePoint t) {
    const vrpn::Cookie cookie = vrpn::make_cookie();
    const TapEndpoint client{kLocal, kClientTcp};
    record(TapTransport::kTcp, TapDirection::kOut, client, server_tcp(), t, cookie);
    std::vector<std::uint8_t> bytes(cookie.begin(), cookie.end());
    vrpn::MessageWriter w(buffer_);
    server_.write_descriptions(w, time_value(t));
    bytes.insert(bytes.end(), w.data().begin(), w.data().end());
    record(TapTransport::kTcp, TapDirection::kIn, server_tcp(), client, t, bytes);
    vrpn::MessageWriter u(buffer_);
    vrpn::LinkEncoder client_encoder;
    client_encoder.write_udp_description(u, time_value(t), kClientUdp, "127.0.0.1");
    record(TapTransport::kTcp, TapDirection::kOut, client, server_tcp(), t, u.data());
  }

  void run_drone(TimePoint t) {
    const auto navdata = drone_.update(t);
    if (navdata.empty()) return;
    navdata_.push_back({t + seconds(vs_.navdata_delay_s), {navdata.begin(), navdata.end()}});
  }

  // quadtrackd's InputOrder: before a datagram is handled, the deadline ticks due before its time.
  void deadlines_before(TimePoint t) {
    while (core_.deadline_before(t)) on_deadline(std::max(t, busy_until_));
  }

  void on_navdata(TimePoint t) {
    deadlines_before(t);
    const PendingNavdata n = std::move(navdata_.front());
    navdata_.pop_front();
    record(TapTransport::kUdp, TapDirection::kIn, drone_navdata(), {kLocal, kLocalNavdata}, t,
           n.bytes);
    begin_work(t);
    core_.on_navdata(n.bytes, t);
    end_work(t);
    ++result_.navdata;
    busy_until_ = t;
  }

  void on_pose(TimePoint r) {
    deadlines_before(r);
    const TimePoint handled = std::max(r, busy_until_);
    next_pose_ += pose_period_;
    ++pose_index_;
    if (vs_.pose_gap_every > 0 && pose_index_ % vs_.pose_gap_every == 0)
      next_pose_ += vs_.pose_gap * pose_period_;  // lost on the way
    const auto& truth = drone_.vehicle().truth();
    const auto& x = truth.state;
    const mocap::WorldPose world = sim::vehicle_pose(
        x.head<3>(), x(model::kPsi), truth.navdata.tilt_forward_rad, truth.navdata.tilt_left_rad);
    const vrpn::PosQuat report =
        to_mocap_.convert(world, settings_.mocap.subscriptions.front().sensor);
    vrpn::MessageWriter w(buffer_);
    server_.write_pos_quat(w, vrpn::Channel::kUdp, time_value(r), sender_, type_, report);
    record(TapTransport::kUdp, TapDirection::kIn, {endpoints_.mocap_address, kServerUdp},
           {kLocal, kClientUdp}, r, w.data());
    // The client converts it back (mocap/frames.hpp) and the daemon ticks on it.
    mocap::WorldPose back;
    from_mocap_.to_world(report, back);
    mocap::TrackedPose pose;
    pose.position = {back.position.x(), back.position.y(), back.position.z()};
    pose.orientation = {back.orientation.x(), back.orientation.y(), back.orientation.z(),
                        back.orientation.w()};
    pose.yaw = back.yaw;
    pose.receive_time = r;
    ++pose_ticks_;
    const bool slow = vs_.slow_handler_every > 0 && pose_ticks_ % vs_.slow_handler_every == 0;
    flight_tick(daemon::TickCause::kPose, r, &pose,
                handled + seconds(slow ? vs_.slow_handler_s : vs_.handler_s));
  }

  void on_deadline(TimePoint handled) {
    flight_tick(daemon::TickCause::kDeadline, core_.deadline(), nullptr,
                handled + seconds(vs_.handler_s));
  }

  void on_session_timer(TimePoint t) {
    session_tick(t, [this](TimePoint at, ardrone::SessionOutput& o) { core_.keepalive(at, o); });
    busy_until_ = t;
  }

  // The flight core's tick, its command handed to the session at `send`.
  void flight_tick(daemon::TickCause cause, TimePoint now, const mocap::TrackedPose* pose,
                   TimePoint send) {
    daemon::FlightTickInput in;
    in.cause = cause;
    in.pose = pose;
    in.started = std::max(now, busy_until_);
    begin_work(now);
    const daemon::FlightLoopOutput& out = core_.tick(in);
    ++result_.ticks;
    ++(pose != nullptr ? result_.pose_ticks : result_.deadline_ticks);
    if (out.control.mode == control::ControlMode::kMission) ++result_.mission_ticks;
    if (out.airborne) flew_ = true;
    const bool at_once = core_.hand_over(out.now);  // as the daemon: at the tick's time
    end_work(now);
    if (at_once) {
      session_tick(send,
                   [this](TimePoint t, ardrone::SessionOutput& o) { core_.send_now(t, o); });
      ++result_.sends;
    }
    busy_until_ = send;
  }

  void begin_work(TimePoint t) {
    if (vs_.observer != nullptr) vs_.observer->begin(t);
  }
  void end_work(TimePoint t) {
    if (vs_.observer != nullptr) vs_.observer->end(t);
  }

  // A session tick (`run`: the flight core's), and its datagrams sent.
  template <class Run>
  void session_tick(TimePoint t, Run&& run) {
    for (; next_drone_ <= t; next_drone_ += drone_period_) run_drone(next_drone_);
    begin_work(t);
    run(t, out_session_);
    end_work(t);
    ++result_.session_ticks;
    static constexpr std::uint8_t kTrigger[4] = {1, 0, 0, 0};
    if (out_session_.send_trigger) {
      record(TapTransport::kUdp, TapDirection::kOut, {kLocal, kLocalNavdata}, drone_navdata(), t,
             kTrigger);
      drone_.on_navdata_trigger(t);
    }
    for (const ardrone::AtBatch& datagram : out_session_.datagrams()) {
      record(TapTransport::kUdp, TapDirection::kOut, {kLocal, kLocalAt}, drone_at(), t,
             datagram.bytes());
      drone_.on_at_datagram(datagram.bytes(), t);
    }
  }

  VirtualFlightSettings vs_;
  DatagramTap& tap_;
  daemon::DaemonSettings settings_;
  sim::FakeDroneEndpointSettings drone_settings_;
  CaptureEndpoints endpoints_;
  TimePoint t0_;
  daemon::FlightCore core_;
  sim::FakeDrone drone_;
  sim::WorldToMocap to_mocap_;
  mocap::FrameConverter from_mocap_;
  vrpn::LinkEncoder server_;
  std::int32_t sender_ = 0, type_ = 0;
  std::vector<std::uint8_t> buffer_;
  Duration drone_period_, pose_period_;
  TimePoint end_;

  TimePoint busy_until_{};
  TimePoint next_drone_{}, next_pose_{};
  std::deque<PendingNavdata> navdata_;
  std::uint64_t pose_index_ = 0, pose_ticks_ = 0;

  ardrone::SessionOutput out_session_;
  bool flew_ = false;
  VirtualFlightResult result_;
};

// The recorder's ring is bounded: wait for its writer every so often.
class DrainingTap final : public DatagramTap {
 public:
  explicit DrainingTap(daemon::PcapRecorder& recorder) : recorder_(recorder) {}
  void on_datagram(const TapRecord& record) noexcept override {
    recorder_.on_datagram(record);
    if (++records_ % 256 == 0) recorder_.drain(std::chrono::seconds(30));
  }

 private:
  daemon::PcapRecorder& recorder_;
  std::uint64_t records_ = 0;
};

}  // namespace

VirtualFlightResult record_virtual_flight(const config::Config& config,
                                          const VirtualFlightSettings& settings,
                                          const std::string& pcap_path) {
  daemon::PcapRecorder recorder(pcap_path);
  DrainingTap tap(recorder);
  const VirtualFlightResult result = run_virtual_flight(config, settings, tap);
  recorder.drain(std::chrono::seconds(30));
  if (recorder.dropped() != 0)
    throw std::runtime_error("the pcap recorder dropped " + std::to_string(recorder.dropped()) +
                             " records");
  return result;
}

VirtualFlightResult run_virtual_flight(const config::Config& config,
                                       const VirtualFlightSettings& settings, DatagramTap& tap) {
  return VirtualDaemon(config, settings, tap).run();
}

}  // namespace quadtrack::replay
