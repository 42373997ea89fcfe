// The flight supervisor: which flight the daemon asks for, and what the
// controller may do, from the health of every input. A pure state machine:
// no I/O, no clock of its own (time comes in), no allocation; the daemon runs
// it every loop tick, the tests run it on a virtual clock.
//
//   init -> landed -> taking_off -> flying (hold | mission) -> landing -> landed
//   plus emergency (motors cut) and failsafe (hovering on a fault, PCMD flag 0,
//   landing when the fault outlasts its grace period).
//
// Failsafes (thresholds in SupervisorSettings): mocap stale -> hover, land after
// mocap_grace_s; navdata lost -> hover, land after navdata_grace_s; battery
// below battery_land_pct -> land; outside the geofence -> hover, land after
// geofence_grace_s; controller fault (solver or estimate) -> hover, land after
// controller_grace_s; mocap frame mismatch in flight -> hover, land after
// frame_mismatch_grace_s (latched: it never recovers). A fault that clears within its grace period returns to
// flying, holding where the drone is. A mission that aborts (a follow
// mission's target lost beyond its grace period) lands. A mission starts only with mocap and
// navdata healthy and the drone reporting flying. Every transition is
// reported once, with its reason.
#pragma once

#include <array>
#include <cstdint>

#include "quadtrack/ardrone/session/session_status.hpp"
#include "quadtrack/common/clock.hpp"
#include "quadtrack/control/reference/reference.hpp"
#include "quadtrack/daemon/supervisor_settings.hpp"

