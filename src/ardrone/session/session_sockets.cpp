#include "quadtrack/ardrone/session/session_sockets.hpp"

#include <spdlog/spdlog.h>

#include <asio/ip/address_v4.hpp>

namespace quadtrack::ardrone {

using asio::ip::udp;

SessionSockets::SessionSockets(asio::io_context& io, const SessionSettings& settings)
    : local_address_(settings.local_address), at_socket_(io), navdata_socket_(io) {
  const auto host = asio::ip::make_address_v4(settings.host);
  at_endpoint_ = udp::endpoint(host, static_cast<std::uint16_t>(settings.at_port));
  navdata_endpoint_ = udp::endpoint(host, static_cast<std::uint16_t>(settings.navdata_port));
}

void SessionSockets::open(NavdataHandler on_navdata) {
  const auto local = asio::ip::make_address_v4(local_address_);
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
  on_navdata_ = std::move(on_navdata);
  open_ = true;
  receive();
}

void SessionSockets::close() {
  if (!open_) return;
  open_ = false;
  asio::error_code ignored;
  at_socket_.close(ignored);
  navdata_socket_.close(ignored);
}

TimePoint SessionSockets::send(const SessionOutput& out, SessionCore& core) {
  TimePoint sent_at{};
  TimePoint ignored{};
  static constexpr std::uint8_t kTrigger[4] = {1, 0, 0, 0};  // ARDroneLib's unicast trigger
  if (out.send_trigger) send_one(kTrigger, navdata_endpoint_, navdata_socket_, core, ignored);
  for (const AtBatch& datagram : out.datagrams())
    send_one(datagram.bytes(), at_endpoint_, at_socket_, core, sent_at);
  return sent_at;
}

void SessionSockets::send_one(std::span<const std::uint8_t> bytes, const udp::endpoint& to,
                              udp::socket& socket, SessionCore& core, TimePoint& sent_at) {
  asio::error_code error;
  const TimePoint now = Clock::now();
  socket.send_to(asio::buffer(bytes.data(), bytes.size()), to, 0, error);
  if (error) {
    core.on_send_error();
    return;
  }
  sent_at = now;
  if (tap_ != nullptr)
    report(TapDirection::kOut, &socket == &at_socket_ ? local_at_ : local_navdata_, to, bytes, now);
}

void SessionSockets::report(TapDirection direction, const udp::endpoint& local,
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

void SessionSockets::receive() {
  navdata_socket_.async_receive_from(
      asio::buffer(receive_buffer_), sender_, [this](const asio::error_code& error, std::size_t n) {
        if (!open_ || error == asio::error::operation_aborted) return;
        if (!error) {
          const TimePoint now = Clock::now();
          const std::span<const std::uint8_t> bytes(receive_buffer_.data(), n);
          if (tap_ != nullptr) report(TapDirection::kIn, local_navdata_, sender_, bytes, now);
          if (sender_ == navdata_endpoint_) {
            on_navdata_(bytes, now);
          } else {
            // Not the drone: counted in the next tick's status (never decoded).
            ++foreign_;
          }
        }
        receive();
      });
}

void SessionChangeLog::update(const SessionStatus& s) {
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
