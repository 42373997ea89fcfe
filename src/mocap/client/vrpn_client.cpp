#include "quadtrack/mocap/client/vrpn_client.hpp"

#include "client_core.hpp"

namespace quadtrack::mocap {

VrpnClient::VrpnClient(asio::io_context& io, ClientSettings settings)
    : core_(std::make_shared<detail::ClientCore>(io, std::move(settings))) {}

// Pending handlers keep the core alive until they complete as cancelled.
VrpnClient::~VrpnClient() { core_->stop(); }

void VrpnClient::start() { core_->start(); }
void VrpnClient::stop() { core_->stop(); }
const ClientSettings& VrpnClient::settings() const { return core_->settings(); }
std::size_t VrpnClient::subscription_count() const { return core_->subscription_count(); }

bool VrpnClient::latest(std::size_t index, TrackedPose& out) const {
  return core_->latest(index, out);
}

PoseStatus VrpnClient::status(std::size_t index, TimePoint now) const {
  PoseStatus status;
  TrackedPose pose;
  if (!core_->latest(index, pose)) return status;
  status.valid = true;
  status.age_s = std::chrono::duration<double>(now - pose.receive_time).count();
  status.rate_hz = pose.rate_hz;
  status.stale = status.age_s * 1000.0 > core_->settings().stale_ms;
  return status;
}

void VrpnClient::on_pose(std::function<void(std::size_t, const TrackedPose&)> callback) {
  core_->pose_callback = std::move(callback);
}

void VrpnClient::set_tap(DatagramTap* tap) { core_->tap = tap; }

ClientCounters VrpnClient::counters() const { return core_->counters(); }
IgnoredTrackers VrpnClient::ignored_trackers() const { return core_->ignored_trackers(); }
LinkState VrpnClient::state() const { return core_->state(); }
std::uint16_t VrpnClient::tcp_listen_port() const { return core_->tcp_listen_port(); }
std::uint16_t VrpnClient::udp_port() const { return core_->udp_port(); }
bool VrpnClient::inject_udp_unreachable() { return core_->inject_udp_unreachable(); }

}  // namespace quadtrack::mocap
