// `quadtrack-sim serve`: the simulated world on the network. Every endpoint
// runs on one io_context (one thread); each is a few lines below. With
// `sim.target.enabled` the VRPN server also publishes a moving target body
// (sim/flight/target_path.hpp) as the tracker `sim.target.tracker`.
#include <spdlog/spdlog.h>

#include <array>
#include <asio/io_context.hpp>
#include <asio/signal_set.hpp>
#include <asio/steady_timer.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "commands.hpp"
#include "quadtrack/common/process_signals.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/sim/drone/fake_drone_endpoint.hpp"
#include "quadtrack/sim/faults/sim_faults.hpp"
#include "quadtrack/sim/flight/target_path.hpp"
#include "quadtrack/sim/mocap/vrpn_server.hpp"
#include "quadtrack/sim/mocap/vrpn_server_frame.hpp"

namespace quadtrack::sim_tool {
namespace {

// One JSON object of counters, built field by field (names are identifiers).
class JsonObject {
 public:
  JsonObject& add(const char* name, std::uint64_t value) {
    return raw(name, std::to_string(value));
  }
  JsonObject& add(const char* name, const JsonObject& value) { return raw(name, value.text()); }
  std::string text() const { return "{" + body_ + "}"; }

 private:
  JsonObject& raw(const char* name, const std::string& value) {
    if (!body_.empty()) body_ += ",";
    body_ += '"';
    body_ += name;
    body_ += "\":";
    body_ += value;
    return *this;
  }
  std::string body_;
};

JsonObject to_json(const sim::LinkFaultCounters& c) {
  JsonObject o;
  o.add("datagrams", c.datagrams)
      .add("delivered", c.delivered)
      .add("lost", c.lost)
      .add("burst_lost", c.burst_lost)
      .add("bursts", c.bursts)
      .add("delayed", c.delayed)
      .add("reordered", c.reordered)
      .add("duplicated", c.duplicated)
      .add("corrupted", c.corrupted)
      .add("overflow", c.overflow);
  return o;
}

// The last line on stdout: what the simulator saw and injected, for scripts.
std::string counters_line(const sim::FakeDroneSnapshot& s, const sim::VrpnServerCounters& v) {
  const sim::FakeDroneCounters& c = s.counters;
  JsonObject drone;
  drone.add("at_datagrams", c.at.datagrams)
      .add("at_commands", c.at.commands)
      .add("at_rejected", c.at.rejected_total())
      .add("sequence_rejected", c.sequence_rejected)
      .add("navdata_sent", c.navdata_sent)
      .add("triggers", c.triggers)
      .add("clients_dropped", c.clients_dropped)
      .add("takeoff_commands", c.takeoff_commands)
      .add("pcmd_motion", c.pcmd_motion)
      .add("pcmd_hover", c.pcmd_hover)
      .add("land_commands", c.land_commands)
      .add("emergency_toggles", c.emergency_toggles)
      .add("ftrim_in_flight", c.ftrim_in_flight)
      .add("reboots", c.reboots)
      .add("ignored_while_down", c.ignored_while_down)
      .add("spoofed_navdata", s.spoofed_navdata);
  JsonObject vrpn;
  vrpn.add("links", v.links)
      .add("cycles", v.cycles)
      .add("reports_udp", v.reports_udp)
      .add("reports_tcp", v.reports_tcp)
      .add("datagrams", v.datagrams)
      .add("spoofed_datagrams", v.spoofed_datagrams);
  JsonObject all;
  all.add("drone", drone)
      .add("vrpn", vrpn)
      .add("at_faults", to_json(s.at_faults))
      .add("navdata_faults", to_json(s.navdata_faults))
      .add("mocap_faults", to_json(v.udp_faults));
  return all.text();
}

constexpr const char* kServeUsage =
    "usage: quadtrack-sim serve --config FILE [--set key=value ...] [--duration S] "
    "[--truth FILE.csv]\n";

struct ServeOptions {
  std::string config_path;
  std::vector<std::string> assignments;
  std::optional<double> duration_s;  // stop by itself after this long
  std::string truth_path;            // the vehicle's true state at every update, as CSV
};

// Returns false (after printing why) on a bad command line.
bool parse(const std::vector<std::string>& args, ServeOptions& options) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    const bool has_value = i + 1 < args.size();
    if (arg == "--config" && has_value) {
      options.config_path = args[++i];
    } else if (arg == "--set" && has_value) {
      options.assignments.push_back(args[++i]);
    } else if (arg == "--truth" && has_value) {
      options.truth_path = args[++i];
    } else if (arg == "--duration" && has_value) {
      try {
        options.duration_s = std::stod(args[++i]);
      } catch (const std::exception&) {
        options.duration_s = -1.0;
      }
      if (!(*options.duration_s > 0.0)) {
        std::cerr << "quadtrack-sim serve: --duration must be a positive number of seconds\n";
        return false;
      }
    } else {
      std::cerr << "quadtrack-sim serve: unexpected argument '" << arg << "'\n" << kServeUsage;
      return false;
    }
  }
  if (options.config_path.empty()) {
    std::cerr << "quadtrack-sim serve: --config FILE is required\n" << kServeUsage;
    return false;
  }
  return true;
}

}  // namespace

