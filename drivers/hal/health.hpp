#pragma once
// Health with hysteresis: any bad period marks the device faulty at once; it is reported healthy
// again only after recovery_periods consecutive good periods.
#include <cstdint>

namespace rispa::drivers {

class HealthFilter {
 public:
  explicit HealthFilter(std::uint32_t recovery_periods = 5) noexcept : recovery_periods_(recovery_periods) {}

  // Call once per period; returns healthy().
  bool update(bool good_period) noexcept {
    if (!good_period) {
      good_run_ = 0;
      healthy_ = false;
    } else if (!healthy_ && ++good_run_ >= recovery_periods_) {
      healthy_ = true;
    }
    return healthy_;
  }
  // Forces the faulty state (e.g. before a successful init).
  void reset() noexcept {
    good_run_ = 0;
    healthy_ = false;
  }
  [[nodiscard]] bool healthy() const noexcept { return healthy_; }
  [[nodiscard]] std::uint32_t good_run() const noexcept { return good_run_; }
  [[nodiscard]] std::uint32_t recovery_periods() const noexcept { return recovery_periods_; }

 private:
  std::uint32_t recovery_periods_;
  std::uint32_t good_run_ = 0;
  bool healthy_ = false;
};

}  // namespace rispa::drivers
