#include "quadtrack/daemon/frame_probe.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace quadtrack::daemon {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr double kPoseLossS = 0.5;  // no fresh pose this long during the probe: no data

// The signed angle that turns `from` into `to`, rad.
double angle_between(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  return std::atan2(from.x() * to.y() - from.y() * to.x(), from.dot(to));
}

// The drone's body axis nearest to a direction.
const char* axis_name(const Eigen::Vector2d& d) {
  if (std::abs(d.x()) >= std::abs(d.y())) return d.x() >= 0 ? "+x (forward)" : "-x (back)";
  return d.y() >= 0 ? "+y (left)" : "-y (right)";
}

}  // namespace

const char* to_string(ProbeState state) {
  switch (state) {
    case ProbeState::kIdle:
      return "idle";
    case ProbeState::kClimbing:
      return "climbing";
    case ProbeState::kSettle:
      return "settle";
    case ProbeState::kForward:
      return "forward";
    case ProbeState::kBrakeForward:
      return "brake_forward";
    case ProbeState::kSide:
      return "side";
    case ProbeState::kBrakeSide:
      return "brake_side";
    case ProbeState::kPassed:
      return "passed";
    case ProbeState::kFailed:
      return "failed";
  }
  return "?";
}

const char* to_string(ProbeFinding finding) {
  switch (finding) {
    case ProbeFinding::kNone:
      return "none";
    case ProbeFinding::kClimb:
      return "climb";
    case ProbeFinding::kNoMotion:
      return "no_motion";
    case ProbeFinding::kScale:
      return "scale";
    case ProbeFinding::kRotated:
      return "rotated";
    case ProbeFinding::kMirrored:
      return "mirrored";
    case ProbeFinding::kNoData:
      return "no_data";
  }
  return "?";
}

bool FrameProbe::running() const {
  return state_ != ProbeState::kIdle && state_ != ProbeState::kPassed &&
         state_ != ProbeState::kFailed;
}

void FrameProbe::begin(const ProbeInput& in) {
  state_ = ProbeState::kClimbing;
  finding_ = ProbeFinding::kNone;
  message_[0] = '\0';
  since_s_ = in.t_s;
  last_pose_s_ = in.t_s;
  has_z0_ = in.has_pose;
  z0_m_ = in.position.z();
  altitude0_m_ = in.altitude_m;
  has_last_navdata_ = false;
  map_.setIdentity();
  forward_ = side_ = Leg{};
}

void FrameProbe::cancel() {
  if (running()) state_ = ProbeState::kIdle;
}

void FrameProbe::enter(ProbeState next, const ProbeInput& in) {
  state_ = next;
  since_s_ = in.t_s;
}

void FrameProbe::start_leg(const ProbeInput& in) {
  leg_start_ = in.position;
  leg_yaw_ = in.yaw_rad;
  integrated_.setZero();
}

void FrameProbe::end_leg(const ProbeInput& in, Leg& leg) {
  leg.navdata = integrated_;
  const Eigen::Vector2d moved = (in.position - leg_start_).head<2>();
  leg.mocap = Eigen::Rotation2Dd(-leg_yaw_) * moved;
}

void FrameProbe::fail(ProbeFinding finding, const ProbeInput& in) {
  finding_ = finding;
  enter(ProbeState::kFailed, in);
}

