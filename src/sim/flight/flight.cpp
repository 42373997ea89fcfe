#include "quadtrack/sim/flight/flight.hpp"

#include <algorithm>
#include <cmath>

#include "quadtrack/config/schema.hpp"
#include "quadtrack/sim/flight/flight_schema.hpp"

namespace quadtrack::sim {

FlightSettings FlightSettings::from_config(const config::Config& c, const std::string& prefix) {
  const config::SchemaReader r(c, kFlightSchema, prefix);
  FlightSettings s;
  const auto x0 = r.list<6>("initial_state");
  for (int i = 0; i < 6; ++i) s.initial_state(i) = x0[static_cast<std::size_t>(i)];
  s.navdata_velocity = r.flag("navdata_velocity");
  return s;
}

FlightSimulator::FlightSimulator(const FlightSettings& flight,
                                 const control::ControllerSettings& controller,
                                 const plant::PlantSettings& plant,
                                 std::unique_ptr<control::Reference> mission,
                                 const plant::PlantLimits& limits)
    : settings_(flight),
      controller_(controller, std::move(mission)),
      plant_(plant::make_plant(plant, flight.initial_state)) {
  plant_->set_limits(limits);
}

FlightSimulator FlightSimulator::from_config(const config::Config& c) {
  auto flight = FlightSettings::from_config(c, "sim.flight");
  const auto controller = control::ControllerSettings::from_config(c, "control");
  const auto plant = plant::PlantSettings::from_config(c, "plant");
  const auto mission = control::MissionSettings::from_config(c, "mission");
  flight.duration_s = mission.duration_s;
  const auto target = TargetPathSettings::from_config(c, "sim.target");
  const auto limits = plant::PlantLimits::from_config(c, "drone.limits");
  FlightSimulator simulator(flight, controller, plant, control::make_reference(mission, "mission"),
                            limits);
  if (mission.type == control::MissionType::kFollow) {
    if (!target.enabled)
      throw config::ConfigError("sim.target.enabled",
                                "must be true to fly mission.type follow in-process");
    simulator.set_target(target, mission.follow);
  }
  return simulator;
}

void FlightSimulator::set_target(const TargetPathSettings& target,
                                 const control::FollowSettings& follow) {
  target_ = std::make_unique<TargetPath>(target);
  follow_ = follow;
}

Eigen::Vector3d offset_target(const control::Target& target,
                              const control::FollowSettings& follow) {
  Eigen::Vector3d offset = follow.offset_m;
  if (follow.offset_frame == control::OffsetFrame::kTarget) {
    const double c = std::cos(target(3)), s = std::sin(target(3));
    offset =
        Eigen::Vector3d(c * offset(0) - s * offset(1), s * offset(0) + c * offset(1), offset(2));
  }
  return target.head<3>() + offset;
}

FlightResult FlightSimulator::run(double duration_s) {
  const double dt = 1.0 / controller_.settings().rate_hz;
  const auto ticks = static_cast<std::size_t>(std::floor(duration_s / dt + 1e-9)) + 1;
  FlightResult result;
  result.rows.reserve(ticks);
  control::ControllerInput in;
  in.flying = true;
  in.has_pose = true;
  in.has_velocity = settings_.navdata_velocity;
  struct {
    double sum_d2 = 0, max_d = 0, sum_speed = 0, excess = 0, outside_s = 0;
  } follow;
  double true_sum_d2 = 0, true_max_d = 0;
  for (std::size_t k = 0; k < ticks; ++k) {
    const double t = static_cast<double>(k) * dt;
    const plant::Pose pose = plant_->measure_pose();
    in.pose = {t, pose.x, pose.y, pose.z, pose.psi};
    const plant::NavdataReading navdata = plant_->measure_navdata();
    in.velocity = {t, navdata.vx_m_s, navdata.vy_m_s};
    in.t_s = t;
    if (target_) {
      const TargetTruth& truth = target_->advance(t);
      const auto seen = target_->observe();
      in.has_target = seen.has_value();
      if (seen) in.target = {t, *seen};
      // The true distance to where the drone should be.
      const double d = (plant_->state().head<3>() - offset_target(truth.pose, follow_)).norm();
      follow.sum_d2 += d * d;
      follow.max_d = std::max(follow.max_d, d);
      follow.sum_speed += truth.velocity.head<3>().norm();
      if (!follow_.fence.contains(offset_target(truth.pose, follow_))) follow.outside_s += dt;
      const Eigen::Vector3d p = plant_->state().head<3>();
      const Eigen::Vector3d clamped = p.cwiseMax(follow_.fence.min).cwiseMin(follow_.fence.max);
      if (follow_.fence.enabled) follow.excess = std::max(follow.excess, (p - clamped).norm());
    }
    const control::ControllerOutput& row = result.rows.emplace_back();
    // The true tracking error of this tick: w(t) (mission time is t here)
    // against where the vehicle is, not where mocap saw it.
    const double true_d =
        (controller_.mission().sample(t).w.head<3>() - plant_->state().head<3>()).norm();
    true_sum_d2 += true_d * true_d;
    true_max_d = std::max(true_max_d, true_d);
    // The daemon sends a PCMD only for a kOk tick, else flag 0 (adapters.cpp).
    if (controller_.update(in, result.rows.back()) == control::ControlResult::kOk) {
      plant_->step(row.u, dt);
    } else {
      plant_->hover(dt);
    }
  }
  result.summary = summarize(result.rows);
  result.summary.true_rms_d_m = std::sqrt(true_sum_d2 / static_cast<double>(ticks));
  result.summary.true_max_d_m = true_max_d;
  if (target_) {
    FlightSummary& s = result.summary;
    const auto n = static_cast<double>(ticks);
    s.follow = true;
    s.target_rms_d_m = std::sqrt(follow.sum_d2 / n);
    s.target_max_d_m = follow.max_d;
    s.target_mean_speed_mps = follow.sum_speed / n;
    s.fence_excess_m = follow.excess;
    s.target_outside_s = follow.outside_s;
    for (std::size_t k = 0; k < result.rows.size(); ++k) {
      const control::ReferenceSample& r = result.rows[k].reference;
      s.ref_max_speed_mps = std::max(s.ref_max_speed_mps, r.w_dot.head<3>().norm());
      if (k > 0) {
        const control::Target dv = r.w_dot - result.rows[k - 1].reference.w_dot;
        s.ref_max_accel_mps2 = std::max(s.ref_max_accel_mps2, dv.head<3>().norm() / dt);
      }
      if (r.abort) ++s.abort_ticks;
    }
  }
  return result;
}

}  // namespace quadtrack::sim
