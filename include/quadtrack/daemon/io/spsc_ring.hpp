// A bounded single-producer single-consumer ring of fixed slots, allocated
// once: the flight thread pushes (never blocks, never allocates; false when
// full) and a recorder thread pops. Used by the flight log and the pcap
// recorder to move work off the real-time path.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>

namespace quadtrack::daemon::detail {

template <typename T>
class SpscRing {
 public:
  explicit SpscRing(std::size_t capacity)
      : capacity_(capacity < 1 ? 1 : capacity), slots_(std::make_unique<T[]>(capacity_)) {}

  std::size_t capacity() const noexcept { return capacity_; }

  // Producer: slots in use now (exact for the producer, a lower bound of free space).
  std::size_t size() const noexcept {
    return static_cast<std::size_t>(head_.load(std::memory_order_relaxed) -
                                    tail_.load(std::memory_order_acquire));
  }

  // Producer: fill(slot) writes the new element in place. `reserve` slots are
  // kept free for callers that push with a smaller reserve (control messages).
  template <typename Fill>
  bool try_push_with(Fill&& fill, std::size_t reserve = 0) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail + reserve >= capacity_) return false;
    fill(slots_[head % capacity_]);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  bool try_push(const T& value, std::size_t reserve = 0) noexcept {
    return try_push_with([&value](T& slot) { slot = value; }, reserve);
  }

  // Consumer: the oldest element, or nullptr when empty; release() after use.
  T* front() noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return nullptr;
    return &slots_[tail % capacity_];
  }
  void release() noexcept {
    tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  }

 private:
  const std::size_t capacity_;
  std::unique_ptr<T[]> slots_;
  alignas(64) std::atomic<std::uint64_t> head_{0};  // next slot the producer writes
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // next slot the consumer reads
};

}  // namespace quadtrack::daemon::detail
