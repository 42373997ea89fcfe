// The fake drone on the network: AT commands on one UDP socket, navdata
// triggers on another, navdata sent back to whoever triggered last, and the
// FakeDrone advanced by a timer on the caller's io_context. Other endpoints
// (the VRPN server) can share the io_context and read the vehicle's truth
// through the observer, which runs on the io thread after every update.
#pragma once

#include <array>
#include <asio/io_context.hpp>
#include <asio/ip/udp.hpp>
#include <asio/steady_timer.hpp>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>

#include "quadtrack/sim/drone/fake_drone.hpp"
#include "quadtrack/sim/faults/faulty_channel.hpp"

namespace quadtrack::sim {

// A thread-safe copy of what the fake drone is doing.
struct FakeDroneSnapshot {
  VehicleTruth truth;
  FakeDroneLimits limits;
  std::uint32_t state_word = 0;
  bool streaming = false;       // a navdata client is registered
  bool session_active = false;  // an AT client is being heard
  bool bootstrap = true;
  bool last_pcmd_progressive = false;  // the last PCMD heard asked for motion
  FakeDroneCounters counters;
  LinkFaultCounters at_faults;        // what the AT link's faults did
  LinkFaultCounters navdata_faults;   // what the navdata link's faults did
  std::uint64_t spoofed_navdata = 0;  // packets sent from the spoof address
};

class FakeDroneEndpoint {
 public:
  using Observer = std::function<void(const VehicleTruth&)>;

  // Binds both sockets (throws std::system_error), e.g. port 0 for ephemeral ones.
  FakeDroneEndpoint(asio::io_context& io, const FakeDroneEndpointSettings& settings);
  ~FakeDroneEndpoint();
  FakeDroneEndpoint(const FakeDroneEndpoint&) = delete;
  FakeDroneEndpoint& operator=(const FakeDroneEndpoint&) = delete;

  void start();
  // Call on the io thread, or after io.run() returned.
  void stop();

  std::uint16_t at_port() const { return at_port_; }
  std::uint16_t navdata_port() const { return navdata_port_; }
  const std::string& address() const { return settings_.address; }

  // Called on the io thread after each update (set before start()).
  void set_observer(Observer observer) { observer_ = std::move(observer); }
  // Fault hooks (io thread; sim_faults.hpp). While muted no navdata is sent;
  // AT commands still act.
  void set_navdata_muted(bool muted) { navdata_muted_ = muted; }
  // Faults on the AT input and the navdata output (set before start()), and
  // whether each acts now.
  void set_link_faults(const LinkFaultSettings& at, const LinkFaultSettings& navdata,
                       std::uint64_t seed);
  void set_link_faults_active(bool at, bool navdata);
  void reboot(double down_s, bool airborne);
  void set_wind(double x_m_s, double y_m_s);
  void sag_battery(double pct);
  // From now on each navdata packet is followed by a forged one from `address`
  // (the same port number); nullopt stops it. Throws std::system_error if the
  // address cannot be bound.
  void set_spoof(const std::optional<std::string>& address);
  FakeDroneSnapshot snapshot() const;

 private:
  void receive_at();
  void receive_navdata();
  void schedule();
  void tick();
  void send_navdata(std::span<const std::uint8_t> packet);

  asio::io_context& io_;
  FakeDroneEndpointSettings settings_;
  FakeDrone drone_;
  asio::ip::udp::socket at_socket_;
  asio::ip::udp::socket navdata_socket_;
  asio::steady_timer timer_;
  asio::ip::udp::endpoint at_sender_;
  asio::ip::udp::endpoint navdata_sender_;
  asio::ip::udp::endpoint client_;              // where navdata goes
  std::array<std::uint8_t, 4096> at_buffer_{};  // > 1024: too-large datagrams are seen as such
  std::array<std::uint8_t, 256> trigger_buffer_{};
  Clock::time_point next_tick_{};
  std::uint16_t at_port_ = 0;
  std::uint16_t navdata_port_ = 0;
  bool running_ = false;
  bool navdata_muted_ = false;
  Observer observer_;
  std::optional<FaultyChannel> at_faults_;
  std::optional<FaultyChannel> navdata_faults_;
  asio::ip::udp::socket spoof_socket_;
  std::uint64_t spoofed_ = 0;

  mutable std::mutex mutex_;  // guards drone_ against snapshot() from other threads
};

}  // namespace quadtrack::sim
