#include "quadtrack/daemon/app/daemon_schema.hpp"

#include "quadtrack/ardrone/session/session_schema.hpp"
#include "quadtrack/control/control_mounts.hpp"
#include "quadtrack/control/follow/geofence_schema.hpp"
#include "quadtrack/daemon/frame_check_schema.hpp"
#include "quadtrack/daemon/io/control_socket_schema.hpp"
#include "quadtrack/daemon/io/daemon_io_schema.hpp"
#include "quadtrack/daemon/process_schema.hpp"
#include "quadtrack/daemon/supervisor_schema.hpp"
#include "quadtrack/mocap/mocap_schema.hpp"

namespace quadtrack::daemon {

std::vector<config::Mount> daemon_schema() {
  std::vector<config::Mount> mounts = control::control_mounts();
  // clang-format off
  const std::vector<config::Mount> own = {
      {"drone", &ardrone::kSessionSchema},
      {"drone.limits", &ardrone::kFlightLimitsSchema},
      {"daemon", &kControlSocketSchema},
      {"daemon", &kProcessSchema},
      {"supervisor", &kSupervisorSchema},
      {"supervisor.frame_check", &kFrameCheckSchema},
      {"failsafe", &kFailsafeSchema},
      {"geofence", &control::kGeofenceSchema},
      {"mocap", &mocap::kClientSchema},
      {"mocap.frame", &mocap::kFrameSchema},
      {"logging", &kFlightLogSchema},
      {"telemetry", &kTelemetrySchema},
  };
  // clang-format on
  mounts.insert(mounts.end(), own.begin(), own.end());
  return mounts;
}

}  // namespace quadtrack::daemon
