#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <vector>

#include "quadtrack/config/config.hpp"
#include "quadtrack/control/follow/follow_reference.hpp"
#include "quadtrack/control/mission.hpp"

using namespace quadtrack;
using namespace quadtrack::control;
using Eigen::Vector3d;

namespace {

constexpr double kDt = 0.01;

// Drives a FollowReference on a virtual clock, the vehicle sitting on the reference.
struct Rig {
  explicit Rig(const FollowSettings& s) : ref(s) {}
  FollowReference ref;
  double t = 0;
  Target vehicle = Target(0, 0, 1.5, 0);
  std::vector<ReferenceSample> samples;
  std::vector<FollowEvent> events;

  // One tick at t (then t += dt); a target pose if `target` is given.
  const ReferenceSample& tick(const Target* target, bool active = true) {
    ReferenceTick k;
    k.t_s = t;
    k.active = active;
    k.vehicle_valid = true;
    k.vehicle = vehicle;
    k.has_target = target != nullptr;
    if (target != nullptr) k.target = {t, *target};
    ref.advance(k);
    for (int i = 0; i < ref.status().event_count; ++i)
      events.push_back(ref.status().events[static_cast<std::size_t>(i)]);
    samples.push_back(ref.sample(t));
    t += kDt;
    return samples.back();
  }
  bool saw(FollowReason reason) const {
    for (const auto& e : events)
      if (e.reason == reason) return true;
    return false;
  }
  // Largest |w_dot| and |d(w_dot)/dt| over the samples (position channels).
  double max_speed() const {
    double m = 0;
    for (const auto& s : samples) m = std::max(m, s.w_dot.head<3>().norm());
    return m;
  }
  double max_accel() const {
    double m = 0;
    for (std::size_t i = 1; i < samples.size(); ++i)
      m = std::max(m, (samples[i].w_dot - samples[i - 1].w_dot).head<3>().norm() / kDt);
    return m;
  }
};

FollowSettings settings() {
  FollowSettings s;
  s.offset_m = Vector3d(0, 0, 1.5);
  s.limits.max_speed_mps = 0.5;
  s.limits.max_accel_mps2 = 0.5;
  s.fence_margin_m = 0.3;  // the tests' fence box: [-2.7, 2.7] x [-2.7, 2.7] x [-0.2, 2.7]
  return s;
}

}  // namespace

TEST_CASE("follow - not flown the reference is the vehicle - and it starts there") {
  Rig rig(settings());
  rig.vehicle = Target(1, -1, 1.2, 0.3);
  const Target target(2, 0, 0, 0);
  for (int k = 0; k < 10; ++k) {
    const auto& s = rig.tick(&target, false);
    CHECK(s.w == rig.vehicle);
    CHECK(s.w_dot.isZero());
    CHECK(rig.ref.status().state == FollowState::kIdle);
  }
  // Flown from now on: the first sample is still at the vehicle (no jump) ...
  const auto first = rig.tick(&target);
  CHECK(rig.ref.status().state == FollowState::kTracking);
  CHECK(rig.saw(FollowReason::kStarted));
  CHECK((first.w.head<3>() - rig.vehicle.head<3>()).norm() < 0.001);
  // ... and it converges on the offset target, within the limits.
  for (int k = 0; k < 1500; ++k) rig.tick(&target);
  CHECK((rig.samples.back().w.head<3>() - Vector3d(2, 0, 1.5)).norm() < 1e-3);
  CHECK(rig.max_speed() <= 0.5 + 1e-9);
  CHECK(rig.max_accel() <= 0.5 + 1e-6);
  // Back to not flown: an event with its reason.
  rig.tick(&target, false);
  CHECK(rig.saw(FollowReason::kStopped));
  CHECK(rig.ref.status().state == FollowState::kIdle);
}

