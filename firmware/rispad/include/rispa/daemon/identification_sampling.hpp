#pragma once
// What `rispactl identify` (the socket command "identify") reads of a running identify program: each
// period's phase (the excited HCS, 1-based), program time (a missed period shows as a gap), its command to
// the valve (after the output shaper) and its measured position. The buffer is allocated when the daemon
// starts, for the longest identify program (every HCS in turn); the control thread only stores into it while
// a collection is open (no allocation, lock or log) and publishes the count with release order; the command
// side reads the samples below that count.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace rispa::daemon {

struct IdentificationSample {
  uint16_t phase = 0;  // the HCS excited (1-based)
  double t_s = 0.0;    // program time
  double command_kpa = 0.0;
  double position_mm = 0.0;
};

class IdentificationSampler {
 public:
  explicit IdentificationSampler(std::size_t capacity) : buffer_(capacity) {}

  // Command side: starts a new collection (call before the identify program is armed).
  void open() noexcept {
    collected_.store(0, std::memory_order_relaxed);
    open_.store(true, std::memory_order_release);
  }
  void close() noexcept { open_.store(false, std::memory_order_release); }
  [[nodiscard]] std::size_t collected() const noexcept { return collected_.load(std::memory_order_acquire); }
  [[nodiscard]] std::size_t capacity() const noexcept { return buffer_.size(); }
  // Valid for sample < collected().
  [[nodiscard]] const IdentificationSample& sample(std::size_t index) const noexcept {
    return buffer_[index];
  }

  // Control thread, once per period of a running identify program.
  void record(uint16_t phase, double t_s, double command_kpa, double position_mm) noexcept {
    if (!open_.load(std::memory_order_acquire)) return;
    const std::size_t at = collected_.load(std::memory_order_relaxed);
    if (at >= buffer_.size()) return;
    buffer_[at] = {phase, t_s, command_kpa, position_mm};
    collected_.store(at + 1, std::memory_order_release);
  }

 private:
  std::vector<IdentificationSample> buffer_;
  std::atomic<bool> open_{false};
  std::atomic<std::size_t> collected_{0};
};

}  // namespace rispa::daemon
