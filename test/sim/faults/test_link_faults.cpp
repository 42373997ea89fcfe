// LinkFaults on a virtual clock: each fault at its rate (within statistical
// bounds), the same draws from the same seed, nothing changed when inactive.
#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <vector>

#include "quadtrack/sim/faults/link_faults.hpp"

namespace {

using namespace std::chrono_literals;
using quadtrack::TimePoint;
using quadtrack::sim::LinkFaults;
using quadtrack::sim::LinkFaultSettings;

constexpr int kCount = 20000;  // datagrams per statistical check

// A datagram that names itself: its index in the first 4 bytes, then filler.
std::vector<std::uint8_t> datagram(std::uint32_t index, std::size_t size = 64) {
  std::vector<std::uint8_t> d(size);
  for (std::size_t i = 0; i < size; ++i) d[i] = static_cast<std::uint8_t>(0x40 + i % 32);
  for (int b = 0; b < 4; ++b) d[static_cast<std::size_t>(b)] = (index >> (8 * b)) & 0xff;
  return d;
}

std::uint32_t index_of(std::span<const std::uint8_t> d) {
  std::uint32_t index = 0;
  for (int b = 0; b < 4; ++b) index |= std::uint32_t{d[static_cast<std::size_t>(b)]} << (8 * b);
  return index;
}

struct Delivery {
  std::vector<std::uint8_t> bytes;
  double sent_s = 0;
  double delivered_s = 0;
};

// Submits `count` datagrams 10 ms apart (100 Hz) and collects what comes out,
// popping every millisecond of virtual time, until the link is empty.
std::vector<Delivery> run(LinkFaults& faults, int count = kCount, std::size_t size = 64) {
  const TimePoint t0 = TimePoint{} + 1000s;
  std::vector<double> sent(static_cast<std::size_t>(count));
  std::vector<Delivery> out;
  TimePoint now = t0;
  int next = 0;
  while (next < count || faults.in_flight() > 0) {
    if (next < count && now >= t0 + next * 10ms) {
      sent[static_cast<std::size_t>(next)] = quadtrack::seconds_since(t0, now);
      faults.submit(datagram(static_cast<std::uint32_t>(next), size), now);
      ++next;
    }
    while (const auto d = faults.pop_due(now)) {
      Delivery delivery;
      delivery.bytes.assign(d->bytes.begin(), d->bytes.end());
      delivery.delivered_s = quadtrack::seconds_since(t0, now);
      const std::uint32_t i = index_of(d->bytes);
      if (i < sent.size()) delivery.sent_s = sent[i];
      out.push_back(std::move(delivery));
    }
    now += 1ms;
  }
  return out;
}

// |observed - expected| within 5 standard deviations of a binomial proportion.
void check_rate(double observed, double p, int n) {
  const double sigma = std::sqrt(p * (1 - p) / n);
  INFO("observed " << observed << ", expected " << p << " +- " << 5 * sigma);
  CHECK(std::abs(observed - p) <= 5 * sigma);
}

}  // namespace

TEST_CASE("link faults - none configured: every datagram passes at once - unchanged and in order") {
  LinkFaults faults(LinkFaultSettings{}, 1);
  const auto out = run(faults, 1000);
  REQUIRE(out.size() == 1000);
  for (std::size_t i = 0; i < out.size(); ++i) {
    CHECK(out[i].bytes == datagram(static_cast<std::uint32_t>(i)));
    CHECK(out[i].delivered_s == out[i].sent_s);
  }
  CHECK(faults.counters().datagrams == 1000);
  CHECK(faults.counters().delivered == 1000);
  CHECK_FALSE(LinkFaultSettings{}.any());
}

TEST_CASE("link faults - random loss at its rate") {
  for (const double p : {0.05, 0.3, 0.9}) {
    LinkFaultSettings s;
    s.loss_probability = p;
    LinkFaults faults(s, 7);
    const auto out = run(faults);
    INFO("loss_probability " << p);
    check_rate(1.0 - static_cast<double>(out.size()) / kCount, p, kCount);
    CHECK(faults.counters().lost == kCount - out.size());
    CHECK(faults.counters().delivered == out.size());
  }
}

