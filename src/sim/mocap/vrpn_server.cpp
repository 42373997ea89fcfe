#include "quadtrack/sim/mocap/vrpn_server.hpp"

#include "server_impl.hpp"

namespace quadtrack::sim {

VrpnServer::VrpnServer(asio::io_context& io, VrpnServerSettings settings)
    : impl_(std::make_shared<detail::ServerImpl>(io, std::move(settings))) {}

// Pending handlers keep the implementation alive until they complete as cancelled.
VrpnServer::~VrpnServer() { impl_->stop(); }

void VrpnServer::set_pose_source(MocapPoseSource source) { impl_->set_source(std::move(source)); }
bool VrpnServer::set_pose_source(std::string_view tracker, MocapPoseSource source) {
  return impl_->set_source(tracker, std::move(source));
}
void VrpnServer::start() { impl_->start(); }
void VrpnServer::stop() { impl_->stop(); }
std::uint16_t VrpnServer::port() const { return impl_->port(); }
std::size_t VrpnServer::link_count() const { return impl_->link_count(); }
void VrpnServer::drop_links() { impl_->drop_links(); }
void VrpnServer::set_udp_faults(const LinkFaultSettings& faults, std::uint64_t seed) {
  impl_->set_udp_faults(faults, seed);
}
void VrpnServer::set_udp_faults_active(bool active) { impl_->set_udp_faults_active(active); }
void VrpnServer::set_spoof(const std::optional<std::string>& address,
                           const Eigen::Vector3d& offset_m, std::uint32_t seqno_ahead,
                           bool same_port, double ramp_s) {
  impl_->set_spoof(address, offset_m, seqno_ahead, same_port, ramp_s);
}
VrpnServerCounters VrpnServer::counters() const { return impl_->counters(); }
const VrpnServerSettings& VrpnServer::settings() const { return impl_->settings(); }

}  // namespace quadtrack::sim