int serve_command(const std::vector<std::string>& args) {
  ServeOptions options;
  if (!parse(args, options)) return 64;  // EX_USAGE

  std::optional<config::Config> config;
  sim::FakeDroneEndpointSettings drone_settings;
  sim::VrpnServerSettings vrpn_settings;
  sim::SimFaultSettings fault_settings;
  sim::TargetPathSettings target_settings;
  std::optional<sim::TargetPath> target;
  try {
    config = config::load_layered(options.config_path, options.assignments);
    drone_settings = sim::FakeDroneEndpointSettings::from_config(*config);
    vrpn_settings = sim::VrpnServerSettings::from_config(*config, "sim.vrpn");
    fault_settings = sim::SimFaultSettings::from_config(*config, "sim.faults");
    target_settings = sim::TargetPathSettings::from_config(*config, "sim.target");
    config->reject_unknown({"sim.drone", "sim.vrpn", "sim.faults", "sim.target"});
    if (target_settings.enabled) {
      target.emplace(target_settings);
      // The target is one more tracker of the server (unless it is listed already).
      bool listed = false;
      for (const auto& t : vrpn_settings.trackers)
        listed = listed || t.name == target_settings.tracker;
      if (!listed) vrpn_settings.trackers.push_back({target_settings.tracker, 1});
    }
  } catch (const config::ConfigError& error) {
    std::cerr << "quadtrack-sim serve: config error: " << error.what() << "\n";
    return config::kConfigExitCode;
  } catch (const std::exception& error) {  // a defect in a reader: still one line and 78
    std::cerr << "quadtrack-sim serve: config error: config: "
              << config::detail::one_line(error.what()) << "\n";
    return config::kConfigExitCode;
  }

  asio::io_context io;
  std::optional<sim::FakeDroneEndpoint> drone;
  try {
    drone.emplace(io, drone_settings);
  } catch (const std::system_error& error) {
    std::cerr << "quadtrack-sim serve: cannot listen on " << drone_settings.address << " (ports "
              << drone_settings.at_port << ", " << drone_settings.navdata_port
              << "): " << error.what() << "\n";
    return 69;  // EX_UNAVAILABLE
  }
  std::optional<sim::VrpnServer> vrpn;
  try {
    vrpn.emplace(io, vrpn_settings);
  } catch (const std::system_error& error) {
    std::cerr << "quadtrack-sim serve: cannot serve VRPN on " << vrpn_settings.address << ":"
              << vrpn_settings.port << ": " << error.what() << "\n";
    return 69;  // EX_UNAVAILABLE
  }
  // The mocap server publishes the vehicle's true pose; both endpoints run on
  // this one io thread, so the newest truth needs no lock.
  sim::VehicleTruth truth;
  // Faults (sim.faults), timed from the first take-off; each start and end is logged.
  sim::FaultSchedule faults(fault_settings);
  bool mocap_dark = false, navdata_dark = false;
  drone->set_link_faults(fault_settings.at, fault_settings.navdata, fault_settings.seed);
  vrpn->set_udp_faults(fault_settings.mocap, sim::derive_seed(fault_settings.seed, 3));
  sim::WindModel wind(fault_settings.wind, sim::derive_seed(fault_settings.seed, 4));
  std::array<double, 2> air{0.0, 0.0};
  bool spoofing = false;
  std::FILE* truth_file = nullptr;
  if (!options.truth_path.empty()) {
    truth_file = std::fopen(options.truth_path.c_str(), "w");
    if (truth_file == nullptr) {
      std::cerr << "quadtrack-sim serve: cannot write " << options.truth_path << "\n";
      return 73;  // EX_CANTCREAT
    }
    std::fprintf(truth_file,
                 "t_s,since_takeoff_s,mode,x,y,z,psi,vx,vy,battery_pct,wind_x,wind_y\n");
  }
  bool took_off = false;
  double takeoff_s = 0.0;  // vehicle time of the first take-off: target time 0
  drone->set_observer([&](const sim::VehicleTruth& newest) {
    const double dt = newest.time_s - truth.time_s;
    truth = newest;
    if (!took_off && newest.mode != sim::VehicleMode::kLanded) {
      took_off = true;
      takeoff_s = newest.time_s;
    }
    faults.update(newest.time_s, newest.mode != sim::VehicleMode::kLanded);
    drone->set_link_faults_active(faults.link_active(fault_settings.at),
                                  faults.link_active(fault_settings.navdata));
    vrpn->set_udp_faults_active(faults.link_active(fault_settings.mocap));
    if (faults.reboot_now()) {
      spdlog::info("fault: the drone reboots ({} s down, {})", fault_settings.reboot.down_s,
                   fault_settings.reboot.airborne ? "keeps hovering" : "set down landed");
      drone->reboot(fault_settings.reboot.down_s, fault_settings.reboot.airborne);
    }
    if (faults.battery_sag_now()) {
      spdlog::info("fault: battery sags by {} %", fault_settings.battery_sag.drop_pct);
      drone->sag_battery(fault_settings.battery_sag.drop_pct);
    }
    if (faults.spoof() != spoofing) {
      spoofing = faults.spoof();
      const auto from =
          spoofing ? std::optional<std::string>(fault_settings.spoof.address) : std::nullopt;
      const auto& o = fault_settings.spoof.offset_m;
      try {
        drone->set_spoof(from);
        vrpn->set_spoof(from, Eigen::Vector3d(o[0], o[1], o[2]),
                        static_cast<std::uint32_t>(fault_settings.spoof.seqno_ahead),
                        fault_settings.spoof.same_port, fault_settings.spoof.ramp_s);
        spdlog::info("fault: spoofed navdata and mocap from {} {}", fault_settings.spoof.address,
                     spoofing ? "start" : "end");
      } catch (const std::system_error& error) {
        spdlog::error("fault: cannot send from {}: {}", fault_settings.spoof.address, error.what());
      }
    }
    if (fault_settings.wind.any() && dt > 0) {
      air = wind.update(dt);
      drone->set_wind(air[0], air[1]);
    }
    if (truth_file != nullptr) {
      const model::State& x = newest.state;
      std::fprintf(truth_file, "%.4f,%.4f,%s,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.2f,%.3f,%.3f\n",
                   newest.time_s, faults.since_takeoff_s(), sim::to_string(newest.mode),
                   x(model::kX), x(model::kY), x(model::kZ), x(model::kPsi), x(model::kVx),
                   x(model::kVy), newest.battery_pct, air[0], air[1]);
    }
    if (faults.mocap_blackout() != mocap_dark) {
      mocap_dark = faults.mocap_blackout();
      spdlog::info("fault: mocap blackout {}", mocap_dark ? "starts" : "ends");
    }
    if (faults.navdata_blackout() != navdata_dark) {
      navdata_dark = faults.navdata_blackout();
      drone->set_navdata_muted(navdata_dark);
      spdlog::info("fault: navdata blackout {}", navdata_dark ? "starts" : "ends");
    }
  });
  // A setup mistake (sim.vrpn.frame_error) on the drone's pose; navdata stays true.
  sim::FrameErrorModel frame_error(vrpn_settings.frame_error);
  bool swap_logged = false;
  vrpn->set_pose_source([&](std::int32_t) -> std::optional<mocap::WorldPose> {
    if (mocap_dark) return std::nullopt;
    const auto pose = frame_error.apply(
        sim::vehicle_pose(truth.state.head<3>(), truth.state(model::kPsi),
                          truth.navdata.tilt_forward_rad, truth.navdata.tilt_left_rad),
        faults.took_off() ? faults.since_takeoff_s() : -1.0);
    if (frame_error.swapped() && !swap_logged) {
      swap_logged = true;
      spdlog::info("fault: the tracker follows another object from now (swap_body)");
    }
    return pose;
  });
  if (target) {
    vrpn->set_pose_source(target_settings.tracker,
                          [&](std::int32_t) -> std::optional<mocap::WorldPose> {
                            target->advance(took_off ? truth.time_s - takeoff_s : 0.0);
                            const auto seen = target->observe();
                            if (mocap_dark || !seen) return std::nullopt;
                            return sim::level_pose(seen->head<3>(), (*seen)(3));
                          });
  }
  drone->start();
  vrpn->start();

  // The daemon's table (common/process_signals.hpp): a stop signal ends the
  // serve as its --duration would (counters printed, exit 0); the others are
  // logged and ignored, so a test's stray signal cannot end the world under a
  // flight. Before the ports line: whoever reads it may signal at once.
  prepare_process_signals();
  asio::signal_set signals(io);
  for (const int number : handled_signal_numbers()) signals.add(number);
  std::function<void(const asio::error_code&, int)> on_signal;
  on_signal = [&](const asio::error_code& error, int number) {
    if (error) return;
    const ProcessSignal sig = describe_signal(number);
    if (sig.action == SignalAction::kStop) {
      spdlog::info("{}: stopping", sig.name);
      io.stop();
      return;
    }
    spdlog::warn("{}: ignored", sig.name);
    signals.async_wait(on_signal);
  };
  signals.async_wait(on_signal);

  // One line that scripts and tests parse for the (possibly ephemeral) ports.
  std::printf("quadtrack-sim serve: drone %s at_port=%u navdata_port=%u vrpn_port=%u\n",
              drone->address().c_str(), static_cast<unsigned>(drone->at_port()),
              static_cast<unsigned>(drone->navdata_port()), static_cast<unsigned>(vrpn->port()));
  std::fflush(stdout);

  asio::steady_timer deadline(io);
  if (options.duration_s) {
    deadline.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(*options.duration_s)));
    deadline.async_wait([&](const asio::error_code& error) {
      if (!error) io.stop();
    });
  }
  io.run();
  vrpn->stop();
  drone->stop();
  if (truth_file != nullptr) std::fclose(truth_file);

  const sim::FakeDroneSnapshot s = drone->snapshot();
  spdlog::info(
      "fake drone: {} AT datagrams, {} commands, {} rejected, {} out of sequence, {} navdata "
      "sent, {} clients dropped; vehicle {} at z = {:.2f} m",
      s.counters.at.datagrams, s.counters.at.commands, s.counters.at.rejected_total(),
      s.counters.sequence_rejected, s.counters.navdata_sent, s.counters.clients_dropped,
      sim::to_string(s.truth.mode), s.truth.state(model::kZ));
  const sim::VrpnServerCounters v = vrpn->counters();
  spdlog::info(
      "vrpn server: {} links ({} TCP-only), {} report cycles, {} reports over UDP, {} over TCP",
      v.links, v.links_tcp_only, v.cycles, v.reports_udp, v.reports_tcp);
  std::printf("quadtrack-sim serve: counters %s\n", counters_line(s, v).c_str());
  std::fflush(stdout);
  return 0;
}

}  // namespace quadtrack::sim_tool
