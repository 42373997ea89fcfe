#include "quadtrack/daemon/flight_core.hpp"

#include <stdexcept>

namespace quadtrack::daemon {

FlightCore::FlightCore(std::unique_ptr<FlightLoop> loop, const ardrone::SessionSettings& session,
                       Duration idle_period)
    : loop_(std::move(loop)), driver_(session), idle_period_(idle_period) {
  if (!loop_) throw std::invalid_argument("FlightCore: no flight loop");
  deadline_period_ = loop_->settings().deadline_period();
}

void FlightCore::start(TimePoint t, ardrone::SessionOutput& out) { driver_.start(t, out); }

void FlightCore::begin_deadlines(TimePoint t) {
  if (deadline_armed_) return;
  deadline_armed_ = true;
  deadline_ = t + deadline_period_;
}

void FlightCore::on_navdata(std::span<const std::uint8_t> bytes, TimePoint t) {
  driver_.core().on_navdata(bytes, t);
}

void FlightCore::on_extra_pose(std::size_t index, const mocap::TrackedPose& pose) {
  if (index == 0 || index > kMaxExtraTrackers) return;
  in_.extra[index - 1] = pose;
  in_.has_extra[index - 1] = true;
}

const FlightLoopOutput& FlightCore::tick(const FlightTickInput& input) {
  const bool has_pose = input.cause == TickCause::kPose && input.pose != nullptr;
  // The tick's time is the pose's receive time (or the deadline itself), not
  // when its handler ran, so a replay of the capture computes the same.
  in_.now = has_pose ? input.pose->receive_time : deadline_;
  in_.started = input.started;
  in_.cause = input.cause;
  in_.has_pose = has_pose;
  if (has_pose) in_.pose = *input.pose;
  in_.session = &driver_.status();
  in_.request = input.request;
  in_.mission = input.mission;
  in_.shutdown = input.shutdown;
  in_.after_idle_wait = idle_wait_;
  loop_->update(in_, out_);
  in_.has_extra.fill(false);
  // With the session as the tick began: before the request reaches it.
  idle_wait_ = idle_deadline(out_, driver_.status());
  if (out_.flight_request != ardrone::FlightRequest::kNone) driver_.request(out_.flight_request);
  deadline_armed_ = true;
  deadline_ = out_.now + (idle_wait_ ? idle_period_ : deadline_period_);
  return out_;
}

bool FlightCore::hand_over(TimePoint t) {
  driver_.set_command(out_.command, t);
  return ardrone::claim_send_now(driver_.core(), t);
}

void FlightCore::send_now(TimePoint t, ardrone::SessionOutput& out) {
  driver_.tick(t, ardrone::SessionTickCause::kAtOnce, out);
}

void FlightCore::keepalive(TimePoint t, ardrone::SessionOutput& out) {
  driver_.tick(t, ardrone::SessionTickCause::kKeepalive, out);
}

void FlightCore::stop(TimePoint t, ardrone::SessionOutput& out) { driver_.core().stop(t, out); }

}  // namespace quadtrack::daemon
