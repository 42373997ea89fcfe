#include "quadtrack/sim/faults/link_faults.hpp"

#include <algorithm>
#include <cmath>

#include "quadtrack/config/schema.hpp"

namespace quadtrack::sim {
namespace {

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

Duration from_ms(double ms) { return from_seconds(ms * 1e-3); }

// Heap order: the earliest due (then the earliest submitted) on top.
template <typename P>
bool later(const P& a, const P& b) {
  return a.due != b.due ? a.due > b.due : a.order > b.order;
}

}  // namespace

double uniform01(std::uint64_t& state) {
  return static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53;
}

std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t state = seed ^ (0xd1b54a32d192ed03ULL * (stream + 1));
  return splitmix64(state);
}

bool LinkFaultSettings::any() const {
  return loss_probability > 0 || burst_probability > 0 || latency_ms > 0 ||
         reorder_probability > 0 || duplicate_probability > 0 || corrupt_probability > 0;
}

LinkFaultSettings LinkFaultSettings::from_config(const config::Config& c,
                                                 const std::string& prefix) {
  const config::SchemaReader r(c, kLinkFaultSchema, prefix);
  LinkFaultSettings s;
  s.loss_probability = r.number("loss_probability");
  s.burst_probability = r.number("burst_probability");
  s.burst_length = r.integer("burst_length");
  s.latency_ms = r.number("latency_ms");
  s.jitter_ms = r.number("jitter_ms", 0.0, s.latency_ms);
  s.reorder_probability = r.number("reorder_probability");
  s.reorder_ms = r.number("reorder_ms");
  s.duplicate_probability = r.number("duplicate_probability");
  s.corrupt_probability = r.number("corrupt_probability");
  s.corrupt_bytes = r.integer("corrupt_bytes");
  s.at_s = r.number("at_s");
  s.duration_s = r.number("duration_s");
  return s;
}

LinkFaults::LinkFaults(const LinkFaultSettings& settings, std::uint64_t seed)
    : settings_(settings), state_(seed) {
  queue_.reserve(kCapacity);
}

bool LinkFaults::lose() {
  if (burst_left_ > 0) {
    --burst_left_;
    ++counters_.burst_lost;
    return true;
  }
  if (settings_.burst_probability > 0 && uniform() < settings_.burst_probability) {
    ++counters_.bursts;
    ++counters_.burst_lost;
    burst_left_ = settings_.burst_length - 1;
    return true;
  }
  if (settings_.loss_probability > 0 && uniform() < settings_.loss_probability) {
    ++counters_.lost;
    return true;
  }
  return false;
}

void LinkFaults::enqueue(std::span<const std::uint8_t> bytes, TimePoint due, std::uint32_t tag) {
  if (queue_.size() >= kCapacity) {
    ++counters_.overflow;
    return;
  }
  Pending p;
  p.due = due;
  p.order = order_++;
  p.tag = tag;
  p.bytes.assign(bytes.begin(), bytes.end());
  queue_.push_back(std::move(p));
  std::push_heap(queue_.begin(), queue_.end(), later<Pending>);
}

void LinkFaults::submit(std::span<const std::uint8_t> datagram, TimePoint now, std::uint32_t tag) {
  ++counters_.datagrams;
  if (!active_) {
    last_due_ = std::max(last_due_, now);
    enqueue(datagram, last_due_, tag);
    return;
  }
  if (lose()) return;

  // In order: the delay drawn, but never before the previous in-order datagram.
  double delay_ms = settings_.latency_ms;
  if (settings_.jitter_ms > 0) delay_ms += settings_.jitter_ms * (2.0 * uniform() - 1.0);
  TimePoint due = std::max(now + from_ms(std::max(0.0, delay_ms)), last_due_);
  const bool reorder =
      settings_.reorder_probability > 0 && uniform() < settings_.reorder_probability;
  if (reorder) {
    ++counters_.reordered;
    due += from_ms(settings_.reorder_ms);  // later ones (in order) overtake it
  } else {
    last_due_ = due;
  }
  if (due > now) ++counters_.delayed;

  std::span<const std::uint8_t> bytes = datagram;
  if (settings_.corrupt_probability > 0 && !datagram.empty() &&
      uniform() < settings_.corrupt_probability) {
    ++counters_.corrupted;
    scratch_.assign(datagram.begin(), datagram.end());
    const std::size_t n = std::min<std::size_t>(settings_.corrupt_bytes, scratch_.size());
    // n distinct positions: draw again on a repeat (n <= 64, datagrams are longer).
    std::size_t chosen[64];
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t at = 0;
      do {
        at = static_cast<std::size_t>(uniform() * static_cast<double>(scratch_.size()));
      } while (std::find(chosen, chosen + i, at) != chosen + i);
      chosen[i] = at;
      const auto flip = static_cast<std::uint8_t>(1 + static_cast<int>(uniform() * 255.0));
      scratch_[at] ^= flip;
    }
    bytes = scratch_;
  }
  enqueue(bytes, due, tag);
  if (settings_.duplicate_probability > 0 && uniform() < settings_.duplicate_probability) {
    ++counters_.duplicated;
    enqueue(bytes, due, tag);  // right behind the original
  }
}

std::optional<LinkFaults::Datagram> LinkFaults::pop_due(TimePoint now) {
  if (queue_.empty() || queue_.front().due > now) return std::nullopt;
  std::pop_heap(queue_.begin(), queue_.end(), later<Pending>);
  Pending& p = queue_.back();
  current_.swap(p.bytes);
  Datagram d{current_, p.tag, p.due};
  queue_.pop_back();
  ++counters_.delivered;
  return d;
}

std::optional<TimePoint> LinkFaults::next_due() const {
  if (queue_.empty()) return std::nullopt;
  return queue_.front().due;
}

}  // namespace quadtrack::sim