TEST_CASE("follow - a moving target is followed with its velocity as w_dot") {
  Rig rig(settings());
  const Vector3d v(0.2, 0.1, 0);
  const Vector3d start(-2, -1, 0);  // 20 s later at (2, 1): inside the fence throughout
  for (int k = 0; k < 2000; ++k) {
    const Vector3d p = start + v * rig.t;
    const Target target(p(0), p(1), p(2), 0.0);
    rig.tick(&target);
  }
  const auto& s = rig.samples.back();
  const double t = rig.t - kDt;
  CHECK((s.w.head<3>() - (start + v * t + Vector3d(0, 0, 1.5))).norm() < 0.005);
  CHECK((s.w_dot.head<3>() - v).norm() < 0.01);
  CHECK(rig.ref.status().target_speed_mps == Approx(v.norm()).margin(0.01));
  CHECK(rig.ref.status().target_age_s == Approx(0.0));
  CHECK_FALSE(s.abort);
}

TEST_CASE("follow - predict_s leads the target by its velocity") {
  auto s = settings();
  s.predict_s = 0.2;
  Rig rig(s);
  for (int k = 0; k < 2000; ++k) {
    const Target target(-2.0 + 0.2 * rig.t, 0, 0, 0);
    rig.tick(&target);
  }
  const double t = rig.t - kDt;
  CHECK(rig.samples.back().w(0) == Approx(-2.0 + 0.2 * (t + 0.2)).margin(0.005));
}

TEST_CASE("follow - an offset in the target's frame and the three yaw modes") {
  auto s = settings();
  s.offset_m = Vector3d(-1, 0, 1);
  s.offset_frame = OffsetFrame::kTarget;
  s.yaw = FollowYaw::kTarget;
  s.max_yaw_rate_rad_s = 2;
  const double heading = std::numbers::pi / 2;  // the target faces +y
  const Target target(1, 1, 0, heading);
  {
    Rig rig(s);
    for (int k = 0; k < 1500; ++k) rig.tick(&target);
    // Behind it: 1 m toward -y, 1 m up; facing the way it faces.
    CHECK((rig.samples.back().w.head<3>() - Vector3d(1, 0, 1)).norm() < 1e-3);
    CHECK(rig.samples.back().w(3) == Approx(heading).margin(1e-3));
  }
  {
    s.yaw = FollowYaw::kFace;
    Rig rig(s);
    for (int k = 0; k < 1500; ++k) rig.tick(&target);
    CHECK(rig.samples.back().w(3) == Approx(heading).margin(1e-3));  // from (1, 0) to (1, 1)
  }
  {
    s.yaw = FollowYaw::kFixed;
    s.yaw_rad = -0.5;
    Rig rig(s);
    for (int k = 0; k < 1500; ++k) rig.tick(&target);
    CHECK(rig.samples.back().w(3) == Approx(-0.5).margin(1e-6));
    double max_rate = 0;
    for (const auto& x : rig.samples) max_rate = std::max(max_rate, std::abs(x.w_dot(3)));
    CHECK(max_rate <= 2.0 + 1e-12);
  }
}

TEST_CASE("follow - a 2 m target jump in one frame moves the reference within the limits") {
  Rig rig(settings());
  for (int k = 0; k < 500; ++k) {
    const Target target(-2.0 + 0.1 * rig.t, 0, 0, 0);
    rig.tick(&target);
  }
  const double t_jump = rig.t;
  for (int k = 0; k < 1000; ++k) {
    const Target target(-2.0 + 0.1 * rig.t + 2.0, 0, 0, 0);
    rig.tick(&target);
  }
  CHECK(rig.saw(FollowReason::kTargetJump));
  CHECK(rig.ref.status().restarts == 1);
  CHECK(rig.max_speed() <= 0.5 + 1e-9);
  CHECK(rig.max_accel() <= 0.5 + 1e-6);
  // Each tick the reference moves at most max_speed dt.
  for (std::size_t i = 1; i < rig.samples.size(); ++i)
    CHECK((rig.samples[i].w - rig.samples[i - 1].w).head<3>().norm() <= 0.5 * kDt + 1e-9);
  // And it gets there: 10 s after the jump it follows again.
  const double t = rig.t - kDt;
  CHECK(rig.samples.back().w(0) == Approx(-2.0 + 0.1 * t + 2.0).margin(0.01));
  CHECK(t - t_jump > 9.0);
}

