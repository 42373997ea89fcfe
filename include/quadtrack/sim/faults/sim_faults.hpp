// Faults the simulator injects (config section `sim.faults`), so tests can see
// what the daemon does when an input fails in flight: faults on each link
// (link_faults.hpp), blackouts, a drone reboot, wind, a battery sag and
// packets spoofed from another address. Scheduled times count from the first
// take-off (the one moment a test can predict): a fault starts `at_s` after it.
// Every random draw comes from `seed`, so a scenario is reproducible.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "quadtrack/config/schema.hpp"
#include "quadtrack/sim/faults/link_faults.hpp"
#include "quadtrack/sim/faults/sim_faults_schema.hpp"

namespace quadtrack::sim {

struct FaultWindow {
  double at_s = kFaultWindowSchema.number("at_s");  // s after the first take-off; < 0: never
  double duration_s = kFaultWindowSchema.number("duration_s");  // s

  bool active(double since_takeoff_s) const {
    return at_s >= 0.0 && since_takeoff_s >= at_s && since_takeoff_s < at_s + duration_s;
  }
  // Reads `<prefix>.at_s` and `<prefix>.duration_s`.
  static FaultWindow from_config(const config::Config& config, const std::string& prefix) {
    FaultWindow w;
    const config::SchemaReader r(config, kFaultWindowSchema, prefix);
    w.at_s = r.number("at_s");
    w.duration_s = r.number("duration_s");
    return w;
  }
};

// The drone restarts its software: for down_s it hears nothing and sends
// nothing; then it is back in bootstrap with its navdata sequence, AT sequence,
// configuration and navdata client forgotten.
struct RebootFault {
  double at_s = kSimFaultSchema.number("reboot.at_s");  // s after the first take-off; < 0: never
  double down_s = kSimFaultSchema.number("reboot.down_s");  // s the drone is silent
  // true: the flight software restarts in the air and the drone keeps hovering
  // (its take-off level held until a REF says otherwise); false: a power cycle,
  // the drone is set down where it is, landed.
  bool airborne = kSimFaultSchema.flag("reboot.airborne");
};

// A disturbance on the plant: the air moves at `velocity_m_s` (world frame)
// plus a gust, a first-order Gauss-Markov process per axis.
struct WindFault {
  std::array<double, 2> velocity_m_s =
      kSimFaultSchema.list<2>("wind.velocity_m_s");  // m/s, world x, y
  // m/s, standard deviation of the gust per axis
  double gust_m_s = kSimFaultSchema.number("wind.gust_m_s");
  // s, correlation time of the gust
  double gust_time_constant_s = kSimFaultSchema.number("wind.gust_time_constant_s");

  bool any() const { return velocity_m_s[0] != 0 || velocity_m_s[1] != 0 || gust_m_s > 0; }
};

// The battery reading drops at once (a cell sagging under load).
struct BatterySagFault {
  // s after the first take-off; < 0: never
  double at_s = kSimFaultSchema.number("battery_sag.at_s");
  // %, subtracted from the charge
  double drop_pct = kSimFaultSchema.number("battery_sag.drop_pct");
};

// Navdata and mocap reports sent to the daemon from another address while
// the window lasts: navdata claiming an empty battery and an emergency, mocap
// reports displaced by `offset_m`. A daemon that acts on them lands or jumps.
struct SpoofFault {
  FaultWindow window;
  std::string address{kSimFaultSchema.text(
      "spoof.address")};  // IPv4 the spoofed datagrams come from (a local address)
  std::array<double, 3> offset_m =
      kSimFaultSchema.list<3>("spoof.offset_m");  // m, added to the spoofed mocap position
  // added to the link's next VRPN seqno in the forged reports
  int seqno_ahead = kSimFaultSchema.integer("spoof.seqno_ahead");
  // mocap forgeries from the server's own socket (address and port)
  bool same_port = kSimFaultSchema.flag("spoof.same_port");
  // s; the mocap offset grows linearly to offset_m over this
  double ramp_s = kSimFaultSchema.number("spoof.ramp_s");
};

struct SimFaultSettings {
  std::uint64_t seed = kSimFaultSchema.integer("seed");  // every random fault draws from this
  LinkFaultSettings at;                                  // AT commands, daemon -> drone
  LinkFaultSettings navdata;                             // navdata, drone -> daemon
  LinkFaultSettings mocap;       // VRPN report datagrams (UDP), server -> daemon
  FaultWindow mocap_blackout;    // the VRPN server sends no reports
  FaultWindow navdata_blackout;  // the fake drone sends no navdata (it still obeys AT commands)
  RebootFault reboot;
  WindFault wind;
  BatterySagFault battery_sag;
  SpoofFault spoof;

  // Reads `<prefix>.seed`, `<prefix>.at.*`, `.mocap_blackout.*`, ...
  static SimFaultSettings from_config(const config::Config& config,
                                      const std::string& prefix = "sim.faults");
};

// Which faults are active, from the vehicle's state over time.
class FaultSchedule {
 public:
  explicit FaultSchedule(const SimFaultSettings& settings) : settings_(settings) {}

  // Each vehicle update: its simulated time and whether it has left the ground.
  void update(double time_s, bool airborne) {
    if (airborne && !took_off_) {
      took_off_ = true;
      takeoff_s_ = time_s;
    }
    previous_s_ = since_takeoff_s_;
    since_takeoff_s_ = took_off_ ? time_s - takeoff_s_ : -1.0;
  }
  bool took_off() const { return took_off_; }
  double since_takeoff_s() const { return since_takeoff_s_; }

  bool mocap_blackout() const {
    return took_off_ && settings_.mocap_blackout.active(since_takeoff_s_);
  }
  bool navdata_blackout() const {
    return took_off_ && settings_.navdata_blackout.active(since_takeoff_s_);
  }
  bool spoof() const { return took_off_ && settings_.spoof.window.active(since_takeoff_s_); }
  bool link_active(const LinkFaultSettings& link) const {
    if (link.at_s < 0) return true;
    if (!took_off_ || since_takeoff_s_ < link.at_s) return false;
    return link.duration_s <= 0 || since_takeoff_s_ < link.at_s + link.duration_s;
  }
  // One-shot events: true on the one update that crosses their time.
  bool reboot_now() const { return crossed(settings_.reboot.at_s); }
  bool battery_sag_now() const { return crossed(settings_.battery_sag.at_s); }

 private:
  bool crossed(double at_s) const {
    return took_off_ && at_s >= 0 && since_takeoff_s_ >= at_s && previous_s_ < at_s;
  }

  SimFaultSettings settings_;
  bool took_off_ = false;
  double takeoff_s_ = 0.0;
  double since_takeoff_s_ = -1.0;
  double previous_s_ = -1.0;
};

// The wind of a WindFault over time: mean + gust, advanced by dt.
class WindModel {
 public:
  WindModel(const WindFault& settings, std::uint64_t seed);
  // The air velocity (world x, y; m/s) after another dt seconds.
  std::array<double, 2> update(double dt);

 private:
  double normal();

  WindFault settings_;
  std::uint64_t state_;
  std::array<double, 2> gust_{0.0, 0.0};
};

}  // namespace quadtrack::sim