TEST_CASE("link faults - burst loss drops runs of burst_length consecutive datagrams") {
  LinkFaultSettings s;
  s.burst_probability = 0.01;
  s.burst_length = 20;
  LinkFaults faults(s, 3);
  const auto out = run(faults);
  const auto& c = faults.counters();
  REQUIRE(c.bursts > 0);
  CHECK(c.burst_lost + out.size() == kCount);
  // Each burst that did not reach the end lost exactly burst_length datagrams.
  std::vector<int> gaps;
  std::uint32_t previous = 0;
  bool first = true;
  for (const auto& d : out) {
    const std::uint32_t i = index_of(d.bytes);
    const std::uint32_t expected = first ? 0 : previous + 1;
    if (i != expected) gaps.push_back(static_cast<int>(i - expected));
    previous = i;
    first = false;
  }
  REQUIRE_FALSE(gaps.empty());
  for (const int gap : gaps) CHECK(gap % 20 == 0);  // back-to-back bursts merge into one gap
  // A burst starts on a datagram not already in one: p per such datagram.
  const double starts =
      static_cast<double>(c.bursts) / static_cast<double>(kCount - c.burst_lost + c.bursts);
  check_rate(starts, 0.01, static_cast<int>(kCount - c.burst_lost + c.bursts));
}

TEST_CASE(
    "link faults - latency with jitter: every delay within the bounds - mean near latency - order "
    "kept") {
  LinkFaultSettings s;
  s.latency_ms = 50;
  s.jitter_ms = 20;
  LinkFaults faults(s, 11);
  const auto out = run(faults, 5000);
  REQUIRE(out.size() == 5000);
  double sum = 0, min = 1e9, max = 0;
  std::uint32_t previous = 0;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double delay_ms = (out[k].delivered_s - out[k].sent_s) * 1e3;
    sum += delay_ms;
    min = std::min(min, delay_ms);
    max = std::max(max, delay_ms);
    const std::uint32_t i = index_of(out[k].bytes);
    if (k > 0) CHECK(i == previous + 1);  // jitter never reorders
    previous = i;
  }
  INFO("delay min " << min << " max " << max << " mean " << sum / 5000 << " ms");
  // 1 ms of polling granularity on top of [30, 70] ms.
  CHECK(min >= 30.0 - 1e-9);
  CHECK(max <= 71.0);
  CHECK(min < 33.0);  // the whole range is used
  CHECK(max > 67.0);
  // With datagrams 10 ms apart and +-20 ms of jitter, keeping the order pushes
  // some later: the mean is above 50 ms, but by less than the jitter.
  CHECK(sum / 5000 >= 50.0);
  CHECK(sum / 5000 < 62.0);
  CHECK(faults.counters().delayed == 5000);
}

TEST_CASE("link faults - reordering holds datagrams back so that later ones overtake them") {
  LinkFaultSettings s;
  s.reorder_probability = 0.1;
  s.reorder_ms = 25;  // 2.5 datagram periods
  LinkFaults faults(s, 5);
  const auto out = run(faults);
  REQUIRE(out.size() == kCount);  // nothing lost
  check_rate(static_cast<double>(faults.counters().reordered) / kCount, 0.1, kCount);
  int late = 0;  // delivered after a datagram sent later
  std::uint32_t highest = 0;
  for (const auto& d : out) {
    const std::uint32_t i = index_of(d.bytes);
    if (i < highest) ++late;
    highest = std::max(highest, i);
  }
  // Every held-back datagram is overtaken (the next one, 10 ms later, is not held
  // back with probability 0.9; when it is, it leaves after it).
  CHECK(late <= static_cast<int>(faults.counters().reordered));
  CHECK(late >= static_cast<int>(faults.counters().reordered * 0.85));
}

TEST_CASE("link faults - duplication delivers copies right behind the original") {
  LinkFaultSettings s;
  s.duplicate_probability = 0.2;
  LinkFaults faults(s, 9);
  const auto out = run(faults);
  const auto dup = faults.counters().duplicated;
  CHECK(out.size() == kCount + dup);
  check_rate(static_cast<double>(dup) / kCount, 0.2, kCount);
  std::uint64_t repeats = 0;
  for (std::size_t k = 1; k < out.size(); ++k)
    if (out[k].bytes == out[k - 1].bytes) ++repeats;
  CHECK(repeats == dup);
}