namespace quadtrack::daemon {

enum class SupervisorState : std::uint8_t {
  kInit,  // waiting for the link and the first navdata
  kLanded,
  kTakingOff,  // take-off requested, waiting for the drone to report flying
  kFlying,     // under the controller: hold or mission
  kLanding,    // land requested, waiting for the drone to report landed
  kEmergency,  // motors cut (requested, or the drone's own); leave with reset
  kFailsafe,   // hovering (PCMD flag 0) on a fault; lands if it lasts
};
inline constexpr std::size_t kSupervisorStateCount = 7;
const char* to_string(SupervisorState state);

// What the drone says it is doing (from navdata: the demo block's ctrl_state
// and the emergency bit); kUnknown without navdata.
enum class DroneState : std::uint8_t {
  kUnknown,
  kLanded,
  kTakingOff,
  kFlying,
  kLanding,
  kEmergency
};
const char* to_string(DroneState state);

enum class ControllerVerdict : std::uint8_t { kOk, kSolverFault, kNotConverged, kEstimateFault };

enum class SupervisorRequest : std::uint8_t {
  kNone,
  kTakeoff,
  kLand,
  kHold,     // hold where the drone is
  kMission,  // fly the selected mission (the daemon resolved its name)
  kEmergency,
  kReset,  // leave emergency (clears the drone's emergency bit)
};
const char* to_string(SupervisorRequest request);
// Take-off, hold or mission: a request to fly (refused where nothing may fly).
bool flight_request(SupervisorRequest request);

// What the controller does this tick.
enum class ControlDemand : std::uint8_t {
  kIdle,     // on the ground (or not ours): no command, PCMD flag 0
  kHover,    // airborne, PCMD flag 0: the drone's own position hold
  kHold,     // NMPC to hold_target
  kMission,  // NMPC along the mission reference
};
const char* to_string(ControlDemand demand);

enum class TransitionReason : std::uint8_t {
  kNone,
  kLinkUp,                 // init: first navdata
  kDroneLanded,            // the drone reports landed
  kDroneAirborne,          // the drone reports flying (take-off done, or found airborne)
  kDroneEmergency,         // the drone reports emergency by itself
  kDroneLandedUnexpected,  // landed by itself while we flew it (its own low battery?)
  kOperatorTakeoff,
  kOperatorLand,
  kOperatorHold,
  kOperatorMission,
  kOperatorEmergency,
  kOperatorReset,
  kAutostart,
  kMissionStarted,       // reached the start point: mission time 0
  kMissionStartedWide,   // not at the start point by mission_start_timeout_s, but within
                         // mission_start_wide_radius_m: started from there
  kMissionStartTimeout,  // not within the wide radius by then: holding (autostart: landing)
  kMissionComplete,      // autostart: the mission ended, landing
  kTakeoffTimeout,
  kShutdown,
  kMocapStale,
  kNavdataLost,
  kBatteryLow,
  kGeofence,
  kSolverFault,
  kSolverNotConverged,
  kEstimateFault,
  kRecovered,       // the fault cleared within its grace period: holding
  kDroneNotFlying,  // the drone does not report flying (a mission needs it)
  kTargetLost,      // a follow mission's target stayed stale past its grace period: landing
  // The drone link cannot carry motion (reconnecting, configuring, or navdata
  // late enough that the session sends only hover): hover, land after
  // navdata_grace_s. Also why a take-off waits on the ground.
  kLinkRecovering,
  kConfigNotAcknowledged,  // the drone did not acknowledge a CONFIG: no take-off (the key: status)
  kNotFlying,              // a mission (or hold) needs the drone in the air: take off first
  kNotInEmergency,         // reset outside emergency: nothing to reset
  kFrameGround,     // take-off refused: the mocap frame disagrees with the drone on the floor
  kFrameProbe,      // the post-take-off probe found the mocap frame wrong: landing
  kFrameMismatch,   // in flight, navdata and mocap velocities disagree: hover, then land
};
const char* to_string(TransitionReason reason);

struct SupervisorInput {
  TimePoint now{};
  // The session carries motion commands: connected and configured. Airborne
  // without it the drone only hovers. (Navdata late but not yet stale, the
  // session hovers too: the daemon's status shows that as link_recovering.)
  bool link_ready = false;
  bool config_failed = false;  // the session's CONFIG handshake failed (a key not acknowledged)
  DroneState drone = DroneState::kUnknown;
  bool has_navdata = false;
  double navdata_age_s = 0;
  bool has_pose = false;
  double pose_age_s = 0;
  std::array<double, 3> position{0, 0, 0};  // latest mocap position (world, m)
  double yaw_rad = 0;
  // The drone's velocity as navdata reports it (m/s, any frame: only its norm
  // is used); without it a mission starts on the distance alone.
  bool has_velocity = false;
  std::array<double, 3> velocity{0, 0, 0};
  double battery_pct = 100;  // from navdata
  ControllerVerdict controller = ControllerVerdict::kOk;
  bool mission_finished = false;  // the controller's reference is past its end
  bool mission_aborted = false;   // the mission cannot go on (its live target is lost): land
  control::Target mission_start = control::Target::Zero();  // w(0) of the selected mission
  SupervisorRequest request = SupervisorRequest::kNone;     // at most one per tick
  bool autostart = false;                                   // daemon.autostart
  bool shutdown = false;                                    // SIGTERM / SIGINT: land, then exit
  // The mocap-frame checks (frame_check.hpp); the defaults let everything fly.
  bool frame_ground_ok = true;      // landed: the mocap pose agrees with the drone on the floor
  bool frame_probe_done = true;     // taking off: the probe passed (or there is none)
  bool frame_probe_failed = false;  // taking off: the probe found the frame wrong
  bool frame_mismatch = false;      // flying: the in-flight monitor's latched verdict
  // The mocap's velocity (world, m/s): the geofence acts on position + velocity x braking time.
  bool has_mocap_velocity = false;
  std::array<double, 3> mocap_velocity{0, 0, 0};
};

struct SupervisorOutput {
  SupervisorState state = SupervisorState::kInit;
  ControlDemand demand = ControlDemand::kIdle;
  control::Target hold_target = control::Target::Zero();
  // A request for the session, on the tick it is decided only (else kNone).
  ardrone::FlightRequest flight_request = ardrone::FlightRequest::kNone;
  bool start_mission = false;  // this tick is mission time 0
  // The transition of this tick (if any), reported once.
  bool transition = false;
  SupervisorState from = SupervisorState::kInit;
  TransitionReason reason = TransitionReason::kNone;
  // The operator request of this tick was refused (reason says why); every
  // request is either refused here or carried out (or already in effect), so
  // this is the verdict the operator gets back.
  bool request_refused = false;
  TransitionReason refused_because = TransitionReason::kNone;
  // Not refused, and not carried out now either:
  bool request_pending = false;    // sent on, carried out once the link is back (land in init)
  bool request_in_effect = false;  // nothing to do: it is so already (land on the ground)
  TransitionReason request_note = TransitionReason::kNone;  // why pending / in effect
  // Autostart would take off but may not yet (kNone otherwise): the daemon says why.
  TransitionReason autostart_waiting = TransitionReason::kNone;
  // The active fault (kNone when healthy) and how long it has lasted.
  TransitionReason fault = TransitionReason::kNone;
  double fault_s = 0;
  bool on_mission = false;    // a mission is running (or about to start at its start point)
  bool flight_ended = false;  // landed after a flight, this tick
  bool may_exit = false;      // shutdown requested and on the ground (or never flew)
};

enum class SupervisorResult : std::uint8_t {
  kSteady,      // same state as the previous tick
  kTransition,  // out.transition: log out.from -> out.state (out.reason)
};

class Supervisor {
 public:
  explicit Supervisor(const SupervisorSettings& settings = {});

