// The reconnect matrix of issue 24 through the whole flight loop (session,
// supervisor, controller, fake drone) on the virtual clock: for each pause
// length, airborne or landed, a drone that kept its configuration or came
// back in bootstrap, navdata only or both directions, the link state, the
// command kind that reaches the drone, the supervisor state - and a take-off
// that works afterwards.
#include <catch2/catch.hpp>
#include <chrono>

#include <string_view>

#include "flight_loop_world.hpp"
#include "quadtrack/ardrone/at_parser.hpp"
#include "quadtrack/daemon/reason_text.hpp"

using namespace quadtrack;
using namespace quadtrack::test::flight_world;
using ardrone::LinkState;

namespace {

struct Pause {
  std::chrono::milliseconds length;
  bool airborne;
  bool bootstrap_after_drop;
  bool both_directions;
};

config::Config matrix_config(const Pause& p) {
  config::Config c = test_config();
  c.set("sim.drone.bootstrap_after_drop", p.bootstrap_after_drop ? "true" : "false");
  return c;
}

// Progressive (motion) PCMDs among the AT datagrams the drone heard.
struct AtTally {
  std::size_t motion = 0, hover = 0;
  void count(const ardrone::SessionOutput& o) {
    for (const auto& batch : o.datagrams()) {
      ardrone::AtDatagramReader reader(batch.view());
      ardrone::AtCommand command;
      for (ardrone::AtParseStatus st; (st = reader.next(command)) != ardrone::AtParseStatus::kEnd;)
        if (st == ardrone::AtParseStatus::kOk && command.type == ardrone::AtCommandType::kPcmd)
          ++(command.pcmd().is_hover() ? hover : motion);
    }
  }
};

bool ready(const World& w) { return w.session.status().link == LinkState::kReady; }

void run_case(const Pause& p) {
  const auto length = p.length;
  const bool airborne = p.airborne, bootstrap = p.bootstrap_after_drop, both = p.both_directions;
  CAPTURE(length.count(), airborne, bootstrap, both);

  const config::Config cfg = matrix_config(p);
  World w(false, SupervisorSettings::from_config(cfg), cfg, "square");
  AtTally heard;
  w.sent = [&](const ardrone::SessionOutput& o) {
    if (w.drone_hears) heard.count(o);
  };
  // The state shown never says flying while the session can send only hover;
  // the supervisor flies only on a ready link.
  std::size_t flying_without_motion = 0, supervisor_flying_unready = 0;
  w.observe = [&](const FlightLoopOutput& out) {
    const auto& s = w.session.status();
    const bool motion = s.link == LinkState::kReady && !s.degraded;
    if (std::string_view(shown_state(out.supervisor.state, s)) == "flying" && !motion)
      ++flying_without_motion;
    if (out.supervisor.state == SupervisorState::kFlying && s.link != LinkState::kReady)
      ++supervisor_flying_unready;
  };
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanded; }, 10s));
  if (airborne) {
    w.step(SupervisorRequest::kTakeoff);
    REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFlying; }, 10s));
    w.run_until([] { return false; }, 500ms);
    REQUIRE(w.drone.last_pcmd_progressive());
  }

  w.navdata_on = false;
  w.drone_hears = !both;
  w.run_until([] { return false; }, length);
  w.navdata_on = true;
  w.drone_hears = true;
  // Meanwhile: hovering on the fault, or landing once it outlasted its grace.
  if (airborne && length >= 1000ms && length <= 2300ms)
    CHECK(w.out.supervisor.fault != TransitionReason::kNone);
  if (airborne && length >= 3000ms) CHECK(w.state() == SupervisorState::kLanding);

  // Back: either under control again (ready, flying, motion reaching the
  // drone) or landed by the supervisor's rules (navdata_stale + grace).
  heard = AtTally{};
  const auto recovered = [&] {
    return ready(w) && w.state() == SupervisorState::kFlying && heard.motion > 0 &&
           w.drone.last_pcmd_progressive();
  };
  const auto landed = [&] {
    return w.state() == SupervisorState::kLanded &&
           w.drone.vehicle().truth().mode == sim::VehicleMode::kLanded;
  };
  if (airborne) {
    REQUIRE(w.run_until([&] { return recovered() || landed(); }, 15s));
    // navdata_stale_ms 500 + navdata_grace_ms 2000: shorter pauses recover
    // when the drone kept its configuration; longer ones land.
    const bool kept = !bootstrap || length <= 2000ms || (!both && length <= 4000ms);
    if (length <= 1000ms || (length == 2300ms && kept)) CHECK(recovered());
    if (length >= 3000ms) CHECK(landed());
  } else {
    REQUIRE(w.run_until([&] { return ready(w); }, 10s));
    CHECK(w.state() == SupervisorState::kLanded);
  }
  CHECK(flying_without_motion == 0);
  CHECK(supervisor_flying_unready == 0);

  // A take-off works afterwards (after a landing if it flew on).
  if (w.state() == SupervisorState::kFlying) {
    w.step(SupervisorRequest::kLand);
    REQUIRE(w.run_until(landed, 15s));
  }
  REQUIRE(w.run_until([&] { return ready(w); }, 10s));
  w.step(SupervisorRequest::kTakeoff);
  CHECK_FALSE(w.out.supervisor.request_refused);
  heard = AtTally{};
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFlying; }, 15s));
  w.run_until([] { return false; }, 500ms);
  CHECK(heard.motion > 0);
  CHECK(w.drone.vehicle().airborne());
}

}  // namespace

