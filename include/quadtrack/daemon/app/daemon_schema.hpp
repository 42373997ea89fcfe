// Every config schema quadtrackd reads, where it reads it; printed by
// `quadtrackd --print-schema` (config/schema_json.hpp).
#pragma once

#include <string>
#include <vector>

#include "quadtrack/config/schema.hpp"

namespace quadtrack::daemon {

std::vector<config::Mount> daemon_schema();

}  // namespace quadtrack::daemon
