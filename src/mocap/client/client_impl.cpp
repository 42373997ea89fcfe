#include "client_impl.hpp"

#include <netinet/in.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <time.h>

#include <algorithm>
#include <asio/write.hpp>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "quadtrack/mocap/vrpn_connection_request.hpp"
#include "quadtrack/mocap/vrpn_cookie.hpp"
#include "quadtrack/mocap/wall_time.hpp"

namespace quadtrack::mocap::detail {

using asio::ip::tcp;
using asio::ip::udp;
using std::chrono::milliseconds;

namespace {

constexpr std::size_t kWriteQueueBytes = 16384;  // cookie, descriptions, pings, pongs
constexpr std::size_t kDatagramBytes = 65536;    // any UDP datagram
constexpr std::int32_t kLocalNameCapacity = 64;  // our own senders and types
constexpr milliseconds kTickPeriod{100};         // ping and silence checks
constexpr int kMaxDatagramsPerWake = 64;         // then other handlers get their turn

TapEndpoint tap_endpoint(const asio::ip::address& address, std::uint16_t port) {
  TapEndpoint e;
  if (address.is_v4()) e.address = address.to_v4().to_uint();
  e.port = port;
  return e;
}

// The kernel's receive timestamp (CLOCK_REALTIME) moved onto the monotonic
// clock through its age at `read_time`; an implausible age (a wall-clock
// step) falls back to the read time.
TimePoint kernel_receive_time(const timespec& stamp, TimePoint read_time) {
  timespec now{};
  ::clock_gettime(CLOCK_REALTIME, &now);
  const std::int64_t age_ns =
      (static_cast<std::int64_t>(now.tv_sec) - stamp.tv_sec) * 1000000000LL +
      (now.tv_nsec - stamp.tv_nsec);
  if (age_ns < 0 || age_ns > 1000000000LL) return read_time;
  return read_time - std::chrono::duration_cast<Duration>(std::chrono::nanoseconds(age_ns));
}

}  // namespace

ClientImpl::ClientImpl(asio::io_context& io, ClientSettings settings)
    : io_(io),
      settings_(std::move(settings)),
      converter_(settings_.frame),
      backoff_(milliseconds(settings_.reconnect_initial_ms),
               milliseconds(settings_.reconnect_max_ms)),
      acceptor_(io),
      tcp_(io),
      udp_(io),
      request_socket_(io),
      retry_timer_(io),
      request_timer_(io),
      handshake_timer_(io),
      tick_timer_(io),
      stream_(decoder_),
      encoder_(kLocalNameCapacity),
      out_(kWriteQueueBytes),
      datagram_(kDatagramBytes) {
  if (settings_.subscriptions.empty()) throw std::invalid_argument("mocap: no tracker to read");
  if (settings_.server.host.empty() || settings_.server.port == 0) {
    throw std::invalid_argument("mocap: no server address");
  }
  // Our own names, described to the server after the cookie: the trackers we
  // ping (a ping must name a sender the server serves) and ping/pong.
  for (const auto& subscription : settings_.subscriptions) {
    if (!encoder_.add_sender(subscription.tracker)) {
      throw std::invalid_argument("mocap: bad tracker name '" + subscription.tracker + "'");
    }
    auto state = std::make_unique<SubscriptionState>();
    state->subscription = subscription;
    subscriptions_.push_back(std::move(state));
  }
  ping_type_ = *encoder_.add_type(vrpn::kPingType);
  pong_type_ = *encoder_.add_type(vrpn::kPongType);
  publish_counters();
}

void ClientImpl::start() {
  if (running_) return;
  running_ = true;
  begin_attempt();
}

void ClientImpl::stop() {
  running_ = false;
  ++generation_;
  close_sockets();
  retry_timer_.cancel();
  set_state(LinkState::kStopped);
}

bool ClientImpl::inject_udp_unreachable() {
  if (!udp_.is_open()) return false;
  asio::error_code ignored;
  udp_.close(ignored);  // the pending receive completes as aborted
  udp_port_.store(0, std::memory_order_relaxed);
  return true;
}

bool ClientImpl::latest(std::size_t index, TrackedPose& out) const {
  return index < subscriptions_.size() && subscriptions_[index]->slot.load(out);
}

ClientCounters ClientImpl::counters() const {
  ClientCounters snapshot;
  counters_slot_.load(snapshot);
  return snapshot;
}

// --- attempt lifecycle -------------------------------------------------------

bool ClientImpl::resolve_server() {
  asio::error_code error;
  server_address_ = asio::ip::make_address_v4(settings_.server.host, error);
  if (!error) return true;
  // A host name: resolve it (IPv4, as the reference does) on every attempt.
  tcp::resolver resolver(io_);
  const auto results = resolver.resolve(tcp::v4(), settings_.server.host, "", error);
  if (error || results.empty()) {
    spdlog::warn("mocap: cannot resolve '{}': {}", settings_.server.host, error.message());
    return false;
  }
  server_address_ = results.begin()->endpoint().address().to_v4();
  return true;
}

void ClientImpl::begin_attempt() {
  ++generation_;
  close_sockets();
  linked_ = false;
  udp_peer_locked_ = false;  // a new link: its first valid datagram names its sender
  foreign_at_link_ = counters_.udp_foreign;
  decoder_.reset();
  stream_.reset();
  encoder_.reset_sequence();
  out_.reset();
  if (!resolve_server()) {
    drop(DropReason::kConnectFailed, "server address not resolved");
    return;
  }
  if (settings_.server.mode == ConnectionMode::kTcpOnly) {
    connect_tcp_only();
  } else {
    open_callback_sockets();
  }
  publish_counters();
}

void ClientImpl::connect_tcp_only() {
  set_state(LinkState::kConnecting);
  const tcp::endpoint server(server_address_, settings_.server.port);
  arm_handshake_timer();
  tcp_.async_connect(server,
                     [self = shared_from_this(), gen = generation_](asio::error_code error) {
                       if (!self->current(gen)) return;
                       if (error) {
                         self->drop(DropReason::kConnectFailed, error.message());
                         return;
                       }
                       self->established();
                     });
}

void ClientImpl::open_callback_sockets() {
  set_state(LinkState::kRequesting);
  asio::error_code error;
  if (!settings_.local_address.empty()) {
    local_address_ = asio::ip::make_address_v4(settings_.local_address, error);
  } else {
    // The local address that routes to the server: connecting a UDP socket
    // sends nothing, it only picks the route.
    udp::socket probe(io_);
    probe.open(udp::v4(), error);
    if (!error) probe.connect(udp::endpoint(server_address_, settings_.server.port), error);
    if (!error) local_address_ = probe.local_endpoint(error).address().to_v4();
  }
  if (!error) {
    acceptor_.open(tcp::v4(), error);
    if (!error) acceptor_.set_option(tcp::acceptor::reuse_address(true), error);
    if (!error) acceptor_.bind(tcp::endpoint(local_address_, settings_.local_tcp_port), error);
    if (!error) acceptor_.listen(1, error);
  }
  if (!error) {
    udp_.open(udp::v4(), error);
    if (!error) udp_.bind(udp::endpoint(local_address_, settings_.local_udp_port), error);
    if (!error) {
      // Kernel receive timestamps for the latency measurement; without them
      // (an old kernel) the read time is used.
      const int on = 1;
      ::setsockopt(udp_.native_handle(), SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
    }
  }
  if (!error) request_socket_.open(udp::v4(), error);
  if (error) {
    drop(DropReason::kConnectFailed, "cannot open call-back sockets: " + error.message());
    return;
  }
  tcp_port_.store(acceptor_.local_endpoint(error).port(), std::memory_order_relaxed);
  udp_port_.store(udp_.local_endpoint(error).port(), std::memory_order_relaxed);
  udp_local_ = tap_endpoint(local_address_, udp_port());
  accept_next();
  receive_udp();
  send_request();
}

void ClientImpl::send_request() {
  const std::size_t size =
      vrpn::encode_connection_request(local_address_.to_string(), tcp_listen_port(), request_);
  if (size == 0) {
    drop(DropReason::kConnectFailed, "cannot encode the call-back request");
    return;
  }
  asio::error_code error;
  request_socket_.send_to(asio::buffer(request_.data(), size),
                          udp::endpoint(server_address_, settings_.server.port), 0, error);
  // A send error (no route, or a late ICMP) is retried with the next request.
  if (!error) {
    ++counters_.requests_sent;
    if (tap != nullptr) {
      asio::error_code ignored;
      const auto local = request_socket_.local_endpoint(ignored);
      tap_record(TapTransport::kUdp, TapDirection::kOut, tap_endpoint(local_address_, local.port()),
                 tap_endpoint(server_address_, settings_.server.port), Clock::now(),
                 std::span<const std::uint8_t>(request_.data(), size));
    }
  }
  publish_counters();
  schedule_request();
}

void ClientImpl::schedule_request() {
  request_timer_.expires_after(milliseconds(settings_.request_interval_ms));
  request_timer_.async_wait([self = shared_from_this(), gen = generation_](asio::error_code error) {
    if (error || !self->current(gen) || self->state() != LinkState::kRequesting) return;
    self->send_request();
  });
}

void ClientImpl::accept_next() {
  acceptor_.async_accept(
      [self = shared_from_this(), gen = generation_](asio::error_code error, tcp::socket socket) {
        if (!self->current(gen)) return;
        if (error) {
          if (error == asio::error::operation_aborted) return;
          self->accept_next();  // e.g. a connection reset before it was accepted
          return;
        }
        self->on_accepted(std::move(socket));
      });
}

void ClientImpl::on_accepted(tcp::socket socket) {
  asio::error_code error;
  const auto peer = socket.remote_endpoint(error);
  if (error || peer.address() != asio::ip::address(server_address_)) {
    ++counters_.rejected_source;
    // Logged at the 1st, 2nd, 4th, 8th, ...: a flood of peers cannot flood the log.
    const std::uint64_t n = ++refused_callbacks_;
    if ((n & (n - 1)) == 0)
      spdlog::warn("mocap: refused a call-back connection from {} ({} so far)",
                   error ? std::string("?") : peer.address().to_string(), n);
    socket.close(error);
    publish_counters();
    accept_next();
    return;
  }
  tcp_ = std::move(socket);
  acceptor_.close(error);
  request_socket_.close(error);
  request_timer_.cancel();
  established();
}

void ClientImpl::established() {
  set_state(LinkState::kHandshake);
  asio::error_code error;
  tcp_.set_option(tcp::no_delay(true), error);
  const auto local = tcp_.local_endpoint(error);
  if (!error) tcp_local_ = tap_endpoint(local.address(), local.port());
  const auto remote = tcp_.remote_endpoint(error);
  if (!error) tcp_remote_ = tap_endpoint(remote.address(), remote.port());
  const vrpn::Cookie cookie = vrpn::make_cookie(vrpn::LogMode::kNone);
  out_.append(cookie);  // both sides write the cookie without waiting
  flush();
  last_receive_ = Clock::now();
  arm_handshake_timer();
  read_tcp();
}

void ClientImpl::arm_handshake_timer() {
  handshake_timer_.expires_after(milliseconds(settings_.handshake_timeout_ms));
  handshake_timer_.async_wait(
      [self = shared_from_this(), gen = generation_](asio::error_code error) {
        if (error || !self->current(gen) || self->linked_) return;
        self->drop(DropReason::kTimeout, "no handshake");
      });
}

void ClientImpl::on_cookie() {
  handshake_timer_.cancel();
  const vrpn::CookieInfo& cookie = stream_.cookie();
  if (cookie.minor_mismatch) {
    ++counters_.minor_version_mismatch;
    spdlog::warn("mocap: server runs VRPN 07.{:02d}, we speak 07.{:02d}", cookie.minor,
                 vrpn::kMinorVersion);
  }
  linked_ = true;
  link_start_ = Clock::now();
  ignored_ = IgnoredTrackers{};  // this server's names from now on
  ignored_slot_.store(ignored_);
  for (auto& sub : subscriptions_) sub->rate.new_link();
  ++counters_.links;
  if (counters_.links > 1) ++counters_.reconnects;
  set_state(LinkState::kLinked);
  const vrpn::TimeValue now = wall_time_now();
  bool ok = true;
  if (settings_.server.mode == ConnectionMode::kCallback) {
    // Names the UDP port the server must send reports to (docs/protocols/vrpn.md §10).
    asio::error_code error;
    const std::string host = tcp_.local_endpoint(error).address().to_string();
    ok = queue([&](vrpn::MessageWriter& w) {
      return encoder_.write_udp_description(w, now, udp_port(), host);
    });
  }
  ok = ok && queue([&](vrpn::MessageWriter& w) { return encoder_.write_descriptions(w, now); });
  if (!ok) return;
  spdlog::info("mocap: linked to {} ({})", settings_.server.to_string(),
               to_string(settings_.server.mode));
  const std::uint64_t gen = generation_;
  if (settings_.ping_interval_ms > 0) send_ping();
  if (!current(gen)) return;
  flush();
  schedule_tick();
}

void ClientImpl::schedule_tick() {
  tick_timer_.expires_after(kTickPeriod);
  tick_timer_.async_wait([self = shared_from_this(), gen = generation_](asio::error_code error) {
    if (error || !self->current(gen)) return;
    self->on_tick();
  });
}

void ClientImpl::on_tick() {
  const auto now = Clock::now();
  if (settings_.link_timeout_ms > 0 &&
      now - last_receive_ > milliseconds(settings_.link_timeout_ms)) {
    drop(DropReason::kTimeout, "nothing received");
    return;
  }
  if (settings_.ping_interval_ms > 0 &&
      now - last_ping_ >= milliseconds(settings_.ping_interval_ms)) {
    const std::uint64_t gen = generation_;
    send_ping();
    if (!current(gen)) return;
    flush();
    publish_counters();
  }
  schedule_tick();
}

void ClientImpl::drop(DropReason reason, const std::string& detail) {
  const bool was_linked = linked_;
  ++counters_.drops[static_cast<std::size_t>(reason)];
  ++generation_;  // every handler of this attempt is now stale
  close_sockets();
  linked_ = false;
  if (was_linked) {
    spdlog::warn("mocap: link to {} lost ({}: {})", settings_.server.to_string(), to_string(reason),
                 detail);
    // A link that lived long enough was a success: start the back-off over.
    if (Clock::now() - link_start_ >= milliseconds(settings_.reconnect_max_ms)) backoff_.reset();
  } else {
    spdlog::debug("mocap: attempt failed ({}: {})", to_string(reason), detail);
  }
  publish_counters();
  schedule_retry();
}

void ClientImpl::close_sockets() {
  asio::error_code ignored;
  acceptor_.close(ignored);
  tcp_.shutdown(tcp::socket::shutdown_both, ignored);
  tcp_.close(ignored);
  udp_.close(ignored);
  request_socket_.close(ignored);
  request_timer_.cancel();
  handshake_timer_.cancel();
  tick_timer_.cancel();
  tcp_port_.store(0, std::memory_order_relaxed);
  udp_port_.store(0, std::memory_order_relaxed);
}

void ClientImpl::schedule_retry() {
  if (!running_) return;
  set_state(LinkState::kBackoff);
  retry_timer_.expires_after(backoff_.next());
  retry_timer_.async_wait([self = shared_from_this(), gen = generation_](asio::error_code error) {
    if (error || !self->current(gen)) return;
    self->begin_attempt();
  });
}

// --- input -------------------------------------------------------------------

void ClientImpl::read_tcp() {
  const std::span<std::uint8_t> space = stream_.writable();
  if (space.empty()) {
    drop(DropReason::kProtocol, "stream buffer full");
    return;
  }
  tcp_.async_read_some(asio::buffer(space.data(), space.size()),
                       [self = shared_from_this(), gen = generation_, data = space.data()](
                           asio::error_code error, std::size_t size) {
                         if (!self->current(gen)) return;
                         if (error) {
                           self->drop(DropReason::kClosed, error.message());
                           return;
                         }
                         // One time for the tap and the poses: a replay sees what we saw.
                         const TimePoint now = Clock::now();
                         self->tap_record(TapTransport::kTcp, TapDirection::kIn, self->tcp_remote_,
                                          self->tcp_local_, now,
                                          std::span<const std::uint8_t>(data, size));
                         self->stream_.commit(size);
                         self->counters_.bytes_tcp += size;
                         self->last_receive_ = now;
                         const std::uint64_t before = self->generation_;
                         self->process_stream(now);
                         if (self->current(before)) {
                           self->publish_counters();
                           self->read_tcp();
                         }
                       });
}

void ClientImpl::process_stream(TimePoint now) {
  const std::uint64_t gen = generation_;
  for (vrpn::Decoded message;;) {
    switch (stream_.next(message)) {
      case vrpn::ReadStatus::kMessage:
        handle(message, now);
        break;
      case vrpn::ReadStatus::kCookie:
        on_cookie();
        break;
      case vrpn::ReadStatus::kRejected:
        break;  // counted by the decoder
      case vrpn::ReadStatus::kEnd:
        return;
      case vrpn::ReadStatus::kFatal:
        drop(DropReason::kProtocol, std::string(vrpn::to_string(stream_.error())));
        return;
    }
    if (!current(gen)) return;  // a handler dropped the link
  }
}

void ClientImpl::receive_udp() {
  // Wait for readability, then recvmsg() ourselves: the kernel's receive
  // timestamp comes as ancillary data, which asio's receive does not return.
  udp_.async_wait(udp::socket::wait_read,
                  [self = shared_from_this(), gen = generation_](asio::error_code error) {
                    if (!self->current(gen) || error == asio::error::operation_aborted) return;
                    if (!error && self->udp_.is_open()) self->read_datagrams(gen);
                    // A socket closed under a completed wait would fail at once, forever.
                    if (self->current(gen) && self->udp_.is_open()) self->receive_udp();
                  });
}

void ClientImpl::read_datagrams(std::uint64_t gen) {
  for (int i = 0; i < kMaxDatagramsPerWake; ++i) {
    sockaddr_in from{};
    iovec iov{datagram_.data(), datagram_.size()};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
    msghdr msg{};
    msg.msg_name = &from;
    msg.msg_namelen = sizeof from;
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(udp_.native_handle(), &msg, MSG_DONTWAIT);
    if (n < 0) {
      // EAGAIN: drained. Other errors (a stray ICMP report) do not end the socket.
      if (errno == EAGAIN || errno == EWOULDBLOCK) return;
      continue;
    }
    const TimePoint read_time = Clock::now();
    TimePoint received = read_time;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec stamp{};
        std::memcpy(&stamp, CMSG_DATA(c), sizeof stamp);
        received = kernel_receive_time(stamp, read_time);
      }
    }
    datagram_source_ =
        udp::endpoint(asio::ip::address_v4(ntohl(from.sin_addr.s_addr)), ntohs(from.sin_port));
    on_datagram(static_cast<std::size_t>(n), received);
    if (!current(gen) || !udp_.is_open()) return;
  }
}

