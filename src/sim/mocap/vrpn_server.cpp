#include "quadtrack/sim/vrpn_server.hpp"

#include "server_core.hpp"

namespace quadtrack::sim {

VrpnServer::VrpnServer(asio::io_context& io, VrpnServerSettings settings)
    : core_(std::make_shared<detail::ServerCore>(io, std::move(settings))) {}

// Pending handlers keep the core alive until they complete as cancelled.
VrpnServer::~VrpnServer() { core_->stop(); }

void VrpnServer::set_pose_source(MocapPoseSource source) { core_->set_source(std::move(source)); }
bool VrpnServer::set_pose_source(std::string_view tracker, MocapPoseSource source) {
  return core_->set_source(tracker, std::move(source));
}
void VrpnServer::start() { core_->start(); }
void VrpnServer::stop() { core_->stop(); }
std::uint16_t VrpnServer::port() const { return core_->port(); }
std::size_t VrpnServer::link_count() const { return core_->link_count(); }
void VrpnServer::drop_links() { core_->drop_links(); }
void VrpnServer::set_udp_faults(const LinkFaultSettings& faults, std::uint64_t seed) {
  core_->set_udp_faults(faults, seed);
}
void VrpnServer::set_udp_faults_active(bool active) { core_->set_udp_faults_active(active); }
void VrpnServer::set_spoof(const std::optional<std::string>& address,
                           const Eigen::Vector3d& offset_m, std::uint32_t seqno_ahead,
                           bool same_port, double ramp_s) {
  core_->set_spoof(address, offset_m, seqno_ahead, same_port, ramp_s);
}
VrpnServerCounters VrpnServer::counters() const { return core_->counters(); }
const VrpnServerSettings& VrpnServer::settings() const { return core_->settings(); }

}  // namespace quadtrack::sim
