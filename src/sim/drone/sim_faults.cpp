#include "quadtrack/sim/sim_faults.hpp"

#include "quadtrack/config/config.hpp"

namespace quadtrack::sim {

SimFaultSettings SimFaultSettings::from_config(const config::Config& c, const std::string& prefix) {
  SimFaultSettings s;
  s.mocap_blackout = FaultWindow::from_config(c, prefix + ".mocap_blackout");
  s.navdata_blackout = FaultWindow::from_config(c, prefix + ".navdata_blackout");
  return s;
}

}  // namespace quadtrack::sim
