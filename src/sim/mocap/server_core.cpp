#include "server_core.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <asio/write.hpp>
#include <system_error>

#include "quadtrack/mocap/client/wall_time.hpp"
#include "quadtrack/mocap/vrpn_connection_request.hpp"
#include "quadtrack/mocap/vrpn_cookie.hpp"

namespace quadtrack::sim::detail {

using asio::ip::tcp;
using asio::ip::udp;

namespace {

constexpr std::size_t kTcpQueueBytes = 64000;  // the reference's TCP buffer
constexpr int kBindAttempts = 20;              // port 0: TCP and UDP must get the same number
constexpr int kListenBacklog = 16;

// The names the reference's vrpn_Connection and vrpn_Tracker register, in order.
constexpr std::string_view kConnectionTypes[] = {
    "VRPN_Connection_Got_First_Connection", "VRPN_Connection_Got_Connection",
    "VRPN_Connection_Dropped_Connection", "VRPN_Connection_Dropped_Last_Connection"};
constexpr std::string_view kTrackerTypes[] = {vrpn::kPosQuatType,
                                              vrpn::kVelocityType,
                                              vrpn::kAccelerationType,
                                              "vrpn_Tracker To_Room",
                                              "vrpn_Tracker Unit_To_Sensor",
                                              "vrpn_Tracker Request_Tracker_To_Room",
                                              "vrpn_Tracker Request_Unit_To_Sensor",
                                              "vrpn_Tracker Workspace",
                                              "vrpn_Tracker Request_Tracker_Workspace",
                                              "vrpn_Tracker set_update_rate",
                                              "vrpn_Tracker Reset_Origin",
                                              vrpn::kTextType,
                                              vrpn::kPingType,
                                              vrpn::kPongType};

}  // namespace

ServerLink::ServerLink(asio::io_context& io, const vrpn::LinkEncoder& names, bool tcp_only_link)
    : tcp_only(tcp_only_link),
      tcp(io),
      udp_in(io),
      udp_out(io),
      stream(decoder),
      encoder(names),
      out(kTcpQueueBytes),
      datagram(vrpn::kMaxDatagramSize),
      datagram_writer(datagram),
      udp_in_buffer(2048) {
  encoder.reset_sequence();
}

ServerCore::ServerCore(asio::io_context& io, VrpnServerSettings settings)
    : io_(io),
      settings_(std::move(settings)),
      frame_(settings_.frame),
      acceptor_(io),
      request_socket_(io),
      request_buffer_(2048),
      cycle_timer_(io),
      rng_(settings_.noise_seed),
      spoof_socket_(io),
      spoof_buffer_(vrpn::kMaxDatagramSize) {
  if (settings_.trackers.empty()) throw std::invalid_argument("sim.vrpn: no tracker");
  register_names();
  bind();
}

void ServerCore::register_names() {
  names_.add_sender(vrpn::kControlSender);
  for (const auto type : kConnectionTypes) names_.add_type(type);
  for (const auto& spec : settings_.trackers) {
    const auto sender = names_.add_sender(spec.name);
    if (!sender) throw std::invalid_argument("sim.vrpn: bad tracker name '" + spec.name + "'");
    for (const auto type : kTrackerTypes) names_.add_type(type);
    trackers_.push_back(Tracker{spec, *sender, {}, 0});
  }
  pos_quat_type_ = *names_.types().find(vrpn::kPosQuatType);
  pong_type_ = *names_.types().find(vrpn::kPongType);
}

void ServerCore::bind() {
  address_ = asio::ip::make_address_v4(settings_.address);
  asio::error_code error;
  for (int attempt = 0; attempt < kBindAttempts; ++attempt) {
    acceptor_.open(tcp::v4());
    acceptor_.set_option(tcp::acceptor::reuse_address(true));
    acceptor_.bind(tcp::endpoint(address_, settings_.port), error);
    if (error) break;
    const std::uint16_t port = acceptor_.local_endpoint().port();
    request_socket_.open(udp::v4());
    request_socket_.bind(udp::endpoint(address_, port), error);
    if (!error) {
      acceptor_.listen(kListenBacklog);
      port_ = port;
      return;
    }
    request_socket_.close();
    acceptor_.close();
    if (settings_.port != 0) break;  // a fixed port: no other choice
  }
  throw std::system_error(
      error, "sim.vrpn: cannot bind " + settings_.address + ":" + std::to_string(settings_.port));
}

void ServerCore::start() {
  if (running_) return;
  running_ = true;
  accept_next();
  receive_request();
  next_cycle_ = std::chrono::steady_clock::now();
  schedule_cycle();
  spdlog::info("sim.vrpn: serving {} tracker(s) on {}:{} (tcp and udp) at {} Hz", trackers_.size(),
               settings_.address, port_, settings_.rate_hz);
}

void ServerCore::stop() {
  running_ = false;
  asio::error_code ignored;
  acceptor_.close(ignored);
  request_socket_.close(ignored);
  cycle_timer_.cancel();
  if (udp_faults_) udp_faults_->stop();
  spoof_socket_.close(ignored);
  drop_links();
  links_.clear();
}

void ServerCore::set_udp_faults(const LinkFaultSettings& faults, std::uint64_t seed) {
  if (!faults.any()) return;
  udp_faults_.emplace(
      io_, faults, seed,
      [this](std::span<const std::uint8_t> bytes, std::uint32_t id) { deliver_udp(bytes, id); });
}

void ServerCore::set_udp_faults_active(bool active) {
  if (udp_faults_) udp_faults_->set_active(active);
}

void ServerCore::set_spoof(const std::optional<std::string>& address,
                           const Eigen::Vector3d& offset_m, std::uint32_t seqno_ahead,
                           bool same_port, double ramp_s) {
  asio::error_code ignored;
  spoof_socket_.close(ignored);
  spoof_offset_m_ = offset_m;
  spoof_seqno_ahead_ = seqno_ahead;
  spoofing_ = address.has_value();
  spoof_same_port_ = same_port;
  spoof_ramp_cycles_ = std::max(0.0, ramp_s) * settings_.rate_hz;
  spoof_from_cycle_ = counters_.cycles;
  if (!address || same_port) return;
  const auto host = asio::ip::make_address_v4(*address);
  spoof_socket_.open(udp::v4());
  asio::error_code error;
  spoof_socket_.bind(udp::endpoint(host, port_), error);
  if (error) spoof_socket_.bind(udp::endpoint(host, 0));
  spoof_socket_.non_blocking(true);
}

void ServerCore::set_source(MocapPoseSource source) {
  for (auto& tracker : trackers_) tracker.source = source;
}

bool ServerCore::set_source(std::string_view name, MocapPoseSource source) {
  for (auto& tracker : trackers_) {
    if (tracker.spec.name == name) {
      tracker.source = std::move(source);
      return true;
    }
  }
  return false;
}

std::size_t ServerCore::link_count() const {
  std::size_t count = 0;
  for (const auto& link : links_) count += link->closed ? 0 : 1;
  return count;
}

void ServerCore::drop_links() {
  for (const auto& link : links_) close_link(link, "dropped by the server");
  prune();
}

VrpnServerCounters ServerCore::counters() const {
  VrpnServerCounters counters = counters_;
  counters.rejected = closed_rejected_;
  if (udp_faults_) counters.udp_faults = udp_faults_->counters();
  for (const auto& link : links_) {
    if (link->closed) continue;
    const auto& by_reason = link->decoder.counters().rejected.by_reason;
    for (std::size_t i = 0; i < by_reason.size(); ++i)
      counters.rejected.by_reason[i] += by_reason[i];
  }
  return counters;
}

ServerCore::LinkPtr ServerCore::new_link(bool tcp_only) {
  prune();
  auto link = std::make_shared<ServerLink>(io_, names_, tcp_only);
  link->id = next_link_id_++;
  links_.push_back(link);
  return link;
}

// --- accepting links ---------------------------------------------------------

void ServerCore::accept_next() {
  acceptor_.async_accept([self = shared_from_this()](asio::error_code error, tcp::socket socket) {
    if (!self->running_ || error == asio::error::operation_aborted) return;
    if (!error) {
      if (self->link_count() >= static_cast<std::size_t>(self->settings_.max_links)) {
        socket.close(error);
      } else {
        auto link = self->new_link(true);  // a direct TCP client: TCP-only link
        link->tcp = std::move(socket);
        self->established(link);
      }
    }
    self->accept_next();
  });
}

void ServerCore::receive_request() {
  request_socket_.async_receive_from(
      asio::buffer(request_buffer_), request_source_,
      [self = shared_from_this()](asio::error_code error, std::size_t size) {
        if (!self->running_ || error == asio::error::operation_aborted) return;
        if (!error) self->on_request(size);
        self->receive_request();
      });
}

void ServerCore::on_request(std::size_t size) {
  ++counters_.requests;
  vrpn::ConnectionRequest request;
  const auto bytes = std::span<const std::uint8_t>(request_buffer_.data(), size);
  if (vrpn::parse_connection_request(bytes, request) != vrpn::Error::kNone) {
    ++counters_.requests_ignored;
    return;
  }
  asio::error_code error;
  const auto client = asio::ip::make_address_v4(std::string(request.host), error);
  if (error || (settings_.callback_same_source && client != request_source_.address()) ||
      link_count() >= static_cast<std::size_t>(settings_.max_links)) {
    ++counters_.requests_ignored;
    return;
  }
  // Like the reference: after taking one request, throw away those already queued.
  while (request_socket_.available(error) > 0 && !error) {
    udp::endpoint ignored;
    request_socket_.receive_from(asio::buffer(request_buffer_), ignored, 0, error);
  }
  auto link = new_link(false);
  link->tcp.async_connect(tcp::endpoint(client, request.port),
                          [self = shared_from_this(), link](asio::error_code connect_error) {
                            if (!self->running_ || link->closed) return;
                            if (connect_error) {
                              ++self->counters_.callbacks_failed;
                              self->close_link(link, "call-back failed");
                              return;
                            }
                            self->established(link);
                          });
}

// --- one link ----------------------------------------------------------------

void ServerCore::established(const LinkPtr& link) {
  asio::error_code error;
  link->tcp.set_option(tcp::no_delay(true), error);
  link->out.append(vrpn::make_cookie(vrpn::LogMode::kNone));
  flush(link);
  read(link);
}

void ServerCore::read(const LinkPtr& link) {
  const std::span<std::uint8_t> space = link->stream.writable();
  if (space.empty()) {
    close_link(link, "stream failed");
    return;
  }
  link->tcp.async_read_some(
      asio::buffer(space.data(), space.size()),
      [self = shared_from_this(), link](asio::error_code error, std::size_t size) {
        if (!self->running_ || link->closed) return;
        if (error) {
          self->close_link(link, "closed by the peer");
          return;
        }
        link->stream.commit(size);
        self->process(link);
        if (!link->closed) self->read(link);
      });
}

void ServerCore::process(const LinkPtr& link) {
  for (vrpn::Decoded message; !link->closed;) {
    switch (link->stream.next(message)) {
      case vrpn::ReadStatus::kMessage:
        handle(link, message);
        break;
      case vrpn::ReadStatus::kCookie:
        on_cookie(link);
        break;
      case vrpn::ReadStatus::kRejected:
        break;  // counted by the link's decoder
      case vrpn::ReadStatus::kEnd:
        return;
      case vrpn::ReadStatus::kFatal:
        close_link(link, "bad cookie or stream");
        return;
    }
  }
}

void ServerCore::on_cookie(const LinkPtr& link) {
  link->linked = true;
  ++counters_.links;
  if (link->tcp_only) ++counters_.links_tcp_only;
  const vrpn::TimeValue now = mocap::wall_time_now();
  asio::error_code error;
  const auto local = link->tcp.local_endpoint(error).address();
  if (!link->tcp_only) {
    // The inbound UDP port the reference announces first; a TCP-only link has none.
    link->udp_in.open(udp::v4(), error);
    if (!error) link->udp_in.bind(udp::endpoint(local, 0), error);
    const std::uint16_t port = error ? 0 : link->udp_in.local_endpoint(error).port();
    if (port == 0 || !queue(link, [&](vrpn::MessageWriter& w) {
          return link->encoder.write_udp_description(w, now, port, local.to_string());
        })) {
      close_link(link, "cannot open its UDP port");
      return;
    }
    receive_udp_in(link);
  }
  if (!queue(link,
             [&](vrpn::MessageWriter& w) { return link->encoder.write_descriptions(w, now); }))
    return;
  flush(link);
  spdlog::info("sim.vrpn: link from {} ({})",
               link->tcp.remote_endpoint(error).address().to_string(),
               link->tcp_only ? "tcp-only" : "call-back");
}

void ServerCore::receive_udp_in(const LinkPtr& link) {
  link->udp_in.async_receive_from(
      asio::buffer(link->udp_in_buffer), link->udp_in_source,
      [self = shared_from_this(), link](asio::error_code error, std::size_t size) {
        if (!self->running_ || link->closed || error == asio::error::operation_aborted) return;
        if (!error) {
          link->decoder.count_datagram();
          vrpn::DatagramReader reader(link->decoder, {link->udp_in_buffer.data(), size});
          for (vrpn::Decoded message; !link->closed;) {
            const auto status = reader.next(message);
            if (status == vrpn::ReadStatus::kEnd || status == vrpn::ReadStatus::kFatal) break;
            if (status == vrpn::ReadStatus::kMessage) self->handle(link, message);
          }
        }
        if (!link->closed) self->receive_udp_in(link);
      });
}

void ServerCore::handle(const LinkPtr& link, const vrpn::Decoded& message) {
  switch (message.kind) {
    case vrpn::MessageKind::kUdpDescription:
      // A TCP-only link ignores it, as the reference does (docs/protocols/vrpn.md §3).
      if (!link->tcp_only) open_udp_out(*link, std::get<vrpn::UdpDescription>(message.body));
      break;
    case vrpn::MessageKind::kSenderDescription:
    case vrpn::MessageKind::kTypeDescription:
      learn(std::get<vrpn::NameDescription>(message.body).name,
            message.kind == vrpn::MessageKind::kSenderDescription);
      break;
    case vrpn::MessageKind::kPing:
      answer_ping(link, message.sender);
      break;
    default:
      break;  // requests for To_Room, workspace, ... are not served
  }
}

void ServerCore::open_udp_out(ServerLink& link, const vrpn::UdpDescription& description) {
  asio::error_code error;
  const auto host = asio::ip::make_address_v4(std::string(description.host), error);
  if (error) return;
  link.udp_out.close(error);
  // A connected socket from an ephemeral port: an ICMP rejection then fails
  // the next send, which drops the link as in the reference.
  link.udp_out.open(udp::v4(), error);
  if (!error) link.udp_out.connect(udp::endpoint(host, description.port), error);
  if (!error) link.udp_out.non_blocking(true, error);
  if (error) link.udp_out.close(error);
}

void ServerCore::learn(std::string_view name, bool sender) {
  const vrpn::NameTable& table = sender ? names_.senders() : names_.types();
  if (table.find(name)) return;
  const auto id = sender ? names_.add_sender(name) : names_.add_type(name);
  if (!id) return;  // table full: the name stays unknown, as an unserved one
  ++counters_.names_learned;
  const vrpn::TimeValue now = mocap::wall_time_now();
  for (const auto& link : links_) {
    if (link->closed) continue;
    // Every link numbers the server's names alike (they all started as copies).
    if (sender) {
      link->encoder.add_sender(name);
    } else {
      link->encoder.add_type(name);
    }
    if (!link->linked) continue;  // described with the rest after its cookie
    if (queue(link, [&](vrpn::MessageWriter& w) {
          return sender ? link->encoder.write_sender_description(w, now, *id)
                        : link->encoder.write_type_description(w, now, *id);
        })) {
      flush(link);
    }
  }
}

void ServerCore::answer_ping(const LinkPtr& link, std::string_view sender) {
  // Only a device the server serves answers (the reference registers the
  // ping handler per device).
  for (const auto& tracker : trackers_) {
    if (tracker.spec.name != sender) continue;
    if (queue(link, [&](vrpn::MessageWriter& w) {
          return link->encoder.write_user(w, vrpn::Channel::kTcp, mocap::wall_time_now(),
                                          tracker.sender, pong_type_, {});
        })) {
      ++counters_.pings_answered;
      flush(link);
    }
    return;
  }
}

// --- reports -----------------------------------------------------------------

void ServerCore::schedule_cycle() {
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / settings_.rate_hz));
  next_cycle_ += period;
  const auto now = std::chrono::steady_clock::now();
  if (next_cycle_ < now - period) next_cycle_ = now;  // fell behind: do not burst
  cycle_timer_.expires_at(next_cycle_);
  cycle_timer_.async_wait([self = shared_from_this()](asio::error_code error) {
    if (error || !self->running_) return;
    self->on_cycle();
    self->schedule_cycle();
  });
}

