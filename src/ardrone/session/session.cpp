#include "quadtrack/ardrone/session/session.hpp"

#include <spdlog/spdlog.h>

namespace quadtrack::ardrone {

Session::Session(asio::io_context& io, const SessionSettings& settings)
    : driver_(settings), sockets_(io, settings), timer_(io) {}

Session::~Session() { stop(); }

void Session::start() {
  sockets_.open([this](std::span<const std::uint8_t> bytes, TimePoint now) {
    driver_.core().on_navdata(bytes, now);
    publish(last_compute_time_s_);
    change_log_.update(driver_.status());
  });
  running_ = true;
  driver_.core().start(Clock::now());
  const SessionSettings& s = driver_.settings();
  spdlog::info("ardrone: connecting to {}:{} (AT) / {} (navdata) from local ports {} / {}", s.host,
               s.at_port, s.navdata_port, sockets_.local_at_port(), sockets_.local_navdata_port());
  publish(0.0);
  tick(SessionTickCause::kAtOnce);
}

void Session::stop() {
  if (!running_) return;
  running_ = false;
  timer_.cancel();
  driver_.core().stop(Clock::now(), output_);
  sockets_.send(output_, driver_.core());
  sockets_.close();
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

TimePoint Session::send_now(const SessionCommand& command) {
  set_command(command);
  if (!running_) return TimePoint{};
  // Held back by the send-rate ceiling (a backlog of poses): the next tick
  // sends this command; otherwise nothing moves the drone now.
  if (!claim_send_now(driver_.core(), Clock::now())) return TimePoint{};
  return tick(SessionTickCause::kAtOnce);  // the next keep-alive a period from now
}

void Session::schedule() {
  const TimePoint due = driver_.keepalive_due();
  timer_.expires_at(due);
  // send_now re-arms the timer; one that had already expired still runs its
  // old handler, which must not tick again (an extra datagram, and one a
  // replay of the capture could not place).
  timer_.async_wait([this, due](const asio::error_code& error) {
    if (!running_ || error || due != driver_.keepalive_due()) return;
    tick(SessionTickCause::kKeepalive);
  });
}

TimePoint Session::tick(SessionTickCause cause) {
  const TimePoint start = Clock::now();
  // The requests and the command other threads left, handed to the driver.
  const std::uint32_t pending = pending_requests_.exchange(0, std::memory_order_acquire);
  for (std::size_t kind = 0; kind < kRequestKinds; ++kind) {
    if ((pending & (1u << kind)) != 0)
      driver_.latch(static_cast<FlightRequest>(kind),
                    request_ids_[kind].load(std::memory_order_relaxed));
  }
  const CommandSlot slot = command_.load();
  SessionCommand command;
  for (int i = 0; i < 4; ++i) command.u(i) = slot.u[static_cast<std::size_t>(i)];
  command.hover = slot.hover;
  driver_.set_command(command, slot.time);

  driver_.tick(start, cause, output_);
  const TimePoint sent = sockets_.send(output_, driver_.core());

  last_compute_time_s_ = std::chrono::duration<double>(Clock::now() - start).count();
  publish(last_compute_time_s_);
  change_log_.update(driver_.status());
  schedule();
  return sent;
}

void Session::publish(double compute_time_s) {
  SessionStatus status = driver_.status();
  status.counters.navdata_foreign = sockets_.foreign();
  status.compute_time_s = compute_time_s;
  status_.store(status);
}

}  // namespace quadtrack::ardrone
