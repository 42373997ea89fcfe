// Test harness: a SessionCore and a FakeDrone joined in memory on a virtual
// clock (1 ms steps; the drone updates every 5 ms, the session ticks every
// period_ms). Deterministic and faster than real time. Faults: a stalled
// session thread (navdata queues up as in a socket buffer), a cut link, a
// filter on AT datagrams, a drone reboot.
#pragma once

#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "quadtrack/ardrone/session/session_core.hpp"
#include "quadtrack/sim/drone/fake_drone.hpp"

namespace quadtrack::test {

using namespace std::chrono_literals;

// Session settings for the in-memory link: the address is never used, and
// never the real drone's.
inline ardrone::SessionSettings loopback_session_settings() {
  ardrone::SessionSettings s;
  s.host = "127.0.0.1";
  return s;
}

// The fake drone as it comes back after dropping a client: in bootstrap
// (redo navdata_demo) or with its configuration and navdata mode kept.
inline sim::FakeDroneSettings drone_after_drop(bool bootstrap) {
  sim::FakeDroneSettings s;
  s.bootstrap_after_drop = bootstrap;
  return s;
}

struct SentDatagram {
  quadtrack::TimePoint time;
  std::string text;
};

class VirtualLink {
 public:
  VirtualLink(const ardrone::SessionSettings& session_settings,
              const sim::FakeDroneSettings& drone_settings)
      : session_settings_(session_settings), drone_settings_(drone_settings) {
    drone = std::make_unique<sim::FakeDrone>(drone_settings_, now);
    session = std::make_unique<ardrone::SessionCore>(session_settings_);
    session->start(now);
    next_session_tick_ = now;
    next_drone_tick_ = now;
  }

  // A new session (the daemon restarted), the drone untouched.
  void restart_session() {
    session = std::make_unique<ardrone::SessionCore>(session_settings_);
    session->start(now);
    next_session_tick_ = now;
    queued_.clear();
  }
  // The drone power-cycled: a fresh one, landed, in bootstrap.
  void reboot_drone() { drone = std::make_unique<sim::FakeDrone>(drone_settings_, now); }

  void set_command(const model::Control& u, bool hover = false) {
    command.u = u;
    command.hover = hover;
    command_time = now;
  }
  std::uint32_t request(ardrone::FlightRequest r) { return session->request(r, now); }

  void step() {
    now += 1ms;
    if (now >= next_drone_tick_) {
      next_drone_tick_ += 5ms;
      const auto packet = drone->update(now);
      if (!packet.empty() && link_up && navdata_up) {
        queued_.emplace_back(packet.begin(), packet.end());
        if (tamper_navdata) tamper_navdata(queued_.back());
        ++navdata_delivered;
      }
    }
    if (session_stalled) return;
    while (!queued_.empty()) {
      session->on_navdata(queued_.front(), now);
      queued_.pop_front();
    }
    if (now >= next_session_tick_) {
      next_session_tick_ += session_settings_.period();
      if (refresh_command) command_time = now;
      session->update(now, command, command_time, out_);
      if (out_.send_trigger && link_up) drone->on_navdata_trigger(now);
      for (const ardrone::AtBatch& datagram : out_.datagrams()) {
        sent.push_back({now, std::string(datagram.view())});
        if (link_up && (!at_filter || at_filter(datagram.view())))
          drone->on_at_datagram(datagram.bytes(), now);
      }
    }
  }

  // What the daemon's control tick does (Session::send_now): the command,
  // then a tick of its own at once if the session may send now. Returns the
  // AT datagrams that went out (0 or 1..2). Time is not advanced.
  std::size_t send_now(const model::Control& u) {
    set_command(u);
    if (session_stalled) return 0;
    while (!queued_.empty()) {
      session->on_navdata(queued_.front(), now);
      queued_.pop_front();
    }
    if (!session->may_send_now(now)) {
      if (session->flying_under_command() && !status().degraded) session->on_send_deferred();
      return 0;
    }
    session->update(now, command, command_time, out_);
    for (const ardrone::AtBatch& datagram : out_.datagrams()) {
      sent.push_back({now, std::string(datagram.view())});
      if (link_up) drone->on_at_datagram(datagram.bytes(), now);
    }
    return out_.at_count;
  }

  void run_for(std::chrono::milliseconds duration) {
    const auto end = now + duration;
    while (now < end) step();
  }
  // Runs until `done()` or `timeout`; returns done().
  template <typename Done>
  bool run_until(Done&& done, std::chrono::milliseconds timeout) {
    const auto end = now + timeout;
    while (!done() && now < end) step();
    return done();
  }

  const ardrone::SessionStatus& status() const { return session->status(); }
  const sim::VehicleTruth& truth() const { return drone->vehicle().truth(); }
  bool ready() const { return status().link == ardrone::LinkState::kReady; }

  quadtrack::TimePoint now = quadtrack::TimePoint{} + 1000s;
  std::unique_ptr<sim::FakeDrone> drone;
  std::unique_ptr<ardrone::SessionCore> session;
  ardrone::SessionCommand command;
  quadtrack::TimePoint command_time = now;
  bool refresh_command = true;  // the caller's control loop refreshes the setpoint every tick
  bool session_stalled = false;
  bool link_up = true;
  bool navdata_up = true;
  std::function<bool(std::string_view)> at_filter;  // false: the datagram is lost
  std::function<void(std::vector<std::uint8_t>&)> tamper_navdata;  // a packet on its way
  std::vector<SentDatagram> sent;
  std::uint64_t navdata_delivered = 0;

 private:
  ardrone::SessionSettings session_settings_;
  sim::FakeDroneSettings drone_settings_;
  ardrone::SessionOutput out_;
  std::deque<std::vector<std::uint8_t>> queued_;
  quadtrack::TimePoint next_session_tick_;
  quadtrack::TimePoint next_drone_tick_;
};

}  // namespace quadtrack::test
