// Faults the simulator injects on a schedule (config section `sim.faults`),
// so tests can see what the daemon does when an input fails in flight. Times
// count from the first take-off (the one moment a test can predict): each
// fault starts `at_s` after it and lasts `duration_s`.
#pragma once

#include <string>

#include "quadtrack/config/config.hpp"

namespace quadtrack::sim {

struct FaultWindow {
  double at_s = -1.0;       // s after the first take-off; < 0: never
  double duration_s = 0.0;  // s

  bool active(double since_takeoff_s) const {
    return at_s >= 0.0 && since_takeoff_s >= at_s && since_takeoff_s < at_s + duration_s;
  }
  // Reads `<prefix>.at_s` and `<prefix>.duration_s`.
  static FaultWindow from_config(const config::Config& config, const std::string& prefix) {
    FaultWindow w;
    w.at_s = config.get_double(prefix + ".at_s", w.at_s, -1.0, 86400.0);
    w.duration_s = config.get_double(prefix + ".duration_s", w.duration_s, 0.0, 86400.0);
    return w;
  }
};

struct SimFaultSettings {
  FaultWindow mocap_blackout;    // the VRPN server sends no reports
  FaultWindow navdata_blackout;  // the fake drone sends no navdata (it still obeys AT commands)

  // Reads `<prefix>.mocap_blackout.{at_s,duration_s}` and `.navdata_blackout.*`.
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
    since_takeoff_s_ = took_off_ ? time_s - takeoff_s_ : -1.0;
  }
  bool mocap_blackout() const {
    return took_off_ && settings_.mocap_blackout.active(since_takeoff_s_);
  }
  bool navdata_blackout() const {
    return took_off_ && settings_.navdata_blackout.active(since_takeoff_s_);
  }

 private:
  SimFaultSettings settings_;
  bool took_off_ = false;
  double takeoff_s_ = 0.0;
  double since_takeoff_s_ = -1.0;
};

}  // namespace quadtrack::sim
