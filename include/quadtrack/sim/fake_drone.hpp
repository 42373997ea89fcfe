// The fake AR.Drone's protocol side, without sockets: parses AT datagrams,
// applies the drone's rules (sequence numbers, com watchdog, client drop,
// CONFIG/ACK and multi-config ids, REF level and emergency edge, PCMD hold),
// flies a FakeVehicle, and builds the navdata packets that are due. Driven by
// time points, so tests can run it on a virtual clock; FakeDroneEndpoint
// (fake_drone_endpoint.hpp) runs it over UDP.
//
// Navdata conventions (the fake drone's choice; unverified on hardware,
// docs/protocols/ardrone.md §5.5): theta < 0 nose down, phi > 0 right bank, psi > 0
// clockwise, vx > 0 forward, vy > 0 right, vz > 0 climbing.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <span>

#include "quadtrack/ardrone/at_parser.hpp"
#include "quadtrack/ardrone/navdata_encoder.hpp"
#include "quadtrack/common/clock.hpp"
#include "quadtrack/sim/fake_drone_settings.hpp"
#include "quadtrack/sim/fake_drone_vehicle.hpp"

namespace quadtrack::sim {

struct FakeDroneCounters {
  ardrone::AtCounters at;               // datagrams, parsed commands, rejected by reason
  std::uint64_t sequence_rejected = 0;  // not above the last number (and not 1)
  std::uint64_t configs_applied = 0;
  std::uint64_t configs_ignored = 0;    // multi-config session active, ids missing or wrong
  std::uint64_t config_bad_values = 0;  // acknowledged, but the value did not parse
  std::uint64_t ftrims = 0;             // flat trims on the ground
  std::uint64_t ftrim_in_flight = 0;    // ignored, as the guide says it must never be sent
  std::uint64_t emergency_toggles = 0;
  std::uint64_t triggers = 0;
  std::uint64_t navdata_sent = 0;
  std::uint64_t clients_dropped = 0;
};

class FakeDrone {
 public:
  FakeDrone(const FakeDroneSettings& settings, TimePoint now);

  // One datagram received on the AT port (any source port).
  void on_at_datagram(std::span<const std::uint8_t> datagram, TimePoint now);
  // One datagram received on the navdata port: navdata goes to its sender from now on.
  void on_navdata_trigger(TimePoint now);
  // Advances the vehicle and the link to `now`. Returns the navdata packet due
  // now (empty if none or no client); valid until the next call.
  std::span<const std::uint8_t> update(TimePoint now);

  bool streaming() const { return streaming_; }          // a navdata client is registered
  bool session_active() const { return has_sequence_; }  // an AT client is being heard
  std::uint32_t state_word() const;
  bool bootstrap() const { return bootstrap_; }
  bool demo_mode() const { return demo_mode_; }
  std::uint32_t last_sequence() const { return last_sequence_; }
  const FakeVehicle& vehicle() const { return vehicle_; }
  const FakeDroneCounters& counters() const { return counters_; }
  std::string_view session_id() const { return {active_ids_[0].data(), 8}; }

 private:
  using Id = std::array<char, 8>;

  bool accept_sequence(std::uint32_t sequence);
  void handle(const ardrone::AtCommand& command, TimePoint now);
  bool apply_config(std::string_view key, std::string_view value);
  void drop_client();
  ardrone::NavdataDemo demo_block() const;

  FakeDroneSettings settings_;
  FakeVehicle vehicle_;
  FakeDroneCounters counters_;
  ardrone::NavdataWriter writer_;
  TimePoint last_update_;
  double time_s_ = 0.0;

  // AT link.
  bool has_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  TimePoint last_command_{};
  bool com_watchdog_ = true;  // set at boot: no traffic yet
  bool ids_pending_ = false;  // the previous command was CONFIG_IDS
  std::array<Id, 3> pending_ids_{};
  std::array<Id, 3> active_ids_{};  // session, profile, application

  // Commands as last accepted.
  bool ref_takeoff_ = false;
  bool ref_emergency_ = false;
  bool pcmd_progressive_ = false;
  model::Control pcmd_u_ = model::Control::Zero();
  TimePoint pcmd_time_{};

  // Configuration state.
  bool ack_ = false;
  bool bootstrap_ = true;
  bool demo_mode_ = true;
  bool mode_pending_ = false;  // navdata_demo received: leave bootstrap at CTRL 5
  bool pending_demo_mode_ = true;

  // Navdata stream.
  bool streaming_ = false;
  TimePoint stream_start_{};
  TimePoint next_navdata_{};
  std::uint32_t navdata_sequence_ = 0;
};

}  // namespace quadtrack::sim