std::optional<mocap::WorldPose> ServerCore::sample(Tracker& tracker, std::int32_t sensor) {
  std::optional<mocap::WorldPose> pose =
      tracker.source ? tracker.source(sensor) : std::optional<mocap::WorldPose>(mocap::WorldPose{});
  if (!pose) return pose;
  if (settings_.position_noise_m > 0) {
    for (int axis = 0; axis < 3; ++axis) {
      pose->position[axis] += settings_.position_noise_m * normal_(rng_);
    }
  }
  if (settings_.yaw_noise_rad > 0) {
    pose->orientation =
        Eigen::AngleAxisd(settings_.yaw_noise_rad * normal_(rng_), Eigen::Vector3d::UnitZ()) *
        pose->orientation;
  }
  return pose;
}

void ServerCore::on_cycle() {
  ++counters_.cycles;
  const vrpn::TimeValue now = mocap::wall_time_now();
  for (auto& tracker : trackers_) {
    if (tracker.dropout_left == 0 && settings_.dropout_probability > 0 &&
        uniform_(rng_) < settings_.dropout_probability) {
      tracker.dropout_left = settings_.dropout_cycles;
    }
    if (tracker.dropout_left > 0) {
      --tracker.dropout_left;
      counters_.dropped_reports += static_cast<std::uint64_t>(tracker.spec.sensors);
      continue;
    }
    for (std::int32_t sensor = 0; sensor < tracker.spec.sensors; ++sensor) {
      const auto pose = sample(tracker, sensor);
      if (!pose) continue;
      const vrpn::PosQuat report = frame_.convert(*pose, sensor);
      for (const auto& link : links_) {
        if (link->linked && !link->closed) send_report(link, tracker.sender, report, now);
      }
      if (spoofing_ && (spoof_same_port_ || spoof_socket_.is_open())) {
        const double cycles = static_cast<double>(counters_.cycles - spoof_from_cycle_);
        const double share =
            spoof_ramp_cycles_ > 0 ? std::min(1.0, cycles / spoof_ramp_cycles_) : 1.0;
        mocap::WorldPose forged = *pose;
        forged.position += share * spoof_offset_m_;
        const vrpn::PosQuat forged_report = frame_.convert(forged, sensor);
        for (const auto& link : links_) {
          if (link->linked && !link->closed) spoof(link, tracker.sender, forged_report, now);
        }
      }
    }
  }
  for (const auto& link : links_) {
    if (link->closed) continue;
    flush_datagram(link);
    if (!link->closed) flush(link);
  }
  prune();
}

