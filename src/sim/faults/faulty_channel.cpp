#include "quadtrack/sim/faults/faulty_channel.hpp"

namespace quadtrack::sim {

FaultyChannel::FaultyChannel(asio::io_context& io, const LinkFaultSettings& settings,
                             std::uint64_t seed, Deliver deliver)
    : faults_(settings, seed), timer_(io), deliver_(std::move(deliver)) {}

void FaultyChannel::send(std::span<const std::uint8_t> datagram, std::uint32_t tag) {
  if (stopped_) return;
  faults_.submit(datagram, Clock::now(), tag);
  drain();
}

void FaultyChannel::stop() {
  stopped_ = true;
  timer_.cancel();
}

void FaultyChannel::drain() {
  const TimePoint now = Clock::now();
  while (const auto d = faults_.pop_due(now)) deliver_(d->bytes, d->tag);
  const auto next = faults_.next_due();
  if (!next || stopped_) return;
  if (armed_ && armed_for_ <= *next) return;  // the armed timer fires first
  armed_ = true;
  armed_for_ = *next;
  timer_.expires_at(*next);
  timer_.async_wait([this](const asio::error_code& error) {
    if (error) return;  // cancelled: re-armed earlier, or stopped
    armed_ = false;
    drain();
  });
}

}  // namespace quadtrack::sim
