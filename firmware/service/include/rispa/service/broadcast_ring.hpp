#pragma once
// Single-producer, many-reader ring of the latest Capacity records: the control thread publishes one
// record a period (wait-free, allocation-free, never waits for a reader); readers on other threads read
// by sequence number and learn when the producer has lapped them (the record was overwritten before
// they got to it) instead of ever holding the producer back. Each slot is a seqlock whose payload is
// copied word by word through relaxed atomics, so a torn read is detected, never a data race.
// Storage is inline: create the ring on the heap before the loop is armed.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <type_traits>

namespace rispa::service {

template <typename T, std::size_t Capacity>
class BroadcastRing {
  static_assert(std::is_trivially_copyable_v<T> && std::is_default_constructible_v<T>,
                "records are copied as bytes");
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "Capacity must be a power of two");

 public:
  static constexpr std::size_t capacity() noexcept { return Capacity; }

  // Producer (one thread). Record number published() - 1 from now on.
  void publish(const T& record) noexcept {
    const uint64_t sequence = published_.load(std::memory_order_relaxed);
    Slot& slot = slots_[sequence & kMask];
    std::array<uint64_t, kWords> words{};  // the last word's bytes past the record stay 0
    std::memcpy(words.data(), &record, sizeof(T));
    slot.version.store(2 * sequence + 1, std::memory_order_relaxed);  // odd: being written
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < kWords; ++i) slot.words[i].store(words[i], std::memory_order_relaxed);
    slot.version.store(2 * sequence + 2, std::memory_order_release);
    published_.store(sequence + 1, std::memory_order_release);
  }

  // Records published so far (the next one's sequence number). Any thread.
  [[nodiscard]] uint64_t published() const noexcept { return published_.load(std::memory_order_acquire); }

  // Record `sequence`, if it is still in the ring: empty when not published yet or already overwritten.
  [[nodiscard]] std::optional<T> read(uint64_t sequence) const noexcept {
    const Slot& slot = slots_[sequence & kMask];
    const uint64_t before = slot.version.load(std::memory_order_acquire);
    if (before != 2 * sequence + 2) return std::nullopt;
    std::array<uint64_t, kWords> words{};
    for (std::size_t i = 0; i < kWords; ++i) words[i] = slot.words[i].load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (slot.version.load(std::memory_order_relaxed) != before) return std::nullopt;  // overwritten meanwhile
    T record;
    std::memcpy(static_cast<void*>(&record), words.data(), sizeof(T));  // trivially copyable
    return record;
  }

 private:
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;
  static constexpr std::size_t kMask = Capacity - 1;
  struct Slot {
    std::atomic<uint64_t> version{0};  // 2n+1 while record n is written, 2n+2 once it is complete
    std::array<std::atomic<uint64_t>, kWords> words{};
  };
  alignas(64) std::atomic<uint64_t> published_{0};
  alignas(64) std::array<Slot, Capacity> slots_{};
};

}  // namespace rispa::service
