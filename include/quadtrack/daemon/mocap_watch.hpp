// The operator's view of the mocap link: two conditions that a counter alone
// does not make visible, each reported as a warning that says what to do,
// when it starts and then every `repeat` while it lasts (rate-limited):
//
// - linked to the VRPN server, but no report for the configured tracker and
//   sensor for `no_report` (a misspelt rigid-body name, a wrong sensor, a body
//   not tracked): names the trackers and sensors the server did report;
// - the server still unreachable after `warn_after_attempts` attempts since
//   the last link (call-back requests unanswered, TCP connections refused).
//
// Pure: the daemon's service thread feeds it the client's thread-safe
// snapshots on virtual or real time and logs what it returns.
#pragma once

#include <cstdint>
#include <string>

#include "quadtrack/common/clock.hpp"
#include "quadtrack/mocap/client_settings.hpp"
#include "quadtrack/mocap/client_status.hpp"

namespace quadtrack::daemon {

struct MocapWatchSettings {
  Duration no_report = std::chrono::seconds(2);
  std::uint64_t warn_after_attempts = 5;  // daemon.warn_mocap_attempts
  Duration repeat = std::chrono::seconds(10);
};

struct MocapWatchInput {
  TimePoint now{};
  mocap::LinkState state = mocap::LinkState::kStopped;
  bool has_pose = false;       // subscription 0 ever reported
  double pose_age_s = 0;       // age of its newest pose
  std::uint64_t attempts = 0;  // monotonic: call-back requests + failed connects + time-outs
  const mocap::IgnoredTrackers* ignored = nullptr;  // what the server reported that we ignore
};

// Client counters -> MocapWatchInput::attempts.
std::uint64_t connection_attempts(const mocap::ClientCounters& counters);

class MocapWatch {
 public:
  MocapWatch(const mocap::ClientSettings& client, const MocapWatchSettings& settings);

  // The warnings due at this call ("" when none): at most one of each.
  void update(const MocapWatchInput& in, std::string& no_report, std::string& unreachable);

 private:
  mocap::ClientSettings client_;
  MocapWatchSettings settings_;
  bool linked_ = false;
  TimePoint linked_since_{};
  std::uint64_t attempts_at_link_ = 0;
  bool has_attempts_base_ = false;
  bool no_report_active_ = false;
  TimePoint no_report_last_{};
  bool unreachable_active_ = false;
  TimePoint unreachable_last_{};
};

}  // namespace quadtrack::daemon