TEST_CASE("link faults - corruption alters exactly corrupt_bytes bytes of the datagrams it hits") {
  LinkFaultSettings s;
  s.corrupt_probability = 0.25;
  s.corrupt_bytes = 3;
  LinkFaults faults(s, 13);
  const auto out = run(faults, kCount, 200);
  REQUIRE(out.size() == kCount);
  // Nothing lost or reordered: the k-th delivered is the k-th sent.
  std::uint64_t corrupted = 0;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const auto original = datagram(static_cast<std::uint32_t>(k), 200);
    int differ = 0;
    for (std::size_t i = 0; i < original.size(); ++i) differ += out[k].bytes[i] != original[i];
    if (differ != 0) ++corrupted;
    CHECK((differ == 0 || differ == 3));
  }
  CHECK(corrupted == faults.counters().corrupted);
  check_rate(static_cast<double>(faults.counters().corrupted) / kCount, 0.25, kCount);
}

TEST_CASE("link faults - one corrupted byte is always a different value") {
  LinkFaultSettings s;
  s.corrupt_probability = 1.0;
  LinkFaults faults(s, 2);
  const TimePoint now{};
  const std::vector<std::uint8_t> one{0x5a};
  for (int i = 0; i < 1000; ++i) {
    faults.submit(one, now);
    const auto d = faults.pop_due(now);
    REQUIRE(d.has_value());
    REQUIRE(d->bytes.size() == 1);
    CHECK(d->bytes[0] != 0x5a);
  }
}

TEST_CASE("link faults - the same seed gives the same faults - another seed other faults") {
  LinkFaultSettings s;
  s.loss_probability = 0.2;
  s.burst_probability = 0.01;
  s.latency_ms = 40;
  s.jitter_ms = 15;
  s.reorder_probability = 0.05;
  s.duplicate_probability = 0.05;
  s.corrupt_probability = 0.05;
  const auto fly = [&](std::uint64_t seed) {
    LinkFaults faults(s, seed);
    auto out = run(faults, 3000);
    std::vector<std::pair<std::vector<std::uint8_t>, double>> trace;
    for (auto& d : out) trace.emplace_back(std::move(d.bytes), d.delivered_s);
    return trace;
  };
  const auto a = fly(42), b = fly(42), c = fly(43);
  CHECK(a == b);
  CHECK(a != c);
}

TEST_CASE("link faults - inactive: datagrams pass unchanged - behind those still in flight") {
  LinkFaultSettings s;
  s.loss_probability = 1.0;
  s.latency_ms = 100;
  LinkFaults faults(s, 1);
  const TimePoint t0{};
  faults.set_active(false);
  faults.submit(datagram(0), t0);
  auto d = faults.pop_due(t0);
  REQUIRE(d.has_value());
  CHECK(index_of(d->bytes) == 0);

  s.loss_probability = 0.0;
  LinkFaults delayed(s, 1);
  delayed.submit(datagram(1), t0);  // active: due at t0 + 100 ms
  delayed.set_active(false);
  delayed.submit(datagram(2), t0 + 10ms);  // inactive, but not ahead of 1
  CHECK_FALSE(delayed.pop_due(t0 + 50ms).has_value());
  REQUIRE(delayed.next_due() == t0 + 100ms);
  d = delayed.pop_due(t0 + 100ms);
  REQUIRE(d.has_value());
  CHECK(index_of(d->bytes) == 1);
  d = delayed.pop_due(t0 + 100ms);
  REQUIRE(d.has_value());
  CHECK(index_of(d->bytes) == 2);
  CHECK_FALSE(delayed.next_due().has_value());
}

TEST_CASE("link faults - more than the capacity in flight: the excess is dropped and counted") {
  LinkFaultSettings s;
  s.latency_ms = 1000;
  LinkFaults faults(s, 1);
  const TimePoint t0{};
  const auto d = datagram(0, 8);
  for (std::size_t i = 0; i < LinkFaults::kCapacity + 10; ++i) faults.submit(d, t0);
  CHECK(faults.in_flight() == LinkFaults::kCapacity);
  CHECK(faults.counters().overflow == 10);
}

TEST_CASE("link faults - the tag comes back with the datagram") {
  LinkFaults faults(LinkFaultSettings{}, 1);
  faults.submit(datagram(0), TimePoint{}, 7);
  const auto d = faults.pop_due(TimePoint{});
  REQUIRE(d.has_value());
  CHECK(d->tag == 7);
}