void ServerCore::send_report(const LinkPtr& link, std::int32_t sender, const vrpn::PosQuat& report,
                             const vrpn::TimeValue& time) {
  const std::int32_t type = pos_quat_type_;
  if (link->udp_out.is_open()) {
    // One report cycle per datagram, sent early only when the next would not fit.
    for (int attempt = 0; attempt < 2; ++attempt) {
      if (link->encoder.write_pos_quat(link->datagram_writer, vrpn::Channel::kUdp, time, sender,
                                       type, report)) {
        ++counters_.reports_udp;
        return;
      }
      flush_datagram(link);
      if (link->closed) return;
    }
    return;
  }
  if (queue(link, [&](vrpn::MessageWriter& w) {
        return link->encoder.write_pos_quat(w, vrpn::Channel::kTcp, time, sender, type, report);
      })) {
    ++counters_.reports_tcp;
  }
}

void ServerCore::flush_datagram(const LinkPtr& link) {
  if (link->datagram_writer.empty()) return;
  const auto bytes = link->datagram_writer.data();
  if (udp_faults_) {
    udp_faults_->send(bytes, link->id);  // delivered now or later by deliver_udp
  } else {
    send_udp(link, bytes);
  }
  link->datagram_writer.clear();
}

void ServerCore::deliver_udp(std::span<const std::uint8_t> bytes, std::uint32_t link_id) {
  for (const auto& link : links_) {
    if (link->id == link_id && !link->closed && link->udp_out.is_open()) {
      send_udp(link, bytes);
      return;
    }
  }
}

