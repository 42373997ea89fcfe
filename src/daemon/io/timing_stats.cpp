#include "quadtrack/daemon/io/timing_stats.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace quadtrack::daemon {

std::size_t TimingStats::bin_of(std::uint64_t q) noexcept {
  if (q < kLinearBins) return static_cast<std::size_t>(q);
  const unsigned msb = static_cast<unsigned>(std::bit_width(q)) - 1;  // >= kSubBits + 1
  const unsigned shift = msb - kSubBits;
  const std::uint64_t sub = (q >> shift) - (std::uint64_t{1} << kSubBits);
  return kLinearBins + (msb - kSubBits - 1) * (std::size_t{1} << kSubBits) +
         static_cast<std::size_t>(sub);
}

double TimingStats::bin_low(std::size_t bin) noexcept {
  if (bin < kLinearBins) return static_cast<double>(bin);
  const std::size_t k = (bin - kLinearBins) >> kSubBits;
  const std::size_t sub = (bin - kLinearBins) & ((std::size_t{1} << kSubBits) - 1);
  const unsigned shift = static_cast<unsigned>(k) + 1;
  return std::ldexp(static_cast<double>((std::size_t{1} << kSubBits) + sub),
                    static_cast<int>(shift));
}

double TimingStats::bin_high(std::size_t bin) noexcept {
  if (bin < kLinearBins) return static_cast<double>(bin + 1);
  const std::size_t k = (bin - kLinearBins) >> kSubBits;
  return bin_low(bin) + std::ldexp(1.0, static_cast<int>(k) + 1);
}

void TimingStats::add(double us) noexcept {
  if (std::isnan(us)) {
    ++rejected_;
    return;
  }
  if (us < 0.0) us = 0.0;
  constexpr double kTop = static_cast<double>(std::uint64_t{1} << kMaxBits) - 1.0;
  const double quarters = std::min(us * 4.0, kTop);  // also catches +inf
  const auto q = static_cast<std::uint64_t>(quarters);
  ++bins_[bin_of(q)];
  if (count_ == 0) {
    min_ = us;
    max_ = us;
  } else {
    min_ = std::min(min_, us);
    max_ = std::max(max_, us);
  }
  ++count_;
  sum_ += us;
}

double TimingStats::percentile(double p) const noexcept {
  if (count_ == 0 || std::isnan(p)) return 0.0;
  p = std::clamp(p, 0.0, 100.0);
  // Nearest rank: the smallest sample with at least p % of the samples at or below it.
  auto rank = static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(count_) / 100.0));
  rank = std::clamp<std::uint64_t>(rank, 1, count_);
  std::uint64_t seen = 0;
  for (std::size_t bin = 0; bin < kBins; ++bin) {
    seen += bins_[bin];
    if (seen >= rank) {
      const double mid_us = 0.125 * (bin_low(bin) + bin_high(bin));  // quarter-us midpoint / 4
      return std::clamp(mid_us, min_, max_);
    }
  }
  return max_;
}

void TimingStats::reset() noexcept {
  bins_.fill(0);
  count_ = 0;
  rejected_ = 0;
  sum_ = 0.0;
  max_ = 0.0;
  min_ = 0.0;
}

}  // namespace quadtrack::daemon
