#include "quadtrack/ardrone/session/session.hpp"

#include <spdlog/spdlog.h>

namespace quadtrack::ardrone {

Session::Session(asio::io_context& io, const SessionSettings& settings)
    : core_(settings), sockets_(io, settings), timer_(io) {}

Session::~Session() { stop(); }

void Session::start() {
  sockets_.open([this](std::span<const std::uint8_t> bytes, TimePoint now) {
    core_.on_navdata(bytes, now);
    publish(last_compute_time_s_);
    change_log_.update(core_.status());
  });
  running_ = true;
  const TimePoint now = Clock::now();
  core_.start(now);
  next_tick_ = now;
  spdlog::info("ardrone: connecting to {}:{} (AT) / {} (navdata) from local ports {} / {}",
               core_.settings().host, core_.settings().at_port, core_.settings().navdata_port,
               sockets_.local_at_port(), sockets_.local_navdata_port());
  publish(0.0);
  tick();
}

void Session::stop() {
  if (!running_) return;
  running_ = false;
  timer_.cancel();
  core_.stop(Clock::now(), output_);
  sockets_.send(output_, core_);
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
  next_tick_ = Clock::now();  // tick() schedules the next keep-alive a period from now
  return tick();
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

TimePoint Session::tick() {
  const TimePoint start = Clock::now();
  take_requests(start);
  const CommandSlot slot = command_.load();
  SessionCommand command;
  for (int i = 0; i < 4; ++i) command.u(i) = slot.u[static_cast<std::size_t>(i)];
  command.hover = slot.hover;

  core_.update(start, command, slot.time, output_);
  const TimePoint sent = sockets_.send(output_, core_);

  last_compute_time_s_ = std::chrono::duration<double>(Clock::now() - start).count();
  publish(last_compute_time_s_);
  change_log_.update(core_.status());
  schedule();
  return sent;
}

void Session::publish(double compute_time_s) {
  SessionStatus status = core_.status();
  status.counters.navdata_foreign = sockets_.foreign();
  status.compute_time_s = compute_time_s;
  status_.store(status);
}

}  // namespace quadtrack::ardrone