TEST_CASE("reconnect matrix: in the air - pause x drone behaviour x direction - through the loop") {
  const auto length = GENERATE(400ms, 1000ms, 2300ms, 3000ms, 6000ms);
  const bool bootstrap = GENERATE(false, true);
  const bool both = GENERATE(false, true);
  run_case({length, true, bootstrap, both});
}

TEST_CASE("reconnect matrix: on the ground - pause x drone behaviour x direction - then take-off") {
  const auto length = GENERATE(400ms, 2300ms, 6000ms);
  const bool bootstrap = GENERATE(false, true);
  const bool both = GENERATE(false, true);
  run_case({length, false, bootstrap, both});
}

TEST_CASE("first command: control starts with the controller's command - never an all-zero PCMD") {
  // docs/protocols/ardrone.md §7 step 9: at take-off and after a recovery the
  // first PCMD with the progressive flag carries a solved command; a command
  // of exactly zero goes as hover (flag 0), the drone's own position hold.
  const config::Config cfg = test_config();
  World w(false, SupervisorSettings::from_config(cfg), cfg, "square");
  std::size_t motion = 0, zero_motion = 0;
  w.sent = [&](const ardrone::SessionOutput& o) {
    for (const auto& batch : o.datagrams()) {
      ardrone::AtDatagramReader reader(batch.view());
      ardrone::AtCommand command;
      for (ardrone::AtParseStatus st; (st = reader.next(command)) != ardrone::AtParseStatus::kEnd;) {
        if (st != ardrone::AtParseStatus::kOk || command.type != ardrone::AtCommandType::kPcmd)
          continue;
        const ardrone::Pcmd p = command.pcmd();
        if (p.is_hover()) continue;
        ++motion;
        if (p.roll == 0 && p.pitch == 0 && p.gaz == 0 && p.yaw == 0) ++zero_motion;
      }
    }
  };
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kLanded; }, 10s));
  w.step(SupervisorRequest::kTakeoff);
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFlying; }, 10s));
  w.run_until([] { return false; }, 1s);
  w.navdata_on = false;  // a pause that recovers
  w.run_until([] { return false; }, 1000ms);
  w.navdata_on = true;
  REQUIRE(w.run_until([&] { return w.state() == SupervisorState::kFlying; }, 5s));
  w.run_until([] { return false; }, 1s);
  INFO("progressive PCMDs " << motion << ", of them all zero " << zero_motion);
  CHECK(motion > 20);
  CHECK(zero_motion == 0);
}
