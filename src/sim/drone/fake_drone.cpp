#include "quadtrack/sim/drone/fake_drone.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>

#include "quadtrack/ardrone/navdata_state.hpp"
#include "quadtrack/ardrone/pcmd_mapping.hpp"

namespace quadtrack::sim {
namespace {

namespace sb = ardrone::state_bits;
using ardrone::AtCommandType;
using ardrone::CtrlState;
using std::chrono::duration;
using std::chrono::milliseconds;

constexpr std::array<char, 8> kDefaultId = {'0', '0', '0', '0', '0', '0', '0', '0'};

bool parse_number(std::string_view text, double& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, error] = std::from_chars(text.data(), end, out);
  return error == std::errc() && ptr == end && std::isfinite(out);
}

bool parse_bool(std::string_view text, bool& out) {
  if (text == "TRUE") return out = true, true;
  if (text == "FALSE") return out = false, true;
  return false;
}

std::array<char, 8> to_id(std::string_view text) {
  std::array<char, 8> id = kDefaultId;
  std::copy_n(text.begin(), std::min<std::size_t>(8, text.size()), id.begin());
  return id;
}

// A custom:*_id value: "<8 hex>" selects (creates) an id, "-<id>" deletes it,
// "-all" deletes all (docs/protocols/ardrone.md §3.7).
bool apply_id(std::string_view value, std::array<char, 8>& id) {
  if (value == "-all") {
    id = kDefaultId;
    return true;
  }
  if (value.size() == 9 && value[0] == '-' && detail::is_config_id(value.substr(1))) {
    if (to_id(value.substr(1)) == id) id = kDefaultId;
    return true;
  }
  if (!detail::is_config_id(value)) return false;
  id = to_id(value);
  return true;
}

}  // namespace

FakeDrone::FakeDrone(const FakeDroneSettings& settings, TimePoint now)
    : settings_(settings),
      vehicle_(settings.vehicle),
      last_update_(now),
      noise_rng_(settings.navdata_noise.seed) {
  active_ids_.fill(kDefaultId);
  active_ids_[0] = to_id(settings_.initial_session_id);
}

bool FakeDrone::accept_sequence(std::uint32_t sequence) {
  // The first command of a session may have any number (node-ar-drone starts at 0).
  if (!has_sequence_ || sequence > last_sequence_ || sequence == 1) {
    has_sequence_ = true;
    last_sequence_ = sequence;
    return true;
  }
  ++counters_.sequence_rejected;
  return false;
}

void FakeDrone::on_at_datagram(std::span<const std::uint8_t> datagram, TimePoint now) {
  if (rebooting(now)) {
    ++counters_.ignored_while_down;
    return;
  }
  ++counters_.at.datagrams;
  ardrone::AtDatagramReader reader(datagram);
  ardrone::AtCommand command;
  for (ardrone::AtParseStatus s; (s = reader.next(command)) != ardrone::AtParseStatus::kEnd;) {
    counters_.at.count(s);
    if (s == ardrone::AtParseStatus::kOk && accept_sequence(command.sequence)) handle(command, now);
  }
}