void ServerCore::spoof(const LinkPtr& link, std::int32_t sender, const vrpn::PosQuat& report,
                       const vrpn::TimeValue& time) {
  asio::error_code error;
  const auto peer = link->udp_out.remote_endpoint(error);
  if (error) return;                          // not a UDP link (yet)
  vrpn::LinkEncoder encoder = link->encoder;  // the link's numbering: the forgery looks current
  vrpn::MessageWriter writer(spoof_buffer_);
  if (!encoder.write_pos_quat(writer, vrpn::Channel::kUdp, time, sender, pos_quat_type_, report))
    return;
  const auto bytes = writer.data();
  if (spoof_seqno_ahead_ != 0 && bytes.size() >= 24) {
    // The header's seqno (big-endian, bytes 20-23), moved ahead of the true stream's.
    std::uint32_t seqno = 0;
    for (int i = 20; i < 24; ++i) seqno = (seqno << 8) | bytes[static_cast<std::size_t>(i)];
    seqno += spoof_seqno_ahead_;
    for (int i = 23; i >= 20; --i, seqno >>= 8)
      spoof_buffer_[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(seqno);
  }
  if (spoof_same_port_) {
    link->udp_out.send(asio::buffer(bytes.data(), bytes.size()), 0, error);
  } else {
    spoof_socket_.send_to(asio::buffer(bytes.data(), bytes.size()), peer, 0, error);
  }
  if (!error) ++counters_.spoofed_datagrams;
}

void ServerCore::send_udp(const LinkPtr& link, std::span<const std::uint8_t> bytes) {
  asio::error_code error;
  link->udp_out.send(asio::buffer(bytes.data(), bytes.size()), 0, error);
  if (!error) {
    ++counters_.datagrams;
  } else if (error != asio::error::would_block) {
    // An ICMP port-unreachable (or a firewall's reject) drops the whole link.
    ++counters_.drops_udp_error;
    close_link(link, "UDP flow rejected");
  }
}

template <typename Write>
bool ServerCore::queue(const LinkPtr& link, Write&& write) {
  vrpn::MessageWriter writer = link->out.writer();
  const bool ok = write(writer);
  link->out.commit(writer);
  if (!ok) {
    // The reference would block its main loop here; we drop the one slow reader.
    ++counters_.drops_slow_reader;
    close_link(link, "TCP output backed up");
  }
  return ok;
}

void ServerCore::flush(const LinkPtr& link) {
  const auto bytes = link->out.begin_write();
  if (bytes.empty()) return;
  asio::async_write(link->tcp, asio::buffer(bytes.data(), bytes.size()),
                    [self = shared_from_this(), link](asio::error_code error, std::size_t) {
                      if (link->closed) return;
                      link->out.end_write();
                      if (error) {
                        self->close_link(link, "write failed");
                        return;
                      }
                      self->flush(link);
                    });
}

void ServerCore::close_link(const LinkPtr& link, const char* why) {
  if (link->closed) return;
  link->closed = true;
  ++counters_.links_closed;
  const auto& by_reason = link->decoder.counters().rejected.by_reason;
  for (std::size_t i = 0; i < by_reason.size(); ++i) closed_rejected_.by_reason[i] += by_reason[i];
  asio::error_code ignored;
  if (link->linked) spdlog::info("sim.vrpn: link closed ({})", why);
  link->tcp.shutdown(tcp::socket::shutdown_both, ignored);
  link->tcp.close(ignored);
  link->udp_in.close(ignored);
  link->udp_out.close(ignored);
}

void ServerCore::prune() {
  std::erase_if(links_, [](const LinkPtr& link) { return link->closed; });
}

}  // namespace quadtrack::sim::detail