  SupervisorResult update(const SupervisorInput& in, SupervisorOutput& out);

  SupervisorState state() const { return state_; }
  const SupervisorSettings& settings() const { return settings_; }

 private:
  struct Health {
    bool mocap = false, navdata = false, battery = false, inside = false, link = false;
    TransitionReason fault = TransitionReason::kNone;  // highest priority airborne fault
  };
  Health assess(const SupervisorInput& in) const;
  double grace_s(TransitionReason fault) const;
  void enter(SupervisorState next, TransitionReason reason, const SupervisorInput& in,
             SupervisorOutput& out);
  void hold_here(const SupervisorInput& in);
  void refuse(TransitionReason why, SupervisorOutput& out);
  TransitionReason link_blocks(const SupervisorInput& in) const;
  void adopt_airborne(const SupervisorInput& in, const Health& h, SupervisorOutput& out);
  void update_landed(const SupervisorInput& in, const Health& h, SupervisorOutput& out);
  void update_flying(const SupervisorInput& in, const Health& h, SupervisorOutput& out);
  void update_failsafe(const SupervisorInput& in, const Health& h, SupervisorOutput& out);
  void begin_landing(TransitionReason reason, const SupervisorInput& in, SupervisorOutput& out);

  SupervisorSettings settings_;
  SupervisorState state_ = SupervisorState::kInit;
  TimePoint state_since_{};
  TimePoint failsafe_since_{};
  TransitionReason fault_ = TransitionReason::kNone;
  TimePoint last_land_request_{};
  control::Target hold_target_ = control::Target::Zero();
  bool mission_pending_ = false;  // fly the mission once at its start point
  bool approach_timed_ = false;   // approach_since_ holds when the flight to it began
  TimePoint approach_since_{};
  bool mission_running_ = false;
  // The mission a failsafe interrupted (resume_mission): running or on its way to the start.
  bool interrupted_running_ = false;
  bool interrupted_pending_ = false;
  bool autostart_used_ = false;    // autostart flies once
  bool autostart_flight_ = false;  // this flight was the autostart's: land when it ends
  bool flew_ = false;              // took off since the last landing
  bool reset_pending_ = false;     // emergency: a reset came, waiting for the bit to clear
  bool init_land_ = false;         // a land came in init: found airborne, it lands
};

}  // namespace quadtrack::daemon
