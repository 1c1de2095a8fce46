#pragma once
// PX4-style per-driver counters: written only by the control thread, read by the status dump on
// another thread. A relaxed load/store pair (single writer) is lock-free and costs a plain move.
#include <atomic>
#include <cstdint>

namespace rispa::drivers {

class Counter {
 public:
  void increment() noexcept {
    value_.store(value_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }
  void add(std::uint64_t n) noexcept {
    value_.store(value_.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t get() const noexcept { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint64_t> value_{0};
};

// A value published by one writer thread (the control thread) for readers on any thread: status
// dumps, the daemon's status command. Relaxed ordering: values of different channels may come from
// adjacent periods.
template <typename T>
class Published {
 public:
  void set(T v) noexcept { value_.store(v, std::memory_order_relaxed); }
  [[nodiscard]] T get() const noexcept { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<T> value_{};
};

}  // namespace rispa::drivers
