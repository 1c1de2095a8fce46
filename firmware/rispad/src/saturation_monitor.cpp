#include "rispa/daemon/saturation_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace rispa::daemon {
namespace {
// The saturation stage clamps to the limit exactly; a command given in Pa and shown in kPa may miss it by an
// ulp.
constexpr double kAtLimitKpa = 1e-6;

// The periods a threshold takes (at least one; 0 stays 0, never).
int64_t periods(double threshold_s, double period_s) {
  if (!(threshold_s > 0.0)) return 0;
  return std::max<int64_t>(1, std::llround(std::ceil(threshold_s / period_s - 1e-9)));
}
}  // namespace

SaturationMonitor::SaturationMonitor(std::vector<double> limit_kpa, SaturationLimits limits, double period_s)
    : limit_kpa_(std::move(limit_kpa)),
      period_s_(period_s),
      warn_periods_(periods(limits.warn_s, period_s)),
      fault_periods_(periods(limits.fault_s, period_s)),
      total_periods_(limit_kpa_.size(), 0),
      stretch_periods_(limit_kpa_.size(), 0) {}

double SaturationMonitor::saturated_s(std::size_t i) const noexcept {
  return static_cast<double>(total_periods_[i]) * period_s_;
}

double SaturationMonitor::stretch_s(std::size_t i) const noexcept {
  return static_cast<double>(stretch_periods_[i]) * period_s_;
}

SaturationEvents SaturationMonitor::update(std::span<const double> command_kpa, bool actuating) noexcept {
  SaturationEvents events;
  const std::size_t n = std::min(command_kpa.size(), limit_kpa_.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!actuating || !(command_kpa[i] >= limit_kpa_[i] - kAtLimitKpa)) {
      stretch_periods_[i] = 0;
      continue;
    }
    const int64_t stretch = ++stretch_periods_[i];
    ++total_periods_[i];
    if (events.warn_hcs == 0 && stretch == warn_periods_) {
      events.warn_hcs = i + 1;
      events.stretch_s = stretch_s(i);
    }
    if (events.fault_hcs == 0 && stretch == fault_periods_) {
      events.fault_hcs = i + 1;
      events.stretch_s = stretch_s(i);
    }
  }
  return events;
}

}  // namespace rispa::daemon
