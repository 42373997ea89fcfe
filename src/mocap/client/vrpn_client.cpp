#include "quadtrack/mocap/client/vrpn_client.hpp"

#include "client_impl.hpp"

namespace quadtrack::mocap {

VrpnClient::VrpnClient(asio::io_context& io, ClientSettings settings)
    : impl_(std::make_shared<detail::ClientImpl>(io, std::move(settings))) {}

// Pending handlers keep the implementation alive until they complete as cancelled.
VrpnClient::~VrpnClient() { impl_->stop(); }

void VrpnClient::start() { impl_->start(); }
void VrpnClient::stop() { impl_->stop(); }
const ClientSettings& VrpnClient::settings() const { return impl_->settings(); }
std::size_t VrpnClient::subscription_count() const { return impl_->subscription_count(); }

bool VrpnClient::latest(std::size_t index, TrackedPose& out) const {
  return impl_->latest(index, out);
}

PoseStatus VrpnClient::status(std::size_t index, TimePoint now) const {
  PoseStatus status;
  TrackedPose pose;
  if (!impl_->latest(index, pose)) return status;
  status.valid = true;
  status.age_s = std::chrono::duration<double>(now - pose.receive_time).count();
  status.rate_hz = pose.rate_hz;
  status.stale = status.age_s * 1000.0 > impl_->settings().stale_ms;
  return status;
}

void VrpnClient::on_pose(std::function<void(std::size_t, const TrackedPose&)> callback) {
  impl_->pose_callback = std::move(callback);
}

void VrpnClient::set_tap(DatagramTap* tap) { impl_->tap = tap; }

ClientCounters VrpnClient::counters() const { return impl_->counters(); }
IgnoredTrackers VrpnClient::ignored_trackers() const { return impl_->ignored_trackers(); }
LinkState VrpnClient::state() const { return impl_->state(); }
std::uint16_t VrpnClient::tcp_listen_port() const { return impl_->tcp_listen_port(); }
std::uint16_t VrpnClient::udp_port() const { return impl_->udp_port(); }
bool VrpnClient::inject_udp_unreachable() { return impl_->inject_udp_unreachable(); }

}  // namespace quadtrack::mocap
