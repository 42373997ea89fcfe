// Every config schema quadtrackd reads, where it reads it, and the JSON of
// `quadtrackd --print-schema` (config/schema.hpp).
#pragma once

#include <string>
#include <vector>

#include "quadtrack/config/schema.hpp"

namespace quadtrack::daemon {

std::vector<config::Mount> daemon_schema();

// The mounted schemas as one JSON document:
//   {"keys": [{"key": "control.tpc.x.kp", "type": "number", "default": 2.0, "min": 0.0,
//              "max": 100.0, "unit": "", "doc": "...", "component": "..."}, ...]}
// (`choices` for an enum; `bounds` for a range that depends on another key, min
// and max then the outer one; no min and max for a type without a range).
std::string schema_json(const std::vector<config::Mount>& mounts);

}  // namespace quadtrack::daemon