void ClientImpl::on_datagram(std::size_t size, TimePoint now) {
  tap_record(TapTransport::kUdp, TapDirection::kIn,
             tap_endpoint(datagram_source_.address(), datagram_source_.port()), udp_local_, now,
             std::span<const std::uint8_t>(datagram_.data(), size));
  if (datagram_source_.address() != asio::ip::address(server_address_)) {
    ++counters_.rejected_source;  // only the configured server may feed us poses
    publish_counters();
    return;
  }
  // The server's address, but not the port this link's reports come from:
  // anyone on that host can send from there (issue 25: forged reports from
  // 127.0.0.1 steered the drone out of the geofence).
  if (udp_peer_locked_ && datagram_source_ != udp_peer_) {
    const std::uint64_t on_link = ++counters_.udp_foreign - foreign_at_link_;
    if ((on_link & (on_link - 1)) == 0) {  // the 1st, 2nd, 4th, 8th ... of this link
      spdlog::warn(
          "mocap: UDP datagram from {}:{} refused: this link's reports come from {}:{} "
          "({} refused on this link)",
          datagram_source_.address().to_string(), datagram_source_.port(),
          udp_peer_.address().to_string(), udp_peer_.port(), on_link);
    }
    publish_counters();
    return;
  }
  const std::uint64_t gen = generation_;
  last_receive_ = now;
  bool valid = false;
  // The reader counts the datagram itself.
  vrpn::DatagramReader reader(decoder_, std::span<const std::uint8_t>(datagram_.data(), size));
  for (vrpn::Decoded message;;) {
    const vrpn::ReadStatus status = reader.next(message);
    if (status == vrpn::ReadStatus::kEnd || status == vrpn::ReadStatus::kFatal) break;
    if (status == vrpn::ReadStatus::kMessage) {
      valid = true;
      handle(message, now);
    }
    if (!current(gen)) return;
  }
  if (valid && !udp_peer_locked_) {
    // The first datagram with a valid message names this link's sender.
    udp_peer_locked_ = true;
    udp_peer_ = datagram_source_;
    spdlog::info("mocap: UDP reports of this link come from {}:{}", udp_peer_.address().to_string(),
                 udp_peer_.port());
  }
  publish_counters();
}