void FakeDrone::handle(const ardrone::AtCommand& command, TimePoint now) {
  last_command_ = now;
  const bool ids_before = ids_pending_;
  ids_pending_ = false;
  switch (command.type) {
    case AtCommandType::kRef: {
      const std::uint32_t ctrl = command.ref_ctrl();  // only bits 8 and 9 matter
      const bool emergency = (ctrl & ardrone::ref_bits::kEmergency) != 0;
      if (emergency && !ref_emergency_) {  // toggles on the rising edge, not the level
        vehicle_.toggle_emergency();
        ++counters_.emergency_toggles;
      }
      ref_emergency_ = emergency;
      const bool takeoff = (ctrl & ardrone::ref_bits::kTakeoff) != 0;
      const bool level_before = ref_takeoff_ || hold_takeoff_;
      if (takeoff && !level_before) ++counters_.takeoff_commands;
      if (!takeoff && level_before) ++counters_.land_commands;
      ref_takeoff_ = takeoff;
      hold_takeoff_ = false;
      return;
    }
    case AtCommandType::kPcmd:
    case AtCommandType::kPcmdMag: {  // absolute mode (PCMD_MAG bit 2) is flown like PCMD
      const ardrone::Pcmd pcmd = command.pcmd();
      pcmd_progressive_ = (pcmd.flags & ardrone::pcmd_flags::kProgressive) != 0;
      ++(pcmd_progressive_ ? counters_.pcmd_motion : counters_.pcmd_hover);
      pcmd_u_ = ardrone::control_from_pcmd(pcmd);
      pcmd_time_ = now;
      return;
    }
    case AtCommandType::kFtrim:
      ++(vehicle_.airborne() ? counters_.ftrim_in_flight : counters_.ftrims);
      return;
    case AtCommandType::kConfigIds:
      pending_ids_ = {to_id(command.config_session()), to_id(command.config_profile()),
                      to_id(command.config_application())};
      ids_pending_ = true;
      return;
    case AtCommandType::kConfig: {
      const std::string_view key = command.config_key();
      const bool multi_config = active_ids_[0] != kDefaultId;
      const bool id_key = key.starts_with("custom:") && key.ends_with("_id");
      // Once a session is active, a CONFIG needs CONFIG_IDS with the current ids
      // right before it; switching ids needs CONFIG_IDS (docs/protocols/ardrone.md §3.7).
      const bool allowed = !multi_config || (ids_before && (id_key || pending_ids_ == active_ids_));
      if (!allowed) {
        ++counters_.configs_ignored;
        return;
      }
      ++counters_.configs_applied;
      ack_ = true;  // until CTRL 5,0
      if (!apply_config(key, command.config_value())) ++counters_.config_bad_values;
      return;
    }
    case AtCommandType::kComwdg:
      com_watchdog_ = false;
      return;
    case AtCommandType::kCtrl:
      if (command.ctrl_mode() == static_cast<std::int32_t>(ardrone::CtrlMode::kAck)) {
        ack_ = false;
        if (mode_pending_) {  // the navdata_demo handshake is complete
          bootstrap_ = false;
          demo_mode_ = pending_demo_mode_;
          mode_pending_ = false;
        }
      }
      return;
    case AtCommandType::kCalib:
    case AtCommandType::kOther:
      return;
  }
}

bool FakeDrone::apply_config(std::string_view key, std::string_view value) {
  if (key == "custom:session_id") return apply_id(value, active_ids_[0]);
  if (key == "custom:profile_id") return apply_id(value, active_ids_[1]);
  if (key == "custom:application_id") return apply_id(value, active_ids_[2]);
  if (key == "general:navdata_demo") {
    bool demo = true;
    if (!parse_bool(value, demo)) return false;
    mode_pending_ = true;
    pending_demo_mode_ = demo;
    return true;
  }
  FakeDroneLimits limits = vehicle_.limits();
  double number = 0.0;
  bool flag = false;
  // Values outside the firmware's ranges (docs/protocols/ardrone.md §4) are clamped.
  if (key == "control:euler_angle_max") {
    if (!parse_number(value, number)) return false;
    limits.euler_angle_max = std::clamp(number, 0.0, 0.52);
  } else if (key == "control:control_vz_max") {
    if (!parse_number(value, number)) return false;
    limits.control_vz_max = std::clamp(number * 1e-3, 0.2, 2.0);
  } else if (key == "control:control_yaw") {
    if (!parse_number(value, number)) return false;
    limits.control_yaw = std::clamp(number, 0.7, 6.11);
  } else if (key == "control:altitude_max") {
    if (!parse_number(value, number)) return false;
    limits.altitude_max = std::clamp(number * 1e-3, 0.5, 100.0);
  } else if (key == "control:outdoor") {
    if (!parse_bool(value, flag)) return false;
    limits.outdoor = flag;
  } else if (key == "control:flight_without_shell") {
    if (!parse_bool(value, flag)) return false;
    limits.flight_without_shell = flag;
  } else {
    return true;  // a key the simulation does not model: acknowledged, no effect
  }
  vehicle_.set_limits(limits);
  return true;
}

void FakeDrone::fail_emergency() {
  if (vehicle_.mode() != VehicleMode::kEmergency) vehicle_.toggle_emergency();
}

