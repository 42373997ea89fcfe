#include "quadtrack/ardrone/session/session.hpp"

#include <spdlog/spdlog.h>

#include <asio/ip/address_v4.hpp>

namespace quadtrack::ardrone {

using asio::ip::udp;

Session::Session(asio::io_context& io, const SessionSettings& settings)
    : core_(settings), at_socket_(io), navdata_socket_(io), timer_(io) {
  const auto host = asio::ip::make_address_v4(settings.host);
  at_endpoint_ = udp::endpoint(host, static_cast<std::uint16_t>(settings.at_port));
  navdata_endpoint_ = udp::endpoint(host, static_cast<std::uint16_t>(settings.navdata_port));
}

Session::~Session() { stop(); }

void Session::start() {
  const auto local = asio::ip::make_address_v4(core_.settings().local_address);
  for (udp::socket* socket : {&at_socket_, &navdata_socket_}) {
    socket->open(udp::v4());
    socket->bind(udp::endpoint(local, 0));
    socket->non_blocking(true);  // a full send buffer drops the datagram, never waits
  }
  local_at_port_ = at_socket_.local_endpoint().port();
  local_navdata_port_ = navdata_socket_.local_endpoint().port();
  // Bound to any address: the one the kernel routes to the drone from (a
  // connected probe socket; no datagram is sent), for the tap's records.
  asio::ip::address_v4 source = local;
  if (source.is_unspecified()) {
    udp::socket probe(at_socket_.get_executor());
    asio::error_code error;
    probe.open(udp::v4(), error);
    if (!error) probe.connect(at_endpoint_, error);
    if (!error) source = probe.local_endpoint(error).address().to_v4();
    if (error) source = local;
  }
  local_at_ = udp::endpoint(source, local_at_port_);
  local_navdata_ = udp::endpoint(source, local_navdata_port_);
  running_ = true;
  const TimePoint now = Clock::now();
  core_.start(now);
  next_tick_ = now;
  spdlog::info("ardrone: connecting to {}:{} (AT) / {} (navdata) from local ports {} / {}",
               core_.settings().host, core_.settings().at_port, core_.settings().navdata_port,
               local_at_port_, local_navdata_port_);
  publish(0.0);
  receive();
  tick();
}

void Session::stop() {
  if (!running_) return;
  running_ = false;
  timer_.cancel();
  core_.stop(Clock::now(), output_);
  for (const AtBatch& datagram : output_.datagrams())
    send(datagram.bytes(), at_endpoint_, at_socket_);
  asio::error_code ignored;
  at_socket_.close(ignored);
  navdata_socket_.close(ignored);
  publish(last_compute_time_s_);  // the counters include the last datagram
}

void Session::set_command(const SessionCommand& command) {
  CommandSlot slot;
  for (int i = 0; i < 4; ++i) slot.u[static_cast<std::size_t>(i)] = command.u(i);
  slot.hover = command.hover;
  slot.time = Clock::now();
  command_.store(slot);
}

std::uint32_t Session::request(FlightRequest request) {
  const std::uint32_t id = request_counter_.fetch_add(1, std::memory_order_relaxed) + 1;
  const auto kind = static_cast<std::size_t>(request);
  if (request == FlightRequest::kNone || kind >= kRequestKinds) return id;
  request_ids_[kind].store(id, std::memory_order_relaxed);
  pending_requests_.fetch_or(1u << kind, std::memory_order_release);
  return id;
}

void Session::take_requests(TimePoint now) {
  const std::uint32_t pending = pending_requests_.exchange(0, std::memory_order_acquire);
  ardrone::take_requests(
      core_, pending,
      [this](std::size_t kind) { return request_ids_[kind].load(std::memory_order_relaxed); }, now);
}

TimePoint Session::send_now(const SessionCommand& command) {
  set_command(command);
  if (!running_) return TimePoint{};
  const TimePoint now = Clock::now();
  // Held back by the send-rate ceiling (a backlog of poses): the next tick
  // sends this command; otherwise nothing moves the drone now.
  if (!claim_send_now(core_, now)) return TimePoint{};
  last_at_send_ = TimePoint{};
  next_tick_ = Clock::now();  // tick() schedules the next keep-alive a period from now
  tick();
  return last_at_send_;
}

void Session::report(TapDirection direction, const udp::endpoint& local,
                     const udp::endpoint& remote, std::span<const std::uint8_t> bytes,
                     TimePoint time) {
  TapRecord record;
  record.transport = TapTransport::kUdp;
  record.direction = direction;
  const TapEndpoint l{local.address().to_v4().to_uint(), local.port()};
  const TapEndpoint r{remote.address().to_v4().to_uint(), remote.port()};
  record.source = direction == TapDirection::kOut ? l : r;
  record.destination = direction == TapDirection::kOut ? r : l;
  record.time = time;
  record.payload = bytes;
  tap_->on_datagram(record);
}

void Session::receive() {
  navdata_socket_.async_receive_from(
      asio::buffer(receive_buffer_), sender_, [this](const asio::error_code& error, std::size_t n) {
        if (!running_ || error == asio::error::operation_aborted) return;
        if (!error) {
          const TimePoint now = Clock::now();
          const std::span<const std::uint8_t> bytes(receive_buffer_.data(), n);
          if (tap_ != nullptr) report(TapDirection::kIn, local_navdata_, sender_, bytes, now);
          if (sender_ == navdata_endpoint_) {
            core_.on_navdata(bytes, now);
            publish(last_compute_time_s_);
            log_changes();
          } else {
            // Not the drone: counted in the next tick's status (never decoded).
            ++foreign_;
          }
        }
        receive();
      });
}

void Session::schedule() {
  // (send_now set next_tick_ to its own time: a period from then.)
  next_tick_ = next_keepalive(SessionTickCause::kKeepalive, next_tick_, Clock::now(),
                              core_.settings().period());
  timer_.expires_at(next_tick_);
  // send_now re-arms the timer; one that had already expired still runs its
  // old handler, which must not tick again (an extra datagram, and one a
  // replay of the capture could not place).
  timer_.async_wait([this, due = next_tick_](const asio::error_code& error) {
    if (!running_ || error || due != next_tick_) return;
    tick();
  });
}

void Session::send(std::span<const std::uint8_t> bytes, const udp::endpoint& to,
                   udp::socket& socket) {
  asio::error_code error;
  const TimePoint now = Clock::now();
  socket.send_to(asio::buffer(bytes.data(), bytes.size()), to, 0, error);
  if (error) {
    core_.on_send_error();
    return;
  }
  const bool at = &socket == &at_socket_;
  if (at) last_at_send_ = now;
  if (tap_ != nullptr) report(TapDirection::kOut, at ? local_at_ : local_navdata_, to, bytes, now);
}

void Session::tick() {
  const TimePoint start = Clock::now();
  take_requests(start);
  const CommandSlot slot = command_.load();
  SessionCommand command;
  for (int i = 0; i < 4; ++i) command.u(i) = slot.u[static_cast<std::size_t>(i)];
  command.hover = slot.hover;

  core_.update(start, command, slot.time, output_);
  static constexpr std::uint8_t kTrigger[4] = {1, 0, 0, 0};  // ARDroneLib's unicast trigger
  if (output_.send_trigger) send(kTrigger, navdata_endpoint_, navdata_socket_);
  for (const AtBatch& datagram : output_.datagrams())
    send(datagram.bytes(), at_endpoint_, at_socket_);

  last_compute_time_s_ = std::chrono::duration<double>(Clock::now() - start).count();
  publish(last_compute_time_s_);
  log_changes();
  schedule();
}

void Session::publish(double compute_time_s) {
  SessionStatus status = core_.status();
  status.counters.navdata_foreign = foreign_;
  status.compute_time_s = compute_time_s;
  status_.store(status);
}

// Transitions only (a few lines per connection), never per packet.
void Session::log_changes() {
  const SessionStatus& s = core_.status();
  if (s.link != logged_link_) {
    spdlog::info("ardrone: link {} -> {}", to_string(logged_link_), to_string(s.link));
    logged_link_ = s.link;
  }
  if (s.counters.errors != logged_errors_) {
    spdlog::warn("ardrone: {}", describe_error(s));
    logged_errors_ = s.counters.errors;
  }
}

}  // namespace quadtrack::ardrone
