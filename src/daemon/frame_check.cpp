#include "quadtrack/daemon/frame_check.hpp"

#include <cmath>
#include <numbers>

namespace quadtrack::daemon {

namespace {
// Weight of each navdata sample in the floor offset's average (about 1 s at 20 Hz).
constexpr double kOffsetWeight = 0.05;
}  // namespace

FrameCheck::FrameCheck(const FrameCheckSettings& settings)
    : settings_(settings), probe_(settings), monitor_(settings), tilt_monitor_(settings) {
  ground_message_[0] = '\0';
}

void FrameCheck::update(const FrameCheckInput& in, FrameCheckOutput& out) {
  out = FrameCheckOutput{};
  const mocap::TrackedPose* pose = in.pose;
  if (in.new_pose && pose != nullptr)
    velocity_.add(in.pose_t_s, Eigen::Vector3d(pose->position[0], pose->position[1],
                                               pose->position[2]));
  const bool pose_fresh = in.pose_fresh && pose != nullptr;
  out.has_velocity = pose_fresh && velocity_.valid(in.t_s, in.mocap_stale_s);
  const Eigen::Vector3d v = velocity_.velocity();
  if (out.has_velocity) out.velocity = {v.x(), v.y(), v.z()};
  const bool navdata = in.navdata_fresh && in.demo != nullptr;
  const Eigen::Vector2d body = navdata ? navdata_body_velocity(*in.demo) : Eigen::Vector2d::Zero();
  const Eigen::Vector3d position =
      pose != nullptr ? Eigen::Vector3d(pose->position[0], pose->position[1], pose->position[2])
                      : Eigen::Vector3d::Zero();
  const Eigen::Quaterniond orientation =
      pose != nullptr ? Eigen::Quaterniond(pose->orientation[3], pose->orientation[0],
                                           pose->orientation[1], pose->orientation[2])
                      : Eigen::Quaterniond::Identity();
  const Tilt mocap_tilt = tilt_of(orientation);
  const Tilt drone_tilt = navdata ? navdata_tilt(in.demo->theta_rad(), in.demo->phi_rad()) : Tilt{};

  // Ground: judged while landed, refused by the supervisor at a take-off request.
  const bool on_ground = in.state == SupervisorState::kLanded || in.state == SupervisorState::kInit;
  if (settings_.ground && on_ground) {
    GroundCheckInput g;
    g.has_pose = pose_fresh;
    if (pose != nullptr) {
      g.position = position;
      g.orientation = orientation;
    }
    g.has_velocity = out.has_velocity;
    g.velocity = v;
    g.has_navdata = navdata;
    if (navdata) {
      g.theta_rad = in.demo->theta_rad();
      g.phi_rad = in.demo->phi_rad();
      g.vx_m_s = body.x();
      g.vy_m_s = body.y();
    }
    const GroundVerdict verdict = check_ground(settings_, g);
    out.ground = verdict.finding;
    // Without a pose or navdata the health checks refuse (mocap_stale, navdata_lost);
    // with both but no velocity yet, the frame is not judged: not ok either.
    out.ground_ok = verdict.finding == GroundFinding::kOk ||
                    (verdict.finding == GroundFinding::kUnknown && !(pose_fresh && navdata));
    if (verdict.finding != last_ground_ || verdict.finding != GroundFinding::kOk)
      describe(verdict, settings_, ground_message_.data(), ground_message_.size());
    // A new finding is logged once (autostart waits on it silently otherwise).
    if (verdict.finding != last_ground_ && verdict.finding != GroundFinding::kOk &&
        verdict.finding != GroundFinding::kUnknown)
      out.event = ground_message_.data();
    last_ground_ = verdict.finding;
  }

  // Probe: from our take-off request until it passes or fails.
  ProbeInput p;
  p.t_s = in.t_s;
  p.airborne = in.drone == DroneState::kFlying;
  p.has_pose = pose_fresh;
  p.position = position;
  p.yaw_rad = pose != nullptr ? pose->yaw : 0.0;
  p.new_navdata = in.new_navdata && navdata;
  p.navdata_t_s = in.navdata_t_s;
  p.vx_m_s = body.x();
  p.vy_m_s = body.y();
  p.altitude_m = navdata ? in.demo->altitude_m() : 0.0;
  if (in.takeoff_began) {
    probing_flight_ = settings_.probe;
    if (probing_flight_) probe_.begin(p);
  }
  if (in.state != SupervisorState::kTakingOff) {
    if (probe_.running()) probe_.cancel();  // landing, emergency: not a probe any more
    if (on_ground) probing_flight_ = false;
  }
  ProbeOutput po;
  probe_.update(p, po);
  out.probe = po.state;
  out.probe_failed = probing_flight_ && po.state == ProbeState::kFailed;
  out.probe_done = !probing_flight_ || po.state == ProbeState::kPassed;
  out.probe_command = po.command;
  out.u = po.u;
  if (po.finished) out.event = probe_.message();

  // Monitors: while the controller flies the drone. On the floor, the rigid
  // body's tilt offset is measured for the tilt monitor to take off.
  if (on_ground) {
    monitor_.reset();
    tilt_monitor_.reset();
    mismatch_reported_ = false;
    if (pose_fresh && p.new_navdata) {
      const Tilt d{std::remainder(mocap_tilt.roll - drone_tilt.roll, 2 * std::numbers::pi),
                   mocap_tilt.pitch - drone_tilt.pitch};
      if (std::isfinite(d.roll) && std::isfinite(d.pitch)) {
        const double w = has_ground_offset_ ? kOffsetWeight : 1.0;
        ground_offset_.roll += w * (d.roll - ground_offset_.roll);
        ground_offset_.pitch += w * (d.pitch - ground_offset_.pitch);
        has_ground_offset_ = true;
      }
    }
  } else {
    has_ground_offset_ = false;  // measured afresh at the next landing
  }
  if (settings_.monitor) {
    const bool active = in.state == SupervisorState::kFlying && pose_fresh && navdata;
    MonitorInput m;
    m.t_s = in.t_s;
    m.active = active;
    m.new_navdata = p.new_navdata;
    m.vx_m_s = body.x();
    m.vy_m_s = body.y();
    m.has_mocap_velocity = out.has_velocity;
    m.mocap_velocity = v;
    m.yaw_rad = p.yaw_rad;
    const bool velocity_mismatch = monitor_.update(m);
    TiltMonitorInput t;
    t.t_s = in.t_s;
    t.active = active;
    t.new_navdata = p.new_navdata;
    t.navdata = drone_tilt;
    t.mocap = mocap_tilt;
    t.offset = ground_offset_;
    const bool tilt_mismatch = tilt_monitor_.update(t);
    out.mismatch = velocity_mismatch || tilt_mismatch;
    if (out.mismatch && !mismatch_reported_) {
      mismatch_reported_ = true;
      out.event = velocity_mismatch ? monitor_.message() : tilt_monitor_.message();
    }
  }
}

}  // namespace quadtrack::daemon
