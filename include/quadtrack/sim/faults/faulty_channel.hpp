// LinkFaults on an asio timer: a datagram handed to send() is delivered (the
// callback called) now or when the faults say, on the io_context's thread.
// The fake drone runs its AT input and navdata output through one each, the
// VRPN server its UDP reports.
#pragma once

#include <asio/io_context.hpp>
#include <asio/steady_timer.hpp>
#include <cstdint>
#include <functional>
#include <span>

#include "quadtrack/sim/faults/link_faults.hpp"

namespace quadtrack::sim {

class FaultyChannel {
 public:
  // Called for every datagram that comes out, with the tag it went in with.
  using Deliver = std::function<void(std::span<const std::uint8_t>, std::uint32_t tag)>;

  FaultyChannel(asio::io_context& io, const LinkFaultSettings& settings, std::uint64_t seed,
                Deliver deliver);
  FaultyChannel(const FaultyChannel&) = delete;
  FaultyChannel& operator=(const FaultyChannel&) = delete;

  void send(std::span<const std::uint8_t> datagram, std::uint32_t tag = 0);
  void set_active(bool active) { faults_.set_active(active); }
  // Drops what is in flight and cancels the timer (call on the io thread).
  void stop();

  const LinkFaultCounters& counters() const { return faults_.counters(); }

 private:
  void drain();

  LinkFaults faults_;
  asio::steady_timer timer_;
  Deliver deliver_;
  bool armed_ = false;
  TimePoint armed_for_{};
  bool stopped_ = false;
};

}  // namespace quadtrack::sim
