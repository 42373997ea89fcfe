// `quadtrack-sim serve`: the simulated world on the network. Every endpoint
// runs on one io_context (one thread); each is a few lines below. With
// `sim.target.enabled` the VRPN server also publishes a moving target body
// (sim/target_path.hpp) as the tracker `sim.target.tracker`.
#include <spdlog/spdlog.h>

#include <asio/io_context.hpp>
#include <asio/signal_set.hpp>
#include <asio/steady_timer.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "commands.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/sim/fake_drone_endpoint.hpp"
#include "quadtrack/sim/sim_faults.hpp"
#include "quadtrack/sim/target_path.hpp"
#include "quadtrack/sim/vrpn_server.hpp"
#include "quadtrack/sim/vrpn_server_frame.hpp"

namespace quadtrack::sim_tool {
namespace {

constexpr const char* kServeUsage =
    "usage: quadtrack-sim serve --config FILE [--set key=value ...] [--duration S]\n";

struct ServeOptions {
  std::string config_path;
  std::vector<std::string> assignments;
  std::optional<double> duration_s;  // stop by itself after this long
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
  bool took_off = false;
  double takeoff_s = 0.0;  // vehicle time of the first take-off: target time 0
  drone->set_observer([&](const sim::VehicleTruth& newest) {
    truth = newest;
    if (!took_off && newest.mode != sim::VehicleMode::kLanded) {
      took_off = true;
      takeoff_s = newest.time_s;
    }
    faults.update(newest.time_s, newest.mode != sim::VehicleMode::kLanded);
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
  vrpn->set_pose_source([&](std::int32_t) -> std::optional<mocap::WorldPose> {
    if (mocap_dark) return std::nullopt;
    return sim::level_pose(truth.state.head<3>(), truth.state(model::kPsi));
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

  // One line that scripts and tests parse for the (possibly ephemeral) ports.
  std::printf("quadtrack-sim serve: drone %s at_port=%u navdata_port=%u vrpn_port=%u\n",
              drone->address().c_str(), static_cast<unsigned>(drone->at_port()),
              static_cast<unsigned>(drone->navdata_port()), static_cast<unsigned>(vrpn->port()));
  std::fflush(stdout);

  asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const asio::error_code& error, int) {
    if (!error) io.stop();
  });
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
  return 0;
}

}  // namespace quadtrack::sim_tool
