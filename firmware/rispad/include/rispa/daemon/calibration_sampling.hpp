#pragma once
// What a sensor calibration (rispactl calibrate sensors, the socket command "calibrate") needs from the
// running daemon: the raw counts of consecutive loop periods, and on the simulated rig a gauge block.
//
// CountSampler: the control thread copies each period's raw counts into a preallocated buffer while a
// collection is open (one store per HCS per period: no allocation, no lock, no log); the command side
// opens a collection and reads it once complete. One collection at a time: the command side opens the
// next only after the last one completed (the control thread stops writing at `wanted`).
//
// SimHoldRequests (simulation only): the command side asks the plant to hold HCS at a position (the
// gauge block a technician would place); the control thread applies it at the start of its next period
// (SimTransports::begin_period), like an injected fault.

#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "rispa/daemon/configuration.hpp"

namespace rispa::daemon {

class CountSampler {
 public:
  static constexpr std::size_t kMaxSamples = 1000;

  // Command side.
  [[nodiscard]] bool idle() const noexcept {
    return collected_.load(std::memory_order_acquire) >= wanted_.load(std::memory_order_acquire);
  }
  // Opens a collection of `samples` (≤ kMaxSamples) periods; call only when idle().
  void open(std::size_t samples) noexcept {
    collected_.store(0, std::memory_order_relaxed);
    wanted_.store(samples < kMaxSamples ? samples : kMaxSamples, std::memory_order_release);
  }
  [[nodiscard]] std::size_t collected() const noexcept { return collected_.load(std::memory_order_acquire); }
  [[nodiscard]] uint16_t counts(std::size_t sample, std::size_t hcs) const noexcept {
    return buffer_[sample][hcs];
  }

  // Control thread, once per period.
  void record(std::span<const uint16_t> counts) noexcept {
    const std::size_t wanted = wanted_.load(std::memory_order_acquire);
    const std::size_t at = collected_.load(std::memory_order_relaxed);
    if (at >= wanted) return;
    for (std::size_t i = 0; i < counts.size() && i < kMaxHcs; ++i) buffer_[at][i] = counts[i];
    collected_.store(at + 1, std::memory_order_release);
  }

 private:
  std::array<std::array<uint16_t, kMaxHcs>, kMaxSamples> buffer_{};
  std::atomic<std::size_t> wanted_{0};
  std::atomic<std::size_t> collected_{0};
};

class SimHoldRequests {
 public:
  SimHoldRequests() noexcept {
    for (auto& r : held_mm_) r.store(std::numeric_limits<double>::quiet_NaN(), std::memory_order_relaxed);
  }
  // Command side: hold HCS `hcs_index` at `r_mm` (NaN: release); returns the sequence to wait for.
  uint64_t post(std::size_t hcs_index, double r_mm) noexcept {
    held_mm_[hcs_index].store(r_mm, std::memory_order_relaxed);
    return posted_.fetch_add(1, std::memory_order_release) + 1;
  }
  [[nodiscard]] bool applied(uint64_t sequence) const noexcept {
    return applied_.load(std::memory_order_acquire) >= sequence;
  }
  // Control thread: hold(i, r_mm) for every HCS when anything changed since the last call.
  template <typename Hold>
  void take(std::size_t hcs_count, Hold&& hold) noexcept {
    const uint64_t posted = posted_.load(std::memory_order_acquire);
    if (posted == taken_) return;
    for (std::size_t i = 0; i < hcs_count && i < kMaxHcs; ++i)
      hold(i, held_mm_[i].load(std::memory_order_relaxed));
    taken_ = posted;
    applied_.store(posted, std::memory_order_release);
  }

 private:
  std::array<std::atomic<double>, kMaxHcs> held_mm_;
  std::atomic<uint64_t> posted_{0};
  std::atomic<uint64_t> applied_{0};
  uint64_t taken_ = 0;  // control thread only
};

}  // namespace rispa::daemon
