#include "quadtrack/sim/drone/fake_drone_endpoint.hpp"

#include <spdlog/spdlog.h>

#include <asio/ip/address_v4.hpp>

namespace quadtrack::sim {

using asio::ip::udp;

FakeDroneEndpoint::FakeDroneEndpoint(asio::io_context& io,
                                     const FakeDroneEndpointSettings& settings)
    : io_(io),
      settings_(settings),
      drone_(settings.drone, Clock::now()),
      at_socket_(io),
      navdata_socket_(io),
      timer_(io),
      spoof_socket_(io) {
  const auto address = asio::ip::make_address_v4(settings_.address);
  at_socket_.open(udp::v4());
  at_socket_.bind(udp::endpoint(address, static_cast<std::uint16_t>(settings_.at_port)));
  navdata_socket_.open(udp::v4());
  navdata_socket_.bind(udp::endpoint(address, static_cast<std::uint16_t>(settings_.navdata_port)));
  navdata_socket_.non_blocking(true);
  at_port_ = at_socket_.local_endpoint().port();
  navdata_port_ = navdata_socket_.local_endpoint().port();
}

FakeDroneEndpoint::~FakeDroneEndpoint() { stop(); }

void FakeDroneEndpoint::start() {
  running_ = true;
  next_tick_ = Clock::now();
  receive_at();
  receive_navdata();
  tick();
}

void FakeDroneEndpoint::stop() {
  if (!running_) return;
  running_ = false;
  timer_.cancel();
  if (at_faults_) at_faults_->stop();
  if (navdata_faults_) navdata_faults_->stop();
  asio::error_code ignored;
  at_socket_.close(ignored);
  navdata_socket_.close(ignored);
  spoof_socket_.close(ignored);
}

void FakeDroneEndpoint::set_link_faults(const LinkFaultSettings& at,
                                        const LinkFaultSettings& navdata, std::uint64_t seed) {
  if (at.any()) {
    at_faults_.emplace(io_, at, derive_seed(seed, 1),
                       [this](std::span<const std::uint8_t> bytes, std::uint32_t) {
                         const std::lock_guard lock(mutex_);
                         drone_.on_at_datagram(bytes, Clock::now());
                       });
  }
  if (navdata.any()) {
    navdata_faults_.emplace(io_, navdata, derive_seed(seed, 2),
                            [this](std::span<const std::uint8_t> bytes, std::uint32_t) {
                              asio::error_code error;  // a full buffer drops it, as UDP may
                              navdata_socket_.send_to(asio::buffer(bytes.data(), bytes.size()),
                                                      client_, 0, error);
                            });
  }
}

void FakeDroneEndpoint::set_link_faults_active(bool at, bool navdata) {
  if (at_faults_) at_faults_->set_active(at);
  if (navdata_faults_) navdata_faults_->set_active(navdata);
}

void FakeDroneEndpoint::reboot(double down_s, bool airborne) {
  const std::lock_guard lock(mutex_);
  drone_.reboot(Clock::now(), down_s, airborne);
}

void FakeDroneEndpoint::set_wind(double x_m_s, double y_m_s) {
  const std::lock_guard lock(mutex_);
  drone_.set_wind(x_m_s, y_m_s);
}

void FakeDroneEndpoint::sag_battery(double pct) {
  const std::lock_guard lock(mutex_);
  drone_.sag_battery(pct);
}

void FakeDroneEndpoint::set_spoof(const std::optional<std::string>& address) {
  asio::error_code ignored;
  spoof_socket_.close(ignored);
  if (!address) return;
  spoof_socket_.open(udp::v4());
  asio::error_code error;
  // The drone's own port number on the other address, as a forger would pick.
  spoof_socket_.bind(udp::endpoint(asio::ip::make_address_v4(*address), navdata_port_), error);
  if (error) spoof_socket_.bind(udp::endpoint(asio::ip::make_address_v4(*address), 0));
  spoof_socket_.non_blocking(true);
}

FakeDroneSnapshot FakeDroneEndpoint::snapshot() const {
  const std::lock_guard lock(mutex_);
  FakeDroneSnapshot s;
  s.truth = drone_.vehicle().truth();
  s.limits = drone_.vehicle().limits();
  s.state_word = drone_.state_word();
  s.streaming = drone_.streaming();
  s.session_active = drone_.session_active();
  s.bootstrap = drone_.bootstrap();
  s.last_pcmd_progressive = drone_.last_pcmd_progressive();
  s.counters = drone_.counters();
  if (at_faults_) s.at_faults = at_faults_->counters();
  if (navdata_faults_) s.navdata_faults = navdata_faults_->counters();
  s.spoofed_navdata = spoofed_;
  return s;
}

void FakeDroneEndpoint::receive_at() {
  at_socket_.async_receive_from(asio::buffer(at_buffer_), at_sender_,
                                [this](const asio::error_code& error, std::size_t n) {
                                  if (!running_ || error == asio::error::operation_aborted) return;
                                  if (!error && at_faults_) {
                                    at_faults_->send({at_buffer_.data(), n});
                                  } else if (!error) {
                                    const std::lock_guard lock(mutex_);
                                    drone_.on_at_datagram({at_buffer_.data(), n}, Clock::now());
                                  }
                                  receive_at();
                                });
}

void FakeDroneEndpoint::receive_navdata() {
  navdata_socket_.async_receive_from(
      asio::buffer(trigger_buffer_), navdata_sender_,
      [this](const asio::error_code& error, std::size_t) {
        if (!running_ || error == asio::error::operation_aborted) return;
        if (!error) {
          if (navdata_sender_ != client_)
            spdlog::info("fake drone: navdata client {}:{}", navdata_sender_.address().to_string(),
                         navdata_sender_.port());
          client_ = navdata_sender_;  // navdata goes where the trigger came from
          const std::lock_guard lock(mutex_);
          drone_.on_navdata_trigger(Clock::now());
        }
        receive_navdata();
      });
}

void FakeDroneEndpoint::schedule() {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / settings_.update_rate_hz));
  next_tick_ += period;
  const auto now = Clock::now();
  if (next_tick_ < now) next_tick_ = now;
  timer_.expires_at(next_tick_);
  timer_.async_wait([this](const asio::error_code& error) {
    if (!running_ || error) return;
    tick();
  });
}

void FakeDroneEndpoint::send_navdata(std::span<const std::uint8_t> packet) {
  if (navdata_faults_) {
    navdata_faults_->send(packet);
    return;
  }
  asio::error_code error;  // a full socket buffer drops the packet, as UDP may
  navdata_socket_.send_to(asio::buffer(packet.data(), packet.size()), client_, 0, error);
}

void FakeDroneEndpoint::tick() {
  {
    const std::lock_guard lock(mutex_);
    const std::span<const std::uint8_t> packet = drone_.update(Clock::now());
    if (!packet.empty() && !navdata_muted_) {
      send_navdata(packet);
      if (spoof_socket_.is_open()) {
        const std::span<const std::uint8_t> forged = drone_.spoof_packet();
        asio::error_code error;
        spoof_socket_.send_to(asio::buffer(forged.data(), forged.size()), client_, 0, error);
        if (!error) ++spoofed_;
      }
    }
  }
  if (observer_) observer_(drone_.vehicle().truth());
  schedule();
}

}  // namespace quadtrack::sim