void ClientImpl::tap_record(TapTransport transport, TapDirection direction,
                            const TapEndpoint& source, const TapEndpoint& destination,
                            TimePoint time, std::span<const std::uint8_t> bytes) {
  if (tap == nullptr) return;
  TapRecord record;
  record.transport = transport;
  record.direction = direction;
  record.source = source;
  record.destination = destination;
  record.time = time;
  record.payload = bytes;
  tap->on_datagram(record);
}

void ClientImpl::handle(const vrpn::Decoded& message, TimePoint now) {
  switch (message.kind) {
    case vrpn::MessageKind::kPosQuat:
      on_pos_quat(message, now);
      break;
    case vrpn::MessageKind::kVelocity:
      ++counters_.velocity_reports;
      break;
    case vrpn::MessageKind::kAcceleration:
      ++counters_.acceleration_reports;
      break;
    case vrpn::MessageKind::kPing:
      answer_ping(message.sender);
      break;
    case vrpn::MessageKind::kPong:
      ++counters_.pongs_received;
      break;
    default:
      break;  // descriptions already updated the decoder's tables
  }
}

void ClientImpl::on_pos_quat(const vrpn::Decoded& message, TimePoint now) {
  if (message.late) {
    ++counters_.late_reports;  // an older pose than one already published
    return;
  }
  const auto& report = std::get<vrpn::PosQuat>(message.body);
  bool matched = false;
  for (std::size_t i = 0; i < subscriptions_.size(); ++i) {
    SubscriptionState& sub = *subscriptions_[i];
    if (!sub.subscription.matches(message.sender, report.sensor)) continue;
    matched = true;
    WorldPose world;
    if (!converter_.to_world(report, world)) {
      ++counters_.rejected_pose;
      continue;
    }
    sub.rate.on_report(now);
    TrackedPose pose;
    pose.position = {world.position.x(), world.position.y(), world.position.z()};
    pose.orientation = {world.orientation.x(), world.orientation.y(), world.orientation.z(),
                        world.orientation.w()};
    pose.yaw = world.yaw;
    pose.sensor = report.sensor;
    pose.channel = message.channel;
    pose.server_time = message.header.time;
    pose.receive_time = now;
    pose.rate_hz = sub.rate.rate_hz();
    pose.sequence = ++sub.sequence;
    sub.slot.store(pose);
    ++counters_.poses;
    if (pose_callback) pose_callback(i, pose);
  }
  if (!matched) {
    ++counters_.reports_ignored;
    note_ignored(message.sender, report.sensor);
  }
}

