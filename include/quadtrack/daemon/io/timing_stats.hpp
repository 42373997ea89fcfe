// Percentiles of a timing quantity (latency, jitter, compute time, in us)
// from a fixed-bin log-linear histogram: add() is O(1), allocation-free and
// lock-free (one thread), so the flight thread calls it every tick; reading
// a percentile walks the bins (~2k counters).
//
// Bins: exact 0.25 us steps below 32 us, then 64 bins per power of two, so a
// percentile is within 1/64 (1.6 %) of the exact one, or 0.25 us. Values
// above ~68 s land in the last bin; max() is exact either way.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace quadtrack::daemon {

class TimingStats {
 public:
  // Records one sample in microseconds; negative counts as 0, NaN is ignored
  // (counted in rejected()).
  void add(double us) noexcept;

  // The p-th percentile (p in [0, 100], nearest rank), 0 when empty.
  double percentile(double p) const noexcept;
  double max() const noexcept { return count_ == 0 ? 0.0 : max_; }
  double min() const noexcept { return count_ == 0 ? 0.0 : min_; }
  double mean() const noexcept { return count_ == 0 ? 0.0 : sum_ / static_cast<double>(count_); }
  std::uint64_t count() const noexcept { return count_; }
  std::uint64_t rejected() const noexcept { return rejected_; }
  void reset() noexcept;

  // Relative and absolute resolution of percentile(), for callers and tests.
  static constexpr double kRelativeResolution = 1.0 / 64.0;
  static constexpr double kAbsoluteResolutionUs = 0.25;

 private:
  static constexpr unsigned kSubBits = 6;                     // 64 bins per octave
  static constexpr unsigned kMaxBits = 38;                    // 2^38 quarter-us = ~68.7 s
  static constexpr std::size_t kLinearBins = 2u << kSubBits;  // 128 exact bins
  static constexpr std::size_t kBins = kLinearBins + (kMaxBits - kSubBits - 1) * (1u << kSubBits);

  static std::size_t bin_of(std::uint64_t quarter_us) noexcept;
  static double bin_low(std::size_t bin) noexcept;  // in quarter-us
  static double bin_high(std::size_t bin) noexcept;

  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::uint64_t rejected_ = 0;
  double sum_ = 0.0;
  double max_ = 0.0;
  double min_ = 0.0;
};

}  // namespace quadtrack::daemon
