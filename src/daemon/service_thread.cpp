#include "service_thread.hpp"

#include <spdlog/spdlog.h>

#include <asio/executor_work_guard.hpp>
#include <asio/post.hpp>
#include <cstring>

#include "quadtrack/daemon/io/control_protocol.hpp"

namespace quadtrack::daemon {

namespace {

constexpr Duration kServicePeriod = std::chrono::milliseconds(100);
constexpr Duration kStatusLinePeriod = std::chrono::seconds(1);  // STATUS= at most this often

}  // namespace

ServiceThread::ServiceThread(const DaemonSettings& settings, SystemdNotifier& notifier,
                             RequestRelay& relay, FlightThread& flight, FlightShared& shared)
    : settings_(settings),
      notifier_(notifier),
      relay_(relay),
      flight_(flight),
      shared_(shared),
      mocap_watch_(settings.mocap,
                   MocapWatchSettings{std::chrono::seconds(2),
                                      static_cast<std::uint64_t>(settings.warn_mocap_attempts),
                                      std::chrono::seconds(10)}),
      period_(kServicePeriod) {
  control_.emplace(io_, settings.control,
                   [this](const OperatorRequest& request) { return handle(request); });
  telemetry_.emplace(io_, settings.telemetry);
  const Duration watchdog = notifier.watchdog_interval();
  // Progress must show within each watchdog interval.
  if (watchdog > Duration::zero()) period_ = std::min<Duration>(kServicePeriod, watchdog / 2);
}

void ServiceThread::start_socket() { control_->start(); }

void ServiceThread::run() {
  telemetry_->start([this] { return shared_.status.load(); });
  const TimePoint now = Clock::now();
  next_watchdog_ = now;
  next_status_line_ = now;
  schedule(now);
  auto guard = asio::make_work_guard(io_);
  io_.run();
}

void ServiceThread::stop() {
  asio::post(io_, [this] {
    timer_.cancel();
    telemetry_->stop();
    control_->stop();
    io_.stop();
  });
}

void ServiceThread::schedule(TimePoint from) {
  timer_.expires_at(from + period_);
  timer_.async_wait([this](const asio::error_code& error) {
    if (!error) housekeeping();
  });
}

void ServiceThread::housekeeping() {
  const TimePoint now = Clock::now();
  const Duration watchdog = notifier_.watchdog_interval();
  if (watchdog > Duration::zero() && now >= next_watchdog_) {
    // Only while the control loop moves: a stuck flight thread gets restarted.
    notifier_.watchdog_if_progress(shared_.progress.load(std::memory_order_relaxed));
    next_watchdog_ = now + watchdog;
  }
  const DaemonStatus s = shared_.status.load();
  if (notifier_.enabled() &&
      (now >= next_status_line_ || std::strncmp(s.state, status_state_, sizeof s.state) != 0)) {
    char line[256];
    format_summary(s, line, sizeof line);
    notifier_.status(line);
    std::memcpy(status_state_, s.state, sizeof s.state);
    next_status_line_ = now + kStatusLinePeriod;
  }
  watch_mocap(now);
  schedule(now);
}

void ServiceThread::watch_mocap(TimePoint now) {
  const mocap::VrpnClient& mocap = flight_.mocap();
  const mocap::PoseStatus pose = mocap.status(0, now);
  const mocap::IgnoredTrackers ignored = mocap.ignored_trackers();
  MocapWatchInput w;
  w.now = now;
  w.state = mocap.state();
  w.has_pose = pose.valid;
  w.pose_age_s = pose.age_s;
  w.attempts = connection_attempts(mocap.counters());
  w.ignored = &ignored;
  std::string no_report, unreachable;
  mocap_watch_.update(w, no_report, unreachable);
  if (!no_report.empty()) spdlog::warn("{}", no_report);
  if (!unreachable.empty()) spdlog::warn("{}", unreachable);
}

// One request from the control socket. Flight requests go to the flight
// thread, and the reply is the supervisor's verdict on them (accepted, or
// refused with its reason), not just that they arrived; status answers from
// the latest snapshot.
std::string ServiceThread::handle(const OperatorRequest& request) {
  if (request.command == OperatorCommand::kStatus) return reply_ok(shared_.status.load());
  int mission = -1;
  if (request.command == OperatorCommand::kMission) {
    mission = flight_.loop().find_mission(request.mission);  // names are fixed after start-up
    if (mission < 0) return reply_error(unknown_mission(request.mission));
  }
  return relay_.ask(supervisor_request(request.command), mission);
}

// "unknown mission 'x' (missions: square, figure8)": the names that exist.
std::string ServiceThread::unknown_mission(const char* name) const {
  std::string text = "unknown mission '";
  text.append(name, ::strnlen(name, sizeof(OperatorRequest::mission)));
  text += "' (missions: ";
  const FlightLoop& loop = flight_.loop();
  for (std::size_t i = 0; i < loop.mission_count(); ++i) {
    if (i > 0) text += ", ";
    text += loop.mission_name(i);
  }
  return text + ")";
}

}  // namespace quadtrack::daemon
