#include "quadtrack/sim/faults/sim_faults.hpp"

#include <asio/ip/address_v4.hpp>
#include <cmath>
#include <numbers>

#include "quadtrack/config/schema.hpp"

namespace quadtrack::sim {

SimFaultSettings SimFaultSettings::from_config(const config::Config& c, const std::string& prefix) {
  const config::SchemaReader r(c, kSimFaultSchema, prefix);
  SimFaultSettings s;
  s.seed = static_cast<std::uint64_t>(r.integer("seed"));
  s.at = LinkFaultSettings::from_config(c, prefix + ".at");
  s.navdata = LinkFaultSettings::from_config(c, prefix + ".navdata");
  s.mocap = LinkFaultSettings::from_config(c, prefix + ".mocap");
  s.mocap_blackout = FaultWindow::from_config(c, prefix + ".mocap_blackout");
  s.navdata_blackout = FaultWindow::from_config(c, prefix + ".navdata_blackout");

  s.reboot.at_s = r.number("reboot.at_s");
  s.reboot.down_s = r.number("reboot.down_s");
  s.reboot.airborne = r.flag("reboot.airborne");

  s.wind.velocity_m_s = r.list<2>("wind.velocity_m_s");
  s.wind.gust_m_s = r.number("wind.gust_m_s");
  s.wind.gust_time_constant_s = r.number("wind.gust_time_constant_s");

  s.battery_sag.at_s = r.number("battery_sag.at_s");
  s.battery_sag.drop_pct = r.number("battery_sag.drop_pct");

  s.spoof.window = FaultWindow::from_config(c, prefix + ".spoof");
  s.spoof.address = r.text("spoof.address");
  asio::error_code error;
  (void)asio::ip::make_address_v4(s.spoof.address, error);
  if (error)
    throw config::ConfigError(r.key("spoof.address"),
                              "'" + s.spoof.address + "' is not an IPv4 address");
  s.spoof.offset_m = r.list<3>("spoof.offset_m");
  s.spoof.seqno_ahead = r.integer("spoof.seqno_ahead");
  s.spoof.same_port = r.flag("spoof.same_port");
  s.spoof.ramp_s = r.number("spoof.ramp_s");
  return s;
}

WindModel::WindModel(const WindFault& settings, std::uint64_t seed)
    : settings_(settings), state_(seed) {}

double WindModel::normal() {
  // Box-Muller on the platform-independent uniform numbers.
  const double u1 = 1.0 - uniform01(state_);  // (0, 1]
  const double u2 = uniform01(state_);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

std::array<double, 2> WindModel::update(double dt) {
  if (settings_.gust_m_s > 0 && dt > 0) {
    // Exact discretisation of dg = -g/tau dt + sigma sqrt(2/tau) dW: stationary std sigma.
    const double a = std::exp(-dt / settings_.gust_time_constant_s);
    const double b = settings_.gust_m_s * std::sqrt(1.0 - a * a);
    for (double& g : gust_) g = a * g + b * normal();
  }
  return {settings_.velocity_m_s[0] + gust_[0], settings_.velocity_m_s[1] + gust_[1]};
}

}  // namespace quadtrack::sim
