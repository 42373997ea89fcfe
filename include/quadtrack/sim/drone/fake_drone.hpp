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
#include <random>
#include <span>

#include "quadtrack/ardrone/at_parser.hpp"
#include "quadtrack/ardrone/navdata_encoder.hpp"
#include "quadtrack/common/clock.hpp"
#include "quadtrack/sim/drone/fake_drone_settings.hpp"
#include "quadtrack/sim/drone/fake_drone_vehicle.hpp"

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
  // REF bit 9 edges heard: a take-off or a land asked for (the level turned on / off).
  std::uint64_t takeoff_commands = 0;
  std::uint64_t land_commands = 0;
  std::uint64_t reboots = 0;
  // PCMDs accepted, by flag: motion (progressive) or hover (flag 0). After a
  // link drop, motion must flow again (issue 24: 327 of 327 were hovers).
  std::uint64_t pcmd_motion = 0;
  std::uint64_t pcmd_hover = 0;
  std::uint64_t ignored_while_down = 0;  // AT datagrams and triggers while rebooting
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
  // The drone goes into emergency by itself (a motor cut out, a crash), as
  // the firmware does: state bit 31 until cleared by a REF bit 8 edge.
  void fail_emergency();
  // The last PCMD accepted had the progressive flag (motion), false for hover.
  bool last_pcmd_progressive() const { return pcmd_progressive_; }

  // Fault injection (sim_faults.hpp). The drone's software restarts at `now`:
  // silent for down_s, then back in bootstrap with every link state forgotten
  // (AT and navdata sequence, configuration, ids, the navdata client).
  // airborne: the vehicle keeps hovering (the take-off level held until a REF
  // is heard); else it is set down where it is, landed (a power cycle).
  void reboot(TimePoint now, double down_s, bool airborne);
  bool rebooting(TimePoint now) const { return now < down_until_; }
  // The air's velocity (world x, y; m/s), acting on the vehicle from now on.
  void set_wind(double x_m_s, double y_m_s) { vehicle_.set_wind(x_m_s, y_m_s); }
  // The battery drops by `pct` at once.
  void sag_battery(double pct) { vehicle_.sag_battery(pct); }
  // A navdata packet as a spoofer would forge it from the last one: emergency,
  // low battery (0 %), landed, numbered ahead of the real stream. Valid until
  // the next call of update() or spoof_packet().
  std::span<const std::uint8_t> spoof_packet();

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
  // The block as the drone's sensors report it (settings_.navdata_noise).
  ardrone::NavdataDemo measured(ardrone::NavdataDemo demo);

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

  std::mt19937_64 noise_rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};

  // Reboot.
  TimePoint down_until_{};
  bool hold_takeoff_ = false;  // rebooted in the air: fly on until a REF is heard
};

}  // namespace quadtrack::sim
