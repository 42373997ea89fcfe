// The keys of the AR.Drone session (drone.*): the one place their defaults,
// ranges and units are written (config/schema.hpp). Its flight limits
// (drone.limits.*) have their table in model/flight_limits_schema.hpp.
#pragma once

#include "quadtrack/config/schema.hpp"
#include "quadtrack/model/flight_limits_schema.hpp"

namespace quadtrack::ardrone {

inline constexpr config::Key kSessionKeys[] = {
    config::text("host", "192.168.1.1", "IPv4 address of the drone; never a host name"),
    config::integer("at_port", 5556, 1, 65535, "", "the drone's AT command port"),
    config::integer("navdata_port", 5554, 1, 65535, "", "the drone's navdata port"),
    config::text("local_address", "0.0.0.0", "local sockets bind here, on ephemeral ports"),
    config::integer("period_ms", 30, 5, 200, "ms", "REF + PCMD send period"),
    config::within(config::integer("min_at_interval_ms", 5, 0, 200, "ms", "AT send-rate ceiling"),
                   "[0, period_ms]"),
    config::integer("trigger_interval_ms", 200, 10, 5000, "ms",
                    "navdata trigger repeat while none arrives"),
    config::integer("connect_timeout_ms", 5000, 100, 600000, "ms",
                    "then report no navdata (and keep trying)"),
    config::integer("link_degraded_ms", 300, 50, 10000, "ms",
                    "navdata silent this long: hover, re-trigger"),
    config::within(
        config::integer("link_lost_ms", 2000, 50, 60000, "ms", "then re-establish the session"),
        "[link_degraded_ms, 60000]"),
    config::integer("command_timeout_ms", 250, 10, 10000, "ms",
                    "an older setpoint decays to hover"),
    config::integer("config_ack_timeout_ms", 1000, 50, 10000, "ms",
                    "per CONFIG: ACK set, then ACK cleared"),
    config::integer("config_retries", 2, 0, 10, "", "resends of an unacknowledged CONFIG"),
    config::integer("takeoff_start_timeout_ms", 1500, 100, 30000, "ms",
                    "REF takeoff -> TAKING OFF"),
    config::within(config::integer("takeoff_timeout_ms", 8000, 100, 60000, "ms", "-> HOVERING"),
                   "[takeoff_start_timeout_ms, 60000]"),
    config::integer("land_timeout_ms", 8000, 100, 60000, "ms", "REF land -> LANDED"),
    config::integer("emergency_timeout_ms", 1000, 50, 10000, "ms",
                    "REF bit 8 held -> state bit 31 changes"),
    config::integer("min_takeoff_battery_pct", 30, 0, 100, "%",
                    "take-off refused below this navdata battery level"),
    config::flag("navdata_demo", true, "demo navdata (~15 Hz), else full navdata (~200 Hz)"),
    config::text("session_id", "5174a001", "8 hex digits; multi-config session id"),
    config::text("profile_id", "5174a002", "8 hex digits"),
    config::text("application_id", "5174a003", "8 hex digits"),
};
inline constexpr config::Schema kSessionSchema{"AR.Drone session", kSessionKeys};

// The flight limits: their table is model's (the simulator's plants read them too).
using model::kFlightLimitsSchema;

}  // namespace quadtrack::ardrone
