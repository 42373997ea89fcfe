// The AR.Drone link's two UDP sockets and nothing else: bound to ephemeral
// local ports, non-blocking (a full send buffer drops the datagram, counted,
// and the next tick resends full state), reporting every datagram to an
// optional tap. What to send and when is decided elsewhere: by the
// SessionCore in ardrone::Session, by the flight core in quadtrackd. Used on
// the one io_context thread that runs it.
#pragma once

#include <array>
#include <asio/io_context.hpp>
#include <asio/ip/udp.hpp>
#include <cstdint>
#include <functional>
#include <span>

#include "quadtrack/ardrone/navdata.hpp"
#include "quadtrack/ardrone/session/session_core.hpp"
#include "quadtrack/common/datagram_tap.hpp"

namespace quadtrack::ardrone {

class SessionSockets {
 public:
  // A datagram from the drone's navdata port, read at `now` (valid during the call).
  using NavdataHandler = std::function<void(std::span<const std::uint8_t>, TimePoint now)>;

  SessionSockets(asio::io_context& io, const SessionSettings& settings);
  SessionSockets(const SessionSockets&) = delete;
  SessionSockets& operator=(const SessionSockets&) = delete;

  // Opens and binds both sockets (throws std::system_error), then receives,
  // handing the drone's datagrams to `on_navdata` (others are counted, never decoded).
  void open(NavdataHandler on_navdata);
  // Sends what a tick built (the trigger first, then the AT datagrams); a
  // datagram the socket refuses is counted by `core` (on_send_error). Returns
  // when the last AT datagram left, TimePoint{} if none did.
  TimePoint send(const SessionOutput& out, SessionCore& core);
  void close();
  bool is_open() const { return open_; }

  // Every datagram sent and received goes to `tap` (nullptr: none), with the
  // real local address (not 0.0.0.0) and the read/send time.
  void set_tap(DatagramTap* tap) { tap_ = tap; }
  std::uint64_t foreign() const { return foreign_; }  // navdata-socket datagrams not from the drone
  std::uint16_t local_at_port() const { return local_at_port_; }
  std::uint16_t local_navdata_port() const { return local_navdata_port_; }

 private:
  void receive();
  void send_one(std::span<const std::uint8_t> bytes, const asio::ip::udp::endpoint& to,
                asio::ip::udp::socket& socket, SessionCore& core, TimePoint& sent_at);
  void report(TapDirection direction, const asio::ip::udp::endpoint& local,
              const asio::ip::udp::endpoint& remote, std::span<const std::uint8_t> bytes,
              TimePoint time);

  std::string local_address_;
  asio::ip::udp::socket at_socket_;
  asio::ip::udp::socket navdata_socket_;
  asio::ip::udp::endpoint at_endpoint_;
  asio::ip::udp::endpoint navdata_endpoint_;
  asio::ip::udp::endpoint sender_;
  asio::ip::udp::endpoint local_at_;  // the real local address, for the tap
  asio::ip::udp::endpoint local_navdata_;
  std::array<std::uint8_t, kMaxNavdataBytes + 1> receive_buffer_{};  // +1: detect oversized
  NavdataHandler on_navdata_;
  DatagramTap* tap_ = nullptr;
  bool open_ = false;
  std::uint16_t local_at_port_ = 0;
  std::uint16_t local_navdata_port_ = 0;
  std::uint64_t foreign_ = 0;
};

// Logs the link's transitions and new errors (a few lines per connection,
// never per packet): Session and quadtrackd say the same.
class SessionChangeLog {
 public:
  void update(const SessionStatus& status);

 private:
  LinkState logged_link_ = LinkState::kIdle;
  std::uint64_t logged_errors_ = 0;
};

}  // namespace quadtrack::ardrone
