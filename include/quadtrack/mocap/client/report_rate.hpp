// The measured report rate of one subscription: an exponentially smoothed
// interval between receive times. The first report of a link starts it
// again (its interval spans the outage, not a report period). Driven by
// time points, so tests feed it injected timestamps.
#pragma once

#include "quadtrack/common/clock.hpp"

namespace quadtrack::mocap::detail {

class ReportRate {
 public:
  static constexpr double kSmoothing = 0.1;  // weight of a new interval

  // A report received at `now`.
  void on_report(TimePoint now) {
    if (!new_link_) {
      const double dt = seconds_since(last_, now);
      interval_s_ = interval_s_ > 0 ? (1 - kSmoothing) * interval_s_ + kSmoothing * dt : dt;
    }
    last_ = now;
    new_link_ = false;
  }
  // The next report starts a new link: its interval is not measured.
  void new_link() { new_link_ = true; }
  // 0 until two reports of one link were seen.
  double rate_hz() const { return interval_s_ > 0 ? 1.0 / interval_s_ : 0.0; }
  TimePoint last_report() const { return last_; }

 private:
  TimePoint last_{};
  double interval_s_ = 0;
  bool new_link_ = true;
};

}  // namespace quadtrack::mocap::detail