void FakeDrone::on_navdata_trigger(TimePoint now) {
  if (rebooting(now)) {
    ++counters_.ignored_while_down;
    return;
  }
  ++counters_.triggers;
  if (streaming_) return;
  streaming_ = true;
  stream_start_ = now;
  next_navdata_ = now;
  navdata_sequence_ = 0;  // a new navdata link numbers from 1
}

void FakeDrone::drop_client() {
  ++counters_.clients_dropped;
  streaming_ = false;
  has_sequence_ = false;  // the next command may have any number
  pcmd_progressive_ = false;
  ref_emergency_ = false;
  ids_pending_ = false;
  if (settings_.bootstrap_after_drop) {
    bootstrap_ = true;
    mode_pending_ = false;
  }
}

void FakeDrone::reboot(TimePoint now, double down_s, bool airborne) {
  ++counters_.reboots;
  down_until_ = now + std::chrono::duration_cast<Clock::duration>(duration<double>(down_s));
  hold_takeoff_ = airborne && (ref_takeoff_ || hold_takeoff_) && vehicle_.airborne();
  if (!airborne) vehicle_.set_down();
  streaming_ = false;
  has_sequence_ = false;
  last_sequence_ = 0;
  com_watchdog_ = true;
  ids_pending_ = false;
  active_ids_.fill(kDefaultId);
  ref_takeoff_ = false;
  ref_emergency_ = false;
  pcmd_progressive_ = false;
  ack_ = false;
  bootstrap_ = true;
  demo_mode_ = true;
  mode_pending_ = false;
  navdata_sequence_ = 0;
}

std::span<const std::uint8_t> FakeDrone::spoof_packet() {
  ardrone::NavdataDemo demo = demo_block();
  demo.ctrl_state = ardrone::make_ctrl_state(CtrlState::kLanded, 0);
  demo.battery_pct = 0;
  const std::uint32_t state =
      (state_word() | sb::kEmergency | sb::kVbatLow) & ~sb::kFlying & ~sb::kNavdataBootstrap;
  return writer_.demo_packet(state, navdata_sequence_ + 1000, demo);
}

std::uint32_t FakeDrone::state_word() const {
  std::uint32_t s = sb::kAltitudeControl | sb::kPicVersion | sb::kAtcodecThread |
                    sb::kNavdataThread | sb::kVideoThread | sb::kAcqThread;
  if (!bootstrap_) s |= sb::kCamera;
  if (vehicle_.airborne()) s |= sb::kFlying;
  if (ack_) s |= sb::kCommandAck;
  if (demo_mode_ || bootstrap_) s |= sb::kNavdataDemo;
  if (bootstrap_) s |= sb::kNavdataBootstrap;
  if (vehicle_.truth().low_battery) s |= sb::kVbatLow;
  if (com_watchdog_) s |= sb::kComWatchdog;
  if (vehicle_.mode() == VehicleMode::kEmergency) s |= sb::kEmergency;
  return s;
}

ardrone::NavdataDemo FakeDrone::demo_block() const {
  const VehicleTruth& t = vehicle_.truth();
  const bool commanded = has_sequence_;
  CtrlState major = CtrlState::kDefault;
  std::uint16_t minor = 0;
  switch (t.mode) {
    case VehicleMode::kLanded:
      major = CtrlState::kLanded;
      break;
    case VehicleMode::kTakingOff:
      major = CtrlState::kTakingOff;
      break;
    case VehicleMode::kHovering:
      major = CtrlState::kHovering;
      minor = commanded ? ardrone::hovering_minor::kOk : ardrone::hovering_minor::kLostCom;
      break;
    case VehicleMode::kFlying:
      major = CtrlState::kFlying;
      break;
    case VehicleMode::kLanding:
      major = CtrlState::kLanding;
      break;
    case VehicleMode::kEmergency:
      major = CtrlState::kDefault;
      break;
  }
  constexpr double kMdegPerRad = 180000.0 / std::numbers::pi;
  // Heading: clockwise, wrapped to (-180, 180] degrees.
  const double psi = -std::remainder(t.navdata.psi_rad, 2.0 * std::numbers::pi);
  ardrone::NavdataDemo d;
  d.ctrl_state = ardrone::make_ctrl_state(major, minor);
  d.battery_pct = static_cast<std::uint32_t>(std::lround(t.battery_pct));
  d.theta_mdeg = static_cast<float>(-t.navdata.tilt_forward_rad * kMdegPerRad);
  d.phi_mdeg = static_cast<float>(-t.navdata.tilt_left_rad * kMdegPerRad);
  d.psi_mdeg = static_cast<float>(psi * kMdegPerRad);
  d.altitude_mm = static_cast<std::int32_t>(std::lround(t.state(model::kZ) * 1000.0));
  d.vx_mm_s = static_cast<float>(t.navdata.vx_m_s * 1000.0);
  d.vy_mm_s = static_cast<float>(-t.navdata.vy_m_s * 1000.0);
  d.vz_mm_s = static_cast<float>(t.climb_rate * 1000.0);
  d.num_frames = navdata_sequence_;
  return d;
}

