// The fault schedule (what acts when, counted from the first take-off), the
// wind model, and sim.faults read from config: config/default.yaml documents
// every key with its built-in default, and bad values name the key.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "quadtrack/config/config.hpp"
#include "quadtrack/sim/faults/sim_faults.hpp"

namespace {

using quadtrack::config::Config;
using quadtrack::config::ConfigError;
using quadtrack::sim::FaultSchedule;
using quadtrack::sim::LinkFaultSettings;
using quadtrack::sim::SimFaultSettings;
using quadtrack::sim::WindFault;
using quadtrack::sim::WindModel;

}  // namespace

TEST_CASE("fault schedule - link faults from start-up or in a window after the first take-off") {
  SimFaultSettings s;
  LinkFaultSettings always, window, open_ended;
  window.at_s = 2.0;
  window.duration_s = 1.0;
  open_ended.at_s = 1.0;
  FaultSchedule f(s);
  f.update(0.0, false);
  CHECK(f.link_active(always));
  CHECK_FALSE(f.link_active(window));
  CHECK_FALSE(f.link_active(open_ended));
  f.update(10.0, true);  // take-off at 10 s
  CHECK(f.took_off());
  CHECK(f.since_takeoff_s() == 0.0);
  CHECK_FALSE(f.link_active(window));
  f.update(11.5, true);
  CHECK(f.link_active(open_ended));
  CHECK_FALSE(f.link_active(window));
  f.update(12.0, true);
  CHECK(f.link_active(window));
  f.update(13.0, false);  // landed again: the clock keeps counting from the first take-off
  CHECK_FALSE(f.link_active(window));
  CHECK(f.link_active(open_ended));
  CHECK(f.link_active(always));
}

TEST_CASE(
    "fault schedule - a reboot and a battery sag fire once - on the update that crosses at_s") {
  SimFaultSettings s;
  s.reboot.at_s = 1.0;
  s.battery_sag.at_s = 0.0;
  FaultSchedule f(s);
  int reboots = 0, sags = 0;
  for (int i = 0; i <= 400; ++i) {
    f.update(5.0 + i * 0.005, i > 0);
    reboots += f.reboot_now();
    sags += f.battery_sag_now();
    if (f.reboot_now()) CHECK(f.since_takeoff_s() == Approx(1.0).margin(0.006));
  }
  CHECK(reboots == 1);
  CHECK(sags == 1);
  FaultSchedule never(SimFaultSettings{});
  for (int i = 0; i < 100; ++i) {
    never.update(i * 0.1, true);
    CHECK_FALSE(never.reboot_now());
    CHECK_FALSE(never.spoof());
    CHECK_FALSE(never.mocap_blackout());
  }
}

TEST_CASE("wind model - constant wind - and a gust with the configured spread and correlation") {
  WindFault calm;
  calm.velocity_m_s = {1.0, -0.5};
  WindModel steady(calm, 1);
  for (int i = 0; i < 100; ++i) {
    const auto w = steady.update(0.005);
    CHECK(w[0] == 1.0);
    CHECK(w[1] == -0.5);
  }

  WindFault gusty;
  gusty.velocity_m_s = {1.0, 0.0};
  gusty.gust_m_s = 0.3;
  gusty.gust_time_constant_s = 1.0;
  WindModel wind(gusty, 7);
  const double dt = 0.01;
  const int n = 200000;  // 2000 s: 2000 correlation times
  double sum = 0, sum2 = 0, lag_sum = 0;
  const int lag = 100;  // 1 s = one time constant: correlation e^-1
  std::vector<double> xs(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    xs[static_cast<std::size_t>(i)] = wind.update(dt)[0] - 1.0;
    sum += xs[static_cast<std::size_t>(i)];
    sum2 += xs[static_cast<std::size_t>(i)] * xs[static_cast<std::size_t>(i)];
  }
  for (int i = lag; i < n; ++i)
    lag_sum += xs[static_cast<std::size_t>(i)] * xs[static_cast<std::size_t>(i - lag)];
  const double mean = sum / n, variance = sum2 / n - mean * mean;
  const double correlation = lag_sum / (n - lag) / variance;
  INFO("gust mean " << mean << " std " << std::sqrt(variance) << " lag-1s correlation "
                    << correlation);
  // ~2000 independent samples: the mean within 5 sigma/sqrt(2000) ~ 0.034 m/s.
  CHECK(std::abs(mean) < 0.04);
  CHECK(std::sqrt(variance) == Approx(0.3).epsilon(0.1));
  CHECK(correlation == Approx(std::exp(-1.0)).margin(0.08));

  WindModel again(gusty, 7), other(gusty, 8);
  WindModel first(gusty, 7);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const auto a = first.update(dt), b = again.update(dt), c = other.update(dt);
    CHECK(a == b);
    differs = differs || a != c;
  }
  CHECK(differs);
}

