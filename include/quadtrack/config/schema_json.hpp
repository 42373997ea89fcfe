// The mounted config schemas as one JSON document, for `quadtrackd
// --print-schema` and `quadtrack-sim --print-schema` (and the Python tools
// that read them):
//   {"keys": [{"key": "control.tpc.x.kp", "type": "number", "default": 2.0, "min": 0.0,
//              "max": 100.0, "unit": "", "doc": "...", "component": "..."}, ...]}
// (`choices` for an enum; `bounds` for a range that depends on another key, min
// and max then the outer one; no min and max for a type without a range).
// Written here, without a JSON library, so that the config layer needs none.
#pragma once

#include <string>
#include <vector>

#include "quadtrack/config/schema.hpp"

namespace quadtrack::config {

std::string schema_json(const std::vector<Mount>& mounts);

}  // namespace quadtrack::config