ardrone::NavdataDemo FakeDrone::measured(ardrone::NavdataDemo d) {
  const NavdataNoiseSettings& n = settings_.navdata_noise;
  if (!n.any()) return d;
  const auto noise = [&](double sigma) { return sigma > 0 ? sigma * normal_(noise_rng_) : 0.0; };
  d.theta_mdeg += static_cast<float>(noise(n.tilt_deg * 1000.0));
  d.phi_mdeg += static_cast<float>(noise(n.tilt_deg * 1000.0));
  if (vehicle_.airborne()) {
    d.vx_mm_s += static_cast<float>(noise(n.velocity_m_s * 1000.0));
    d.vy_mm_s += static_cast<float>(noise(n.velocity_m_s * 1000.0));
    d.altitude_mm += static_cast<std::int32_t>(std::lround(noise(n.altitude_m * 1000.0)));
  }
  return d;
}

std::span<const std::uint8_t> FakeDrone::update(TimePoint now) {
  // A stalled simulator thread must not make the vehicle jump.
  const double dt = std::clamp(duration<double>(now - last_update_).count(), 0.0, 0.5);
  last_update_ = now;
  time_s_ += dt;

  if (!has_sequence_ || now - last_command_ > milliseconds(settings_.watchdog_ms))
    com_watchdog_ = true;  // cleared only by AT*COMWDG
  if (!rebooting(now) && (has_sequence_ || streaming_)) {
    TimePoint last_activity = streaming_ ? stream_start_ : last_command_;
    if (has_sequence_) last_activity = std::max(last_activity, last_command_);
    if (now - last_activity > milliseconds(settings_.drop_after_ms)) drop_client();
  }

  VehicleInput input;
  input.takeoff = ref_takeoff_ || hold_takeoff_;
  // A PCMD is held until the next one or command_hold_ms; then the drone hovers.
  input.progressive = pcmd_progressive_ && has_sequence_ &&
                      now - pcmd_time_ <= milliseconds(settings_.command_hold_ms);
  input.u = pcmd_u_;
  vehicle_.step(input, dt);

  if (!streaming_ || now < next_navdata_) return {};
  const double rate = (bootstrap_ || demo_mode_) ? settings_.demo_rate_hz : settings_.full_rate_hz;
  const auto period = std::chrono::duration_cast<Clock::duration>(duration<double>(1.0 / rate));
  next_navdata_ += period;
  if (next_navdata_ < now) next_navdata_ = now + period;
  ++navdata_sequence_;
  ++counters_.navdata_sent;
  const std::uint32_t state = state_word();
  if (bootstrap_) return writer_.bootstrap(state, navdata_sequence_);
  if (demo_mode_) return writer_.demo_packet(state, navdata_sequence_, measured(demo_block()));
  const auto seconds = static_cast<std::uint32_t>(time_s_);
  const auto micros = static_cast<std::uint32_t>((time_s_ - seconds) * 1e6);
  return writer_.full_packet(state, navdata_sequence_, measured(demo_block()),
                             ardrone::make_navdata_time(seconds, micros));
}

}  // namespace quadtrack::sim
