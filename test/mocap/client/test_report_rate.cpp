// The report rate estimator on injected timestamps: the bound sits at the
// true rate (a smoothed mean of exact intervals), not at "somewhere sane".
#include <catch2/catch.hpp>
#include <chrono>

#include "quadtrack/mocap/client/report_rate.hpp"

using quadtrack::TimePoint;
using quadtrack::mocap::detail::ReportRate;
using namespace std::chrono_literals;

TEST_CASE("report rate: exact intervals give the exact rate") {
  ReportRate rate;
  TimePoint t = TimePoint{} + 1000s;
  rate.on_report(t);
  CHECK(rate.rate_hz() == 0.0);  // one report: no interval yet
  for (int i = 0; i < 50; ++i) rate.on_report(t += 10ms);
  CHECK(rate.rate_hz() == Approx(100.0).epsilon(1e-9));
  for (int i = 0; i < 200; ++i) rate.on_report(t += 4ms);
  CHECK(rate.rate_hz() == Approx(250.0).epsilon(1e-6));  // follows a rate change
}

TEST_CASE("report rate: jittered intervals average to the true rate") {
  ReportRate rate;
  TimePoint t = TimePoint{} + 1000s;
  rate.on_report(t);
  for (int i = 0; i < 400; ++i) rate.on_report(t += (i % 2 == 0) ? 8ms : 12ms);
  // Alternating 8/12 ms around 10 ms: the smoothed interval stays within
  // 0.1 * 2 ms / (2 - 0.1) of 10 ms, so the rate within 1.1 % of 100 Hz.
  CHECK(rate.rate_hz() == Approx(100.0).epsilon(0.011));
}

TEST_CASE("report rate: the interval across a new link is not a report interval") {
  ReportRate rate;
  TimePoint t = TimePoint{} + 1000s;
  rate.on_report(t);
  for (int i = 0; i < 50; ++i) rate.on_report(t += 10ms);
  rate.new_link();
  rate.on_report(t += 3s);  // the outage
  CHECK(rate.rate_hz() == Approx(100.0).epsilon(1e-9));
  rate.on_report(t += 10ms);
  CHECK(rate.rate_hz() == Approx(100.0).epsilon(1e-9));
  CHECK(rate.last_report() == t);
}