void ClientImpl::note_ignored(std::string_view sender, std::int32_t sensor) {
  const std::size_t n = std::min(sender.size(), IgnoredTrackers::kNameBytes - 1);
  for (std::size_t i = 0; i < ignored_.count; ++i) {
    const IgnoredTrackers::Entry& e = ignored_.entries[i];
    if (e.sensor == sensor && std::strlen(e.name) == n && sender.compare(0, n, e.name) == 0) return;
  }
  if (ignored_.count == IgnoredTrackers::kMax) {
    if (ignored_.more) return;
    ignored_.more = true;
  } else {
    IgnoredTrackers::Entry& e = ignored_.entries[ignored_.count++];
    std::memcpy(e.name, sender.data(), n);
    e.name[n] = '\0';
    e.sensor = sensor;
  }
  ignored_slot_.store(ignored_);  // only when the list changes: a few times per link
}

void ClientImpl::answer_ping(std::string_view sender) {
  // The pong names the same device in our numbering; a name we have not
  // described yet is described first, as the reference does.
  const bool known = encoder_.senders().find(sender).has_value();
  const auto id = encoder_.add_sender(sender);
  if (!id) return;  // our table is full: cannot name it
  const vrpn::TimeValue now = wall_time_now();
  if (!known && !queue([&](vrpn::MessageWriter& w) {
        return encoder_.write_sender_description(w, now, *id);
      })) {
    return;
  }
  if (!queue([&](vrpn::MessageWriter& w) {
        return encoder_.write_user(w, vrpn::Channel::kTcp, now, *id, pong_type_, {});
      })) {
    return;
  }
  ++counters_.pings_answered;
  flush();
}

