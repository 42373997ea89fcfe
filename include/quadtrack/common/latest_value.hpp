// A single-writer, many-reader latest-value slot (a sequence lock over relaxed
// atomic words, so a torn read is detected and retried, never undefined). The
// writer never waits; readers neither lock nor allocate. The I/O threads use it
// to hand the newest pose, status or command to the control loop and back.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace quadtrack {

template <typename T>
class LatestValue {
  static_assert(std::is_trivially_copyable_v<T>, "LatestValue holds plain data only");

 public:
  LatestValue() = default;
  explicit LatestValue(const T& initial) { store(initial); }

  // Writer side (one thread).
  void store(const T& value) noexcept {
    std::array<std::uint64_t, kWords> buffer{};
    std::memcpy(buffer.data(), &value, sizeof(T));
    const std::uint64_t seq = seq_.load(std::memory_order_relaxed);
    seq_.store(seq + 1, std::memory_order_relaxed);  // odd: write in progress
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(buffer[i], std::memory_order_relaxed);
    seq_.store(seq + 2, std::memory_order_release);
  }

  // Reader side (any thread): false until the first store.
  bool load(T& out) const noexcept {
    std::array<std::uint64_t, kWords> buffer{};
    for (;;) {
      const std::uint64_t before = seq_.load(std::memory_order_acquire);
      if (before == 0) return false;
      if ((before & 1U) != 0) continue;  // the writer is mid-store: it takes nanoseconds
      for (std::size_t i = 0; i < kWords; ++i)
        buffer[i] = words_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == before) break;
    }
    std::memcpy(static_cast<void*>(&out), buffer.data(), sizeof(T));
    return true;
  }

  // The newest value, or T{} before the first store.
  T load() const noexcept {
    T value{};
    load(value);
    return value;
  }

  // How many values were stored so far.
  std::uint64_t stores() const noexcept { return seq_.load(std::memory_order_acquire) / 2; }

 private:
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;
  std::atomic<std::uint64_t> seq_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

}  // namespace quadtrack
