#include "quadtrack/daemon/mocap_watch.hpp"

#include <algorithm>
#include <cstdio>

#include "quadtrack/common/printable.hpp"

namespace quadtrack::daemon {

std::uint64_t connection_attempts(const mocap::ClientCounters& c) {
  return c.requests_sent + c.drop(mocap::DropReason::kConnectFailed) +
         c.drop(mocap::DropReason::kTimeout);
}

MocapWatch::MocapWatch(const mocap::ClientSettings& client, const MocapWatchSettings& settings)
    : client_(client), settings_(settings) {}

namespace {

// "'drone2' sensor 0, 'drone1' sensor 1" (", ..." when the list is cut).
std::string ignored_list(const mocap::IgnoredTrackers& ignored) {
  std::string list;
  for (std::size_t i = 0; i < ignored.count; ++i) {
    if (!list.empty()) list += ", ";
    // Names come from the server: escaped, so a peer cannot forge a log line.
    list += printable_quoted(ignored.entries[i].name, mocap::IgnoredTrackers::kNameBytes - 1);
    list += " sensor ";
    list += std::to_string(ignored.entries[i].sensor);
  }
  if (ignored.more) list += ", ...";
  return list;
}

// A condition that warns when it starts and then every `repeat` while it lasts.
bool due(bool condition, bool& active, TimePoint& last, TimePoint now, Duration repeat) {
  if (!condition) {
    active = false;
    return false;
  }
  if (active && now - last < repeat) return false;
  active = true;
  last = now;
  return true;
}

}  // namespace

void MocapWatch::update(const MocapWatchInput& in, std::string& no_report,
                        std::string& unreachable) {
  no_report.clear();
  unreachable.clear();
  const bool linked = in.state == mocap::LinkState::kLinked;
  if (!has_attempts_base_ || linked) {
    attempts_at_link_ = in.attempts;  // attempts count from the last link (or the start)
    has_attempts_base_ = true;
  }
  if (linked && !linked_) linked_since_ = in.now;
  linked_ = linked;

  const mocap::Subscription& sub = client_.subscriptions.front();
  const double silence_s = seconds_since(linked_since_, in.now);
  const double limit_s = std::chrono::duration<double>(settings_.no_report).count();
  const bool silent = linked && silence_s >= limit_s && (!in.has_pose || in.pose_age_s >= limit_s);
  if (due(silent, no_report_active_, no_report_last_, in.now, settings_.repeat)) {
    const std::string seen = in.ignored != nullptr ? ignored_list(*in.ignored) : std::string();
    char head[256];
    std::snprintf(head, sizeof head,
                  "mocap: linked to %s:%u, but no report for tracker '%s' sensor %d for %.1f s; ",
                  client_.server.host.c_str(), static_cast<unsigned>(client_.server.port),
                  sub.tracker.c_str(), static_cast<int>(sub.sensor),
                  in.has_pose ? std::min(in.pose_age_s, silence_s) : silence_s);
    no_report = head;
    if (seen.empty()) {
      no_report +=
          "the server reports no tracker at all: is the rigid body tracked, and is the "
          "server streaming it?";
    } else {
      no_report += "the server reports ";
      no_report += seen;
      no_report += ": set mocap.tracker (name@host:port) and mocap.sensor to the rigid body to fly";
    }
  }

  const std::uint64_t attempts = in.attempts - attempts_at_link_;
  const bool unreachable_now = !linked && attempts >= settings_.warn_after_attempts;
  if (due(unreachable_now, unreachable_active_, unreachable_last_, in.now, settings_.repeat)) {
    const bool callback = client_.server.mode == mocap::ConnectionMode::kCallback;
    char text[512];
    std::snprintf(text, sizeof text,
                  "mocap: VRPN server %s:%u still unreachable after %llu attempts (%s); is the "
                  "server running at that address and port (mocap.tracker)%s?",
                  client_.server.host.c_str(), static_cast<unsigned>(client_.server.port),
                  static_cast<unsigned long long>(attempts),
                  callback ? "call-back requests not answered" : "TCP connection failed",
                  callback ? ", and can it connect back to our TCP port (mocap.local_tcp_port, a "
                             "firewall)"
                           : "");
    unreachable = text;
  }
}

}  // namespace quadtrack::daemon