void FrameProbe::update(const ProbeInput& in, ProbeOutput& out) {
  out = ProbeOutput{};
  if (!running()) {
    out.state = state_;
    return;
  }
  if (in.has_pose) last_pose_s_ = in.t_s;
  if (in.new_navdata) {
    if (has_last_navdata_) {
      const double dt = std::clamp(in.navdata_t_s - last_navdata_s_, 0.0, 0.1);
      integrated_ += dt * Eigen::Vector2d(in.vx_m_s, in.vy_m_s);
    }
    has_last_navdata_ = true;
    last_navdata_s_ = in.navdata_t_s;
  }
  const double in_state = in.t_s - since_s_;
  const auto leg_checks = [&](const Leg& leg, const char* name) {
    const double nav = leg.navdata.norm(), moc = leg.mocap.norm();
    if (!(nav >= settings_.min_move_m)) {
      std::snprintf(message_.data(), message_.size(),
                    "frame probe inconclusive: navdata saw the drone move %.3f m on the %s leg "
                    "(needs %.3f m); landing",
                    nav, name, settings_.min_move_m);
      return ProbeFinding::kNoMotion;
    }
    const double ratio = moc / nav;
    if (!(ratio <= settings_.scale_max && ratio >= 1.0 / settings_.scale_max)) {
      std::snprintf(message_.data(), message_.size(),
                    "frame probe: on the %s leg mocap saw the drone move %.3f m where navdata saw "
                    "%.3f m: the tracker follows something else (another object, a wrong unit); "
                    "check mocap.tracker and the rigid body",
                    name, moc, nav);
      return ProbeFinding::kScale;
    }
    return ProbeFinding::kNone;
  };

  if (state_ != ProbeState::kClimbing && in.t_s - last_pose_s_ > kPoseLossS) {
    std::snprintf(message_.data(), message_.size(),
                  "frame probe: no mocap pose for %.1f s during the probe; landing",
                  in.t_s - last_pose_s_);
    fail(ProbeFinding::kNoData, in);
  } else {
    switch (state_) {
      case ProbeState::kClimbing:
        if (in.airborne) {
          if (!has_z0_ || !in.has_pose) {
            std::snprintf(message_.data(), message_.size(),
                          "frame probe: no mocap pose %s the take-off; landing",
                          has_z0_ ? "at the end of" : "at the start of");
            fail(ProbeFinding::kNoData, in);
            break;
          }
          const double dz = in.position.z() - z0_m_;
          const double climb = in.altitude_m - altitude0_m_;
          if (!(std::abs(dz - climb) <= settings_.climb_tolerance_m)) {
            std::snprintf(message_.data(), message_.size(),
                          "frame probe: mocap z changed %+.2f m while navdata's altitude rose "
                          "%+.2f m in the take-off (tolerance %.2f m): mocap's vertical axis is "
                          "not z (a Y-up stream read as Z-up? set Motive's streaming Up Axis to "
                          "Z or mocap.frame.up_axis)",
                          dz, climb, settings_.climb_tolerance_m);
            fail(ProbeFinding::kClimb, in);
            break;
          }
          enter(ProbeState::kSettle, in);
        }
        break;
      case ProbeState::kSettle:
        if (in_state >= settings_.settle_s) {
          start_leg(in);
          enter(ProbeState::kForward, in);
        }
        break;
      case ProbeState::kForward:
        if (in_state >= settings_.leg_s) enter(ProbeState::kBrakeForward, in);
        break;
      case ProbeState::kBrakeForward:
        if (in_state >= settings_.brake_s) {
          end_leg(in, forward_);
          if (const ProbeFinding f = leg_checks(forward_, "forward"); f != ProbeFinding::kNone) {
            fail(f, in);
            break;
          }
          start_leg(in);
          enter(ProbeState::kSide, in);
        }
        break;
      case ProbeState::kSide:
        if (in_state >= settings_.leg_s) enter(ProbeState::kBrakeSide, in);
        break;
      case ProbeState::kBrakeSide:
        if (in_state >= settings_.brake_s) {
          end_leg(in, side_);
          if (const ProbeFinding f = leg_checks(side_, "sideways"); f != ProbeFinding::kNone) {
            fail(f, in);
            break;
          }
          judge(in);
        }
        break;
      default:
        break;
    }
  }

  out.state = state_;
  out.finished = state_ == ProbeState::kPassed || state_ == ProbeState::kFailed;
  if (state_ == ProbeState::kForward || state_ == ProbeState::kSide) {
    out.command = true;
    out.u(state_ == ProbeState::kForward ? model::kUf : model::kUs) = settings_.probe_command;
  }
}

void FrameProbe::judge(const ProbeInput& in) {
  const double a1 = angle_between(forward_.mocap, forward_.navdata);
  const double a2 = angle_between(side_.mocap, side_.navdata);
  Eigen::Matrix2d m, n;
  m << forward_.mocap, side_.mocap;
  n << forward_.navdata, side_.navdata;
  // navdata = A mocap: A maps mocap's body axes onto the drone's.
  if (std::abs(m.determinant()) > 1e-12) map_ = n * m.inverse();
  if (std::abs(a1) <= settings_.angle_max_rad && std::abs(a2) <= settings_.angle_max_rad) {
    std::snprintf(message_.data(), message_.size(),
                  "frame probe passed: mocap vs navdata forward leg %.0f deg, x%.2f; sideways "
                  "leg %.0f deg, x%.2f",
                  a1 * kDeg, forward_.mocap.norm() / forward_.navdata.norm(), a2 * kDeg,
                  side_.mocap.norm() / side_.navdata.norm());
    enter(ProbeState::kPassed, in);
    return;
  }
  const Eigen::Vector2d x_is = map_.col(0), y_is = map_.col(1);
  if (map_.determinant() < 0) {
    std::snprintf(message_.data(), message_.size(),
                  "frame probe: mocap's frame is mirrored: mocap +x is the drone's %s and mocap "
                  "+y its %s (legs %.0f and %.0f deg off): an axis is flipped or x and y are "
                  "swapped in the mocap's streamed axes; fix the axis convention (Motive: "
                  "streaming axes; Tracker: the axis mapping) or mocap.frame; landing",
                  axis_name(x_is), axis_name(y_is), a1 * kDeg, a2 * kDeg);
    fail(ProbeFinding::kMirrored, in);
  } else {
    const double yaw = std::atan2(map_(1, 0) - map_(0, 1), map_(0, 0) + map_(1, 1));
    std::snprintf(message_.data(), message_.size(),
                  "frame probe: mocap +x is the drone's %s: the rigid body's forward axis is "
                  "%.0f deg off the drone's nose; redefine the rigid body with the drone's nose "
                  "along +x (or set its yaw offset); landing",
                  axis_name(x_is), yaw * kDeg);
    fail(ProbeFinding::kRotated, in);
  }
}

}  // namespace quadtrack::daemon
