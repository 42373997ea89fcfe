// Property test of the daemon's loop (flight_loop_world.hpp: FlightLoop,
// SessionCore and FakeDrone on a virtual clock): random operator requests and
// random faults on every input (mocap and navdata silent, poses non-finite,
// huge, jumping, stale or from the future, yaw on any branch, tick times that
// stand still, go back or jump ahead, capped solver iterations) never make
// the loop hand the session a non-finite command or a motion command outside
// [-1, 1], never put such a PCMD on the wire, and a shutdown at the end always
// lets the daemon exit with the drone on the ground and the supervisor landed
// (or in emergency if that was asked for; in init if it never flew). Seeded
// (support/property.hpp); a failure names the case's seed and how to rerun it alone.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "flight_loop_world.hpp"
#include "quadtrack/ardrone/at_parser.hpp"
#include "support/property.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using namespace std::chrono_literals;
using quadtrack::test::Draw;
using quadtrack::test::flight_world::test_config;
using quadtrack::test::flight_world::World;

namespace {

bool in_unit(double v) { return std::isfinite(v) && v >= -1.0 && v <= 1.0; }

// A fault on one input, over a window of ticks.
enum class Fault : int {
  kMocapSilent,
  kNavdataSilent,
  kPoseNotFinite,
  kPoseHuge,
  kPoseJump,
  kPoseStale,
  kYawBranch,
  kTickStill,         // dt = 0: the tick time does not move
  kTickBack,          // dt < 0
  kTickAhead,         // a huge dt (then back to the clock)
  kNavdataNotFinite,  // velocities NaN or infinite (the decoder passes float bits on)
  kNavdataHuge,       // velocities of FLT_MAX, a battery above 100 %
  kNavdataStale,      // the latest navdata stamped long ago, or in the future
  kCount,
};

struct Window {
  Fault fault = Fault::kMocapSilent;
  int from = 0, to = 0;
};

struct CaseResult {
  std::string violation;  // empty: none
  SupervisorState end = SupervisorState::kInit;
  std::uint64_t commands = 0, pcmds = 0;
  std::uint64_t motion = 0;    // commands that move the drone (not hover)
  std::uint64_t airborne = 0;  // ticks taking off .. landing
};

// Every PCMD of one session output: its four values in [-1, 1] (finite).
bool check_pcmds(const ardrone::SessionOutput& o, std::uint64_t& pcmds, std::string& why) {
  for (const auto& datagram : o.datagrams()) {
    ardrone::AtDatagramReader reader(datagram.bytes());
    ardrone::AtCommand c;
    for (ardrone::AtParseStatus s; (s = reader.next(c)) != ardrone::AtParseStatus::kEnd;) {
      if (s != ardrone::AtParseStatus::kOk) continue;
      if (c.type != ardrone::AtCommandType::kPcmd && c.type != ardrone::AtCommandType::kPcmdMag)
        continue;
      ++pcmds;
      const ardrone::Pcmd p = c.pcmd();
      if (!in_unit(p.roll) || !in_unit(p.pitch) || !in_unit(p.gaz) || !in_unit(p.yaw)) {
        why = "PCMD on the wire out of [-1, 1]: " + std::string(c.text);
        return false;
      }
    }
  }
  return true;
}

CaseResult run_case(std::uint64_t seed, const config::Config& base, int ticks) {
  Draw d(seed);
  config::Config cfg = base;
  if (d.chance(0.3)) cfg.set("control.nmpc.gmres_iterations", "1");  // capped iterations
  if (d.chance(0.2)) cfg.set("control.nmpc.init_max_iterations", "1");
  if (d.chance(0.3)) cfg.set("control.estimator.type", "differencing");
  const bool autostart = d.chance(0.3);
  SupervisorSettings sup;
  sup.resume_mission = d.chance(0.5);
  World w(autostart, sup, cfg, "square", "second");

  std::vector<Window> windows;
  for (int i = d.integer(0, 8); i > 0; --i) {
    Window win;
    win.fault = static_cast<Fault>(d.integer(0, static_cast<int>(Fault::kCount) - 1));
    win.from = d.integer(0, ticks);
    win.to = win.from + d.integer(1, d.chance(0.7) ? 30 : 400);
    windows.push_back(win);
  }
  int k = 0;
  const auto active = [&](Fault f) {
    for (const Window& win : windows)
      if (win.fault == f && k >= win.from && k < win.to) return true;
    return false;
  };
  const double jump = d.uniform(-20, 20), yaw_turns = d.integer(-20, 20);
  ardrone::SessionStatus navdata_fault;  // the session's snapshot, corrupted
  w.perturb = [&](FlightLoopInput& in) {
    const bool nan_nav = active(Fault::kNavdataNotFinite), huge_nav = active(Fault::kNavdataHuge);
    const bool stale_nav = active(Fault::kNavdataStale);
    if (nan_nav || huge_nav || stale_nav) {
      navdata_fault = *in.session;
      auto& demo = navdata_fault.navdata.demo;
      constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
      constexpr float kInf = std::numeric_limits<float>::infinity();
      constexpr float kMax = std::numeric_limits<float>::max();
      if (nan_nav) (d.chance(0.5) ? demo.vx_mm_s : demo.vy_mm_s) = d.chance(0.5) ? kNan : -kInf;
      if (nan_nav && d.chance(0.3)) demo.psi_mdeg = kNan;
      if (huge_nav) demo.vx_mm_s = demo.vy_mm_s = d.chance(0.5) ? kMax : -kMax;
      if (huge_nav && d.chance(0.3)) demo.battery_pct = 0xffffffffu;
      if (stale_nav) navdata_fault.navdata_time -= from_seconds(d.uniform(-5, 30));
      in.session = &navdata_fault;
    }
    if (in.has_pose) {
      if (active(Fault::kPoseNotFinite) && d.chance(0.5)) in.pose.position[d.integer(0, 2)] = NAN;
      if (active(Fault::kPoseNotFinite) && d.chance(0.3)) in.pose.yaw = d.bad_number();
      if (active(Fault::kPoseHuge)) in.pose.position[d.integer(0, 2)] = d.bad_number();
      if (active(Fault::kPoseJump)) in.pose.position[0] += jump;
      if (active(Fault::kPoseStale)) in.pose.receive_time -= from_seconds(d.uniform(0.2, 30));
      if (active(Fault::kYawBranch)) in.pose.yaw += 2 * std::numbers::pi * yaw_turns;
    }
    if (active(Fault::kTickStill)) in.now -= 10ms * d.integer(1, 3);
    if (active(Fault::kTickBack)) in.now -= from_seconds(d.uniform(0.05, 60));
    if (active(Fault::kTickAhead) && d.chance(0.2)) in.now += from_seconds(d.uniform(1, 1e6));
  };
  CaseResult r;
  w.observe = [&](const FlightLoopOutput& o) {
    ++r.commands;
    if (!o.command.hover) ++r.motion;
    if (o.airborne) ++r.airborne;
    if (!r.violation.empty()) return;
    const auto& u = o.command.u;
    const bool ok = u.allFinite() && (o.command.hover || u.cwiseAbs().maxCoeff() <= 1.0);
    if (!ok) {
      std::ostringstream s;
      s << "tick " << k << ": the loop handed the session u = [" << u.transpose() << "] (hover "
        << o.command.hover << "), supervisor " << to_string(o.supervisor.state) << ", controller "
        << control::to_string(o.control.result);
      r.violation = s.str();
    }
  };
  w.sent = [&](const ardrone::SessionOutput& o) {
    std::string why;
    if (r.violation.empty() && !check_pcmds(o, r.pcmds, why))
      r.violation = "tick " + std::to_string(k) + ": " + why;
  };

  const int takeoff_at = autostart ? -1 : d.integer(50, 300);
  const int shutdown_at = d.chance(0.1) ? d.integer(0, ticks) : ticks;
  for (; k < ticks && r.violation.empty(); ++k) {
    w.mocap_on = !active(Fault::kMocapSilent);
    w.navdata_on = !active(Fault::kNavdataSilent);
    SupervisorRequest request = SupervisorRequest::kNone;
    int mission = -1;
    if (k == takeoff_at) {
      request = SupervisorRequest::kTakeoff;
    } else if (d.chance(0.003)) {
      const int pick = d.integer(0, 19);
      request = pick < 7    ? SupervisorRequest::kMission
                : pick < 12 ? SupervisorRequest::kHold
                : pick < 16 ? SupervisorRequest::kTakeoff
                : pick < 18 ? SupervisorRequest::kLand
                : pick < 19 ? SupervisorRequest::kReset
                            : SupervisorRequest::kEmergency;
      mission = d.integer(-1, 1);
    }
    w.step(request, k >= shutdown_at, mission);
  }
  // The end: every fault over, a shutdown; the supervisor must come down.
  w.perturb = nullptr;
  w.mocap_on = w.navdata_on = true;
  for (int i = 0; i < 4000 && r.violation.empty() && !w.out.supervisor.may_exit; ++i)
    w.step(SupervisorRequest::kNone, true);
  r.end = w.state();
  if (r.violation.empty() && !w.out.supervisor.may_exit)
    r.violation = std::string("no exit 40 s after the shutdown: supervisor ") +
                  to_string(w.state()) + ", z = " + std::to_string(w.z()) + " m";
  else if (r.violation.empty() && w.state() != SupervisorState::kLanded &&
           w.state() != SupervisorState::kEmergency &&
           !(w.state() == SupervisorState::kInit && r.airborne == 0))
    r.violation = std::string("exit allowed in state ") + to_string(w.state());
  else if (r.violation.empty() && w.state() == SupervisorState::kLanded && w.z() > 0.05)
    r.violation = std::string("exit allowed in ") + to_string(w.state()) + " (" +
                  to_string(w.out.supervisor.reason) + ") " + std::to_string(w.z()) +
                  " m above the ground";  // (in emergency the motors are off: it falls)
  return r;
}

}  // namespace

