#include "quadtrack/daemon/app/daemon_schema.hpp"

#include <nlohmann/json.hpp>

#include "quadtrack/ardrone/session/session_schema.hpp"
#include "quadtrack/control/controller_schema.hpp"
#include "quadtrack/control/follow/follow_schema.hpp"
#include "quadtrack/control/follow/geofence_schema.hpp"
#include "quadtrack/control/mission_schema.hpp"
#include "quadtrack/control/nmpc/nmpc_schema.hpp"
#include "quadtrack/control/tpc_schema.hpp"
#include "quadtrack/daemon/frame_check_schema.hpp"
#include "quadtrack/daemon/io/control_socket_schema.hpp"
#include "quadtrack/daemon/io/daemon_io_schema.hpp"
#include "quadtrack/daemon/process_schema.hpp"
#include "quadtrack/daemon/supervisor_schema.hpp"
#include "quadtrack/estimation/estimator_schema.hpp"
#include "quadtrack/model/model_schema.hpp"

namespace quadtrack::daemon {

std::vector<config::Mount> daemon_schema() {
  // clang-format off
  return {
      {"model", &model::kModelSchema},
      {"control", &control::kControllerSchema},
      {"control.estimator", &estimation::kEstimatorSchema},
      {"control.estimator.jump_gate", &estimation::kJumpGateSchema},
      {"control.nmpc", &control::kNmpcSchema},
      {"control.tpc", &control::kTpcSchema},
      {"drone", &ardrone::kSessionSchema},
      {"drone.limits", &ardrone::kFlightLimitsSchema},
      {"daemon", &kControlSocketSchema},
      {"daemon", &kProcessSchema},
      {"supervisor", &kSupervisorSchema},
      {"supervisor.frame_check", &kFrameCheckSchema},
      {"failsafe", &kFailsafeSchema},
      {"geofence", &control::kGeofenceSchema},
      {"mission", &control::kMissionSchema},
      {"mission.follow", &control::kFollowSchema},
      {"mission.identify", &control::kIdentifySchema},
      {"logging", &kFlightLogSchema},
      {"telemetry", &kTelemetrySchema},
  };
  // clang-format on
}

namespace {

nlohmann::json default_of(const config::Key& key) {
  using config::KeyType;
  switch (key.type) {
    case KeyType::kBool:
      return key.number != 0;
    case KeyType::kInt:
      return static_cast<int>(key.number);
    case KeyType::kNumber:
      return key.number;
    case KeyType::kNumbers:
      return std::vector<double>(key.list.begin(), key.list.begin() + key.list_size);
    case KeyType::kString:
    case KeyType::kPath:
    case KeyType::kEnum:
      return std::string(key.text);
  }
  return nullptr;
}

}  // namespace

std::string schema_json(const std::vector<config::Mount>& mounts) {
  using config::KeyType;
  nlohmann::json keys = nlohmann::json::array();
  for (const auto& mount : mounts) {
    for (const config::Key& key : mount.schema->keys) {
      nlohmann::json row = {{"key", mount.prefix + "." + std::string(key.name)},
                            {"type", config::to_string(key.type)},
                            {"default", default_of(key)}};
      if (key.type == KeyType::kInt) {
        row["min"] = static_cast<int>(key.min);
        row["max"] = static_cast<int>(key.max);
      } else if (key.type == KeyType::kNumber || key.type == KeyType::kNumbers) {
        row["min"] = key.min;
        row["max"] = key.max;
      }
      if (!key.bounds.empty()) row["bounds"] = std::string(key.bounds);
      if (key.type == KeyType::kEnum) {
        nlohmann::json choices = nlohmann::json::array();
        for (const auto choice : config::choices_of(key)) choices.push_back(std::string(choice));
        row["choices"] = choices;
      }
      row["unit"] = std::string(key.unit);
      row["doc"] = std::string(key.doc);
      row["component"] = std::string(mount.schema->component);
      keys.push_back(row);
    }
  }
  return nlohmann::json({{"keys", keys}}).dump(1) + "\n";
}

}  // namespace quadtrack::daemon