TEST_CASE("follow - target stale - hold - then abort after the grace period - back - resume") {
  auto s = settings();
  s.stale_s = 0.2;
  s.lost_grace_s = 1.0;
  Rig rig(s);
  for (int k = 0; k < 300; ++k) {
    const Target target(0.2 * rig.t, 0, 0, 0);
    rig.tick(&target);
  }
  // Silent: hold after stale_s.
  while (rig.ref.status().state == FollowState::kTracking) rig.tick(nullptr);
  CHECK(rig.saw(FollowReason::kTargetStale));
  CHECK(rig.ref.status().target_age_s > 0.2);
  CHECK(rig.ref.status().target_age_s < 0.22);
  const Target held = rig.samples.back().w;
  for (int k = 0; k < 100; ++k) {
    rig.tick(nullptr);
    // It brakes at max_accel to its stopping point, without turning back
    // (the discrete approach creeps back by micrometres at most).
    REQUIRE(rig.samples.back().w_dot(0) >= -1e-4);
  }
  // At rest 0.2^2 / (2 * 0.5) = 4 cm beyond where the target went stale.
  CHECK((rig.samples.back().w - held).head<3>().norm() == Approx(0.04).margin(0.005));
  CHECK(rig.samples.back().w_dot.head<3>().norm() < 1e-6);
  CHECK_FALSE(rig.samples.back().abort);
  // Back before the grace period: resume.
  const Target back(0.2 * rig.t, 0, 0, 0);
  rig.tick(&back);
  CHECK(rig.ref.status().state == FollowState::kTracking);
  CHECK(rig.saw(FollowReason::kTargetBack));
  // Silent again, for good: abort lost_grace_s after holding.
  while (rig.ref.status().state != FollowState::kHolding) rig.tick(nullptr);
  const double held_at = rig.t;
  while (!rig.samples.back().abort) rig.tick(nullptr);
  CHECK(rig.t - held_at == Approx(1.0).margin(0.02));
  CHECK(rig.ref.status().state == FollowState::kLost);
  CHECK(rig.saw(FollowReason::kTargetLost));
  // Lost is latched while flown (the supervisor lands) ...
  const Target again(0, 0, 0, 0);
  rig.tick(&again);
  CHECK(rig.samples.back().abort);
  // ... and cleared when not flown.
  rig.tick(&again, false);
  CHECK_FALSE(rig.samples.back().abort);
}

TEST_CASE("follow - flown without any target it waits - then aborts") {
  auto s = settings();
  s.lost_grace_s = 0.5;
  Rig rig(s);
  rig.tick(nullptr);
  CHECK(rig.ref.status().state == FollowState::kWaiting);
  CHECK(rig.saw(FollowReason::kNoTarget));
  CHECK(rig.ref.status().target_age_s == -1);
  for (int k = 0; k < 60; ++k) rig.tick(nullptr);
  CHECK(rig.ref.status().state == FollowState::kLost);
  CHECK(rig.samples.back().abort);
  CHECK((rig.samples.back().w - rig.vehicle).head<3>().norm() < 1e-9);  // held where it was
}

TEST_CASE("follow - a target outside the geofence - the reference stops inside it") {
  auto s = settings();  // fence [-3, 3] x [-3, 3] x [-0.5, 3], margin 0.3
  Rig rig(s);
  // The target drives out along +x at 0.4 m/s, and 5 m up (above the fence).
  for (int k = 0; k < 3000; ++k) {
    const Target target(0.4 * rig.t, 0, 5.0 * (k > 1500), 0);
    rig.tick(&target);
    const Target w = rig.samples.back().w;
    REQUIRE(w(0) <= 2.7 + 1e-9);
    REQUIRE(w(2) <= 2.7 + 1e-9);
  }
  CHECK(rig.saw(FollowReason::kFenceReached));
  CHECK(rig.ref.status().fence_clamped);
  CHECK(rig.samples.back().w(0) == Approx(2.7).margin(1e-3));
  CHECK(rig.samples.back().w(2) == Approx(2.7).margin(1e-3));
  CHECK(rig.ref.status().desired(0) > 10.0);  // where it would have gone
  CHECK(rig.max_accel() <= 0.5 + 1e-6);
  // Back inside: the fence lets go.
  for (int k = 0; k < 100; ++k) {
    const Target target(1.0, 0, 0, 0);
    rig.tick(&target);
  }
  CHECK(rig.saw(FollowReason::kFenceLeft));
  CHECK_FALSE(rig.ref.status().fence_clamped);
}

