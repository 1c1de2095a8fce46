#pragma once
// When to warn about a CAN bus that is collecting errors: a controller corrects errors by itself while both
// of its error counters stay below 128 (error-active, error-warning from 96), so a climbing counter is the
// only sign before the bus goes error-passive (128) and bus-off (256), which the valve node driver reports
// as link faults. One warning when the counters climb, then at most one every repeat_s while they keep
// climbing.
#include <algorithm>
#include <cstdint>

#include "drivers/hal/can.hpp"

namespace rispa::drivers {

class CanErrorWatch {
 public:
  explicit CanErrorWatch(double repeat_s = 10.0) noexcept : repeat_s_(repeat_s) {}

  // One reading at now_s (any clock, seconds); true: warn now.
  bool update(const CanBusDiagnostics& reading, double now_s) noexcept {
    if (!reading.counters_known) return false;
    const std::uint16_t highest = std::max(reading.tx_errors, reading.rx_errors);
    const bool climbed = highest > last_highest_;  // from 0 before the first reading
    last_highest_ = highest;
    const bool before_passive =
        reading.state == CanBusState::error_active || reading.state == CanBusState::error_warning;
    if (!climbed || !before_passive || (warned_ && now_s - last_warning_s_ < repeat_s_)) return false;
    warned_ = true;
    last_warning_s_ = now_s;
    return true;
  }

 private:
  double repeat_s_;
  std::uint16_t last_highest_ = 0;
  bool warned_ = false;
  double last_warning_s_ = 0.0;
};

}  // namespace rispa::drivers
