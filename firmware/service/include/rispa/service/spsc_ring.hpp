#pragma once
// Bounded single-producer single-consumer ring: the only way data leaves the control thread.
// try_push and try_pop are wait-free, noexcept and allocation-free (storage is inline, so a ring
// must live in static storage or on the heap of a non-RT thread, never on the control stack).
// Exactly one thread may push and exactly one other thread may pop.

#include <array>
#include <atomic>
#include <cstddef>
#include <new>
#include <optional>
#include <type_traits>

namespace rispa::service {

template <typename T, std::size_t Capacity>
class SpscRing {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "Capacity must be a power of two");
  static_assert(std::is_nothrow_copy_assignable_v<T> && std::is_nothrow_default_constructible_v<T>,
                "records are copied on the control thread: they must not throw");

 public:
  static constexpr std::size_t capacity() noexcept { return Capacity; }

  // Producer side. False when full: the caller counts the drop and carries on (never blocks).
  bool try_push(const T& value) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ == Capacity) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ == Capacity) return false;
    }
    slots_[head & kMask] = value;
    head_.store(head + 1, std::memory_order_release);  // publishes the slot to the consumer
    return true;
  }

  // Consumer side. Empty optional when nothing is queued.
  std::optional<T> try_pop() noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return std::nullopt;
    }
    std::optional<T> value{slots_[tail & kMask]};
    tail_.store(tail + 1, std::memory_order_release);  // hands the slot back to the producer
    return value;
  }

  // Approximate from any thread; exact from the consumer when the producer is idle.
  [[nodiscard]] std::size_t size() const noexcept {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  [[nodiscard]] bool empty() const noexcept { return size() == 0; }

 private:
  static constexpr std::size_t kMask = Capacity - 1;
  // Separate cache lines so producer and consumer do not bounce one line between cores.
  static constexpr std::size_t kLine = 64;

  alignas(kLine) std::atomic<std::size_t> head_{0};  // written by the producer
  std::size_t tail_cache_{0};                        // producer's last view of tail_
  alignas(kLine) std::atomic<std::size_t> tail_{0};  // written by the consumer
  std::size_t head_cache_{0};                        // consumer's last view of head_
  alignas(kLine) std::array<T, Capacity> slots_{};
};

}  // namespace rispa::service