TEST_CASE("follow - settings from config - and a margin that leaves no fence is refused") {
  auto c = config::Config::from_string(R"(
mission:
  type: follow
  follow:
    tracker: robot
    offset_m: [-1, 0, 1]
    offset_frame: target
    yaw: face
    max_speed_mps: 0.8
    predict_s: 0.1
    filter: {accel_noise: 2.0}
geofence: {min_m: [-1, -1, 0], max_m: [1, 1, 2]}
)");
  const auto m = MissionSettings::from_config(c, "mission");
  CHECK(m.type == MissionType::kFollow);
  CHECK(m.follow.tracker == "robot");
  CHECK(m.follow.offset_m == Vector3d(-1, 0, 1));
  CHECK(m.follow.offset_frame == OffsetFrame::kTarget);
  CHECK(m.follow.yaw == FollowYaw::kFace);
  CHECK(m.follow.limits.max_speed_mps == 0.8);
  CHECK(m.follow.predict_s == 0.1);
  CHECK(m.follow.filter.accel_noise == 2.0);
  CHECK(m.follow.fence.max == Vector3d(1, 1, 2));
  CHECK_NOTHROW(c.reject_unknown({"mission", "geofence"}));
  const auto reference = make_reference(m, "mission");
  CHECK(std::string(reference->name()) == "follow");
  CHECK_FALSE(reference->known_in_advance());

  c.set("mission.follow.fence_margin_m", "1.0");
  CHECK_THROWS_WITH(MissionSettings::from_config(c, "mission"),
                    Catch::StartsWith("mission.follow.fence_margin_m"));
  c.set("mission.type", "hover");  // not a follow mission: the margin is not checked
  CHECK_NOTHROW(MissionSettings::from_config(c, "mission"));
  c.set("mission.follow.yaw", "sideways");
  CHECK_THROWS_WITH(MissionSettings::from_config(c, "mission"),
                    Catch::StartsWith("mission.follow.yaw"));
}

TEST_CASE("follow - default.yaml documents every follow key with the built-in default") {
  const auto c = config::Config::from_file(QUADTRACK_SOURCE_DIR "/config/default.yaml");
  const auto m = MissionSettings::from_config(c, "mission");
  const FollowSettings d;
  const FollowSettings& f = m.follow;
  CHECK(f.tracker == d.tracker);
  CHECK(f.offset_m == d.offset_m);
  CHECK(f.offset_frame == d.offset_frame);
  CHECK(f.yaw == d.yaw);
  CHECK(f.yaw_rad == d.yaw_rad);
  CHECK(f.limits.max_speed_mps == d.limits.max_speed_mps);
  CHECK(f.limits.max_accel_mps2 == d.limits.max_accel_mps2);
  CHECK(f.limits.gain_per_s == d.limits.gain_per_s);
  CHECK(f.max_yaw_rate_rad_s == d.max_yaw_rate_rad_s);
  CHECK(f.predict_s == d.predict_s);
  CHECK(f.stale_s == d.stale_s);
  CHECK(f.lost_grace_s == d.lost_grace_s);
  CHECK(f.fence_margin_m == d.fence_margin_m);
  CHECK(f.filter.position_noise_m == d.filter.position_noise_m);
  CHECK(f.filter.yaw_noise_rad == d.filter.yaw_noise_rad);
  CHECK(f.filter.accel_noise == d.filter.accel_noise);
  CHECK(f.filter.yaw_accel_noise == d.filter.yaw_accel_noise);
  CHECK(f.filter.reset_jump_m == d.filter.reset_jump_m);
  CHECK(f.filter.reset_gap_s == d.filter.reset_gap_s);
  CHECK(f.fence.min == d.fence.min);
  CHECK(f.fence.max == d.fence.max);
  for (const char* key : {"mission.follow.tracker", "mission.follow.offset_m",
                          "mission.follow.max_speed_mps", "mission.follow.filter.accel_noise"}) {
    INFO(key);
    CHECK(c.has(key));
  }
  CHECK_NOTHROW(c.reject_unknown({"mission.follow"}));
}