TEST_CASE("flight loop properties: random requests and faults - finite commands in bounds") {
  const config::Config base = [] {
    auto c = test_config();
    c.set("sim.drone.battery_drain_pct_per_min", "0");
    return c;
  }();
  const std::uint64_t seed0 = quadtrack::test::property_seed();
  const int cases = quadtrack::test::property_cases(600);
  int failed = 0;
  std::uint64_t commands = 0, pcmds = 0, motion = 0, airborne = 0;
  int ends[kSupervisorStateCount] = {};
  for (int i = 0; i < cases && failed < 3; ++i) {
    const std::uint64_t seed = quadtrack::test::case_seed(seed0, i);
    // 22 s: the take-off's frame probe (about 3.5 s of hover and small moves) leaves
    // most of it to the controller.
    const CaseResult r = run_case(seed, base, 2200);
    commands += r.commands;
    pcmds += r.pcmds;
    motion += r.motion;
    airborne += r.airborne;
    ++ends[static_cast<int>(r.end)];
    if (!r.violation.empty()) {
      ++failed;
      FAIL_CHECK("case " << i << " of base seed " << seed0 << " (case seed " << seed << "; rerun: "
                         << quadtrack::test::rerun_hint(seed) << "): " << r.violation);
    }
  }
  std::ostringstream s;
  for (std::size_t i = 0; i < kSupervisorStateCount; ++i)
    if (ends[i] > 0) s << " " << to_string(static_cast<SupervisorState>(i)) << " " << ends[i];
  WARN(cases << " cases, " << commands << " commands (" << airborne << " airborne, " << motion
             << " motion), " << pcmds << " PCMDs on the wire checked; ended:" << s.str());
  CHECK(failed == 0);
  // Not vacuous: much of it flown under the controller. A fifth: each take-off's
  // frame probe (3.5 s, mostly hover) took the share from 26-28 % to 23-26 %
  // of the ticks (measured at 1500 to 2600 ticks a case).
  CHECK(motion > commands / 5);
  CHECK(pcmds > commands / 10);
}
