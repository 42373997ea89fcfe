// A scripted client of the fake drone on a virtual clock: numbers its AT
// commands itself, sends them as a session would and decodes the navdata.
// Shared by the fake drone's tests and its fault tests (test/sim/faults).
#pragma once

#include <catch2/catch.hpp>
#include <chrono>

#include "quadtrack/ardrone/at_encoder.hpp"
#include "quadtrack/ardrone/navdata.hpp"
#include "quadtrack/ardrone/navdata_state.hpp"
#include "quadtrack/sim/drone/fake_drone.hpp"

namespace quadtrack::test {

using namespace std::chrono_literals;
using quadtrack::TimePoint;
using quadtrack::ardrone::AtBatch;
using quadtrack::ardrone::CtrlMode;
using quadtrack::ardrone::Pcmd;
using quadtrack::sim::FakeDrone;
using quadtrack::sim::FakeDroneSettings;
using quadtrack::sim::VehicleMode;
namespace sb = quadtrack::ardrone::state_bits;
namespace ref_bits = quadtrack::ardrone::ref_bits;
namespace model = quadtrack::model;

// A scripted client: numbers its commands itself and advances the drone's clock.
struct Client {
  explicit Client(const FakeDroneSettings& settings = FakeDroneSettings{}) : drone(settings, now) {}

  template <typename Build>
  void send(Build&& build) {
    AtBatch batch;
    build(batch);
    drone.on_at_datagram(batch.bytes(), now);
  }
  void ref(std::uint32_t ctrl) {
    send([&](AtBatch& b) { b.ref(++seq, ctrl); });
  }
  void pcmd(const Pcmd& p) {
    send([&](AtBatch& b) { b.pcmd(++seq, p); });
  }
  void ctrl_ack() {
    send([&](AtBatch& b) { b.ctrl(++seq, CtrlMode::kAck); });
  }
  void config(std::string_view key, std::string_view value) {
    send([&](AtBatch& b) { b.config(++seq, key, value); });
  }
  // Advances by `duration` in 5 ms steps; packets decoded into `last`.
  void run(std::chrono::milliseconds duration) {
    const auto end = now + duration;
    while (now < end) {
      now += 5ms;
      const auto packet = drone.update(now);
      if (!packet.empty()) {
        ++packets;
        last_size = packet.size();
        REQUIRE(quadtrack::ardrone::decode_navdata(packet, last) ==
                quadtrack::ardrone::NavdataError::kOk);
      }
    }
  }
  // Commands every 30 ms for `duration` (REF level + PCMD), as a client does.
  void fly(std::chrono::milliseconds duration, std::uint32_t ref_ctrl, const Pcmd& p) {
    const auto end = now + duration;
    while (now < end) {
      send([&](AtBatch& b) {
        b.ref(++seq, ref_ctrl);
        b.pcmd(++seq, p);
      });
      run(30ms);
    }
  }
  // Navdata streaming in demo mode, as after a client's start-up.
  void connect() {
    drone.on_navdata_trigger(now);
    config("general:navdata_demo", "TRUE");
    ctrl_ack();
  }
  void take_off() {
    fly(3000ms, ref_bits::kFly, Pcmd::hover());
    REQUIRE(drone.vehicle().mode() == VehicleMode::kHovering);
  }
  const model::State& state() const { return drone.vehicle().truth().state; }

  quadtrack::TimePoint now = quadtrack::TimePoint{} + 100s;
  FakeDrone drone;
  std::uint32_t seq = 0;
  int packets = 0;
  std::size_t last_size = 0;
  quadtrack::ardrone::Navdata last;
};

inline Pcmd progressive(float roll, float pitch, float gaz, float yaw) {
  return Pcmd{quadtrack::ardrone::pcmd_flags::kProgressive, roll, pitch, gaz, yaw};
}

}  // namespace quadtrack::test