// --- output ------------------------------------------------------------------

template <typename Write>
bool ClientImpl::queue(Write&& write) {
  vrpn::MessageWriter writer = out_.writer();
  const bool ok = write(writer);
  out_.commit(writer);
  if (!ok) drop(DropReason::kWriteOverflow, "output queue full");
  return ok;
}

void ClientImpl::flush() {
  const std::span<const std::uint8_t> bytes = out_.begin_write();
  if (bytes.empty()) return;
  tap_record(TapTransport::kTcp, TapDirection::kOut, tcp_local_, tcp_remote_, Clock::now(), bytes);
  asio::async_write(
      tcp_, asio::buffer(bytes.data(), bytes.size()),
      [self = shared_from_this(), gen = generation_](asio::error_code error, std::size_t) {
        if (!self->current(gen)) return;
        self->out_.end_write();
        if (error) {
          self->drop(DropReason::kClosed, error.message());
          return;
        }
        self->flush();
      });
}

void ClientImpl::send_ping() {
  // Pings the primary tracker (our sender 0): the server answers with a pong.
  last_ping_ = Clock::now();
  if (queue([&](vrpn::MessageWriter& w) {
        return encoder_.write_user(w, vrpn::Channel::kTcp, wall_time_now(), 0, ping_type_, {});
      })) {
    ++counters_.pings_sent;
  }
}

void ClientImpl::publish_counters() {
  const vrpn::Counters& codec = decoder_.counters();
  counters_.tcp_messages = codec.tcp_messages;
  counters_.udp_messages = codec.udp_messages;
  counters_.datagrams = codec.datagrams;
  counters_.rejected = codec.rejected;
  counters_.udp_lost = codec.udp_lost;
  counters_.udp_out_of_order = codec.udp_out_of_order;
  counters_.udp_jumps = codec.udp_jumps;
  counters_slot_.store(counters_);
}

}  // namespace quadtrack::mocap::detail