TEST_CASE("sim.faults - default.yaml documents every key with the built-in default") {
  const Config c = Config::from_file(QUADTRACK_SOURCE_DIR "/config/default.yaml");
  const SimFaultSettings d;
  const SimFaultSettings s = SimFaultSettings::from_config(c);
  CHECK(s.seed == d.seed);
  for (const auto* link : {&s.at, &s.navdata, &s.mocap}) {
    const LinkFaultSettings l;
    CHECK(link->loss_probability == l.loss_probability);
    CHECK(link->burst_probability == l.burst_probability);
    CHECK(link->burst_length == l.burst_length);
    CHECK(link->latency_ms == l.latency_ms);
    CHECK(link->jitter_ms == l.jitter_ms);
    CHECK(link->reorder_probability == l.reorder_probability);
    CHECK(link->reorder_ms == l.reorder_ms);
    CHECK(link->duplicate_probability == l.duplicate_probability);
    CHECK(link->corrupt_probability == l.corrupt_probability);
    CHECK(link->corrupt_bytes == l.corrupt_bytes);
    CHECK(link->at_s == l.at_s);
    CHECK(link->duration_s == l.duration_s);
    CHECK_FALSE(link->any());
  }
  CHECK(s.reboot.at_s == d.reboot.at_s);
  CHECK(s.reboot.down_s == d.reboot.down_s);
  CHECK(s.reboot.airborne == d.reboot.airborne);
  CHECK(s.wind.velocity_m_s == d.wind.velocity_m_s);
  CHECK(s.wind.gust_m_s == d.wind.gust_m_s);
  CHECK(s.wind.gust_time_constant_s == d.wind.gust_time_constant_s);
  CHECK(s.battery_sag.at_s == d.battery_sag.at_s);
  CHECK(s.battery_sag.drop_pct == d.battery_sag.drop_pct);
  CHECK(s.spoof.window.at_s == d.spoof.window.at_s);
  CHECK(s.spoof.window.duration_s == d.spoof.window.duration_s);
  CHECK(s.spoof.address == d.spoof.address);
  CHECK(s.spoof.offset_m == d.spoof.offset_m);
  CHECK(s.mocap_blackout.at_s == d.mocap_blackout.at_s);
  CHECK(s.navdata_blackout.at_s == d.navdata_blackout.at_s);
  // Every key under sim.faults was read (none documented that the code ignores).
  CHECK_NOTHROW(c.reject_unknown({"sim.faults"}));
}

TEST_CASE("sim.faults - values are read - bad ones throw naming the key") {
  Config c;
  c.set("sim.faults.seed", "5");
  c.set("sim.faults.at.loss_probability", "0.3");
  c.set("sim.faults.mocap.latency_ms", "50");
  c.set("sim.faults.mocap.jitter_ms", "20");
  c.set("sim.faults.navdata.corrupt_bytes", "4");
  c.set("sim.faults.wind.velocity_m_s", "[1, 0.5]");
  c.set("sim.faults.reboot.airborne", "false");
  const SimFaultSettings s = SimFaultSettings::from_config(c);
  CHECK(s.seed == 5);
  CHECK(s.at.loss_probability == 0.3);
  CHECK(s.at.any());
  CHECK(s.mocap.latency_ms == 50);
  CHECK(s.mocap.jitter_ms == 20);
  CHECK(s.navdata.corrupt_bytes == 4);
  CHECK(s.wind.velocity_m_s == std::array<double, 2>{1.0, 0.5});
  CHECK(s.wind.any());
  CHECK_FALSE(s.reboot.airborne);

  const std::vector<std::pair<std::string, std::string>> bad = {
      {"sim.faults.seed", "-1"},
      {"sim.faults.at.loss_probability", "1.5"},
      {"sim.faults.navdata.burst_probability", "-0.1"},
      {"sim.faults.mocap.burst_length", "0"},
      {"sim.faults.at.latency_ms", "-1"},
      {"sim.faults.mocap.jitter_ms", "10"},  // above latency_ms (0)
      {"sim.faults.at.reorder_probability", "2"},
      {"sim.faults.at.reorder_ms", "20000"},
      {"sim.faults.navdata.duplicate_probability", "x"},
      {"sim.faults.navdata.corrupt_probability", "1.01"},
      {"sim.faults.navdata.corrupt_bytes", "65"},
      {"sim.faults.mocap.at_s", "-2"},
      {"sim.faults.mocap.duration_s", "-1"},
      {"sim.faults.reboot.down_s", "61"},
      {"sim.faults.reboot.airborne", "maybe"},
      {"sim.faults.wind.velocity_m_s", "[1]"},
      {"sim.faults.wind.gust_m_s", "-1"},
      {"sim.faults.wind.gust_time_constant_s", "0"},
      {"sim.faults.battery_sag.drop_pct", "101"},
      {"sim.faults.spoof.address", "localhost"},
      {"sim.faults.spoof.offset_m", "[1, 2]"},
  };
  for (const auto& [key, value] : bad) {
    Config b;
    b.set(key, value);
    INFO(key << " = " << value);
    try {
      (void)SimFaultSettings::from_config(b);
      FAIL("no ConfigError");
    } catch (const ConfigError& e) {
      CHECK(std::string(e.what()).rfind(key, 0) == 0);
    }
  }
}
