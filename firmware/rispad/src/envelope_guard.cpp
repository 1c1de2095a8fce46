#include "rispa/daemon/envelope_guard.hpp"

#include <algorithm>
#include <cmath>

namespace rispa::daemon {

EnvelopeGuard::EnvelopeGuard(const EnvelopeLimits& limits, std::size_t channel_count)
    : limits_(limits), pressure_count_(channel_count, 0), stroke_count_(channel_count, 0) {}

bool EnvelopeGuard::count(std::vector<int>& counter, std::size_t channel, bool outside, Fault cause,
                          double value) noexcept {
  counter[channel] = outside ? counter[channel] + 1 : 0;
  if (!tripped_ && counter[channel] >= limits_.persistence_periods) {
    tripped_ = true;
    trip_ = EnvelopeTrip{cause, channel, value};
  }
  return tripped_;
}

bool EnvelopeGuard::check(std::span<const double> pressure_kpa,
                          std::span<const double> position_mm) noexcept {
  const std::size_t n = std::min({pressure_count_.size(), pressure_kpa.size(), position_mm.size()});
  for (std::size_t i = 0; i < n; ++i) {
    // A NaN reading is outside the envelope: the comparison below must not let it pass.
    const bool pressure_out = !(pressure_kpa[i] <= limits_.p_trip_kpa);
    const bool stroke_out =
        !(position_mm[i] >= limits_.stroke_min_mm && position_mm[i] <= limits_.stroke_max_mm);
    count(pressure_count_, i, pressure_out, Fault::envelope_pressure, pressure_kpa[i]);
    count(stroke_count_, i, stroke_out, Fault::envelope_stroke, position_mm[i]);
  }
  return tripped_;
}

void EnvelopeGuard::reset() noexcept {
  std::fill(pressure_count_.begin(), pressure_count_.end(), 0);
  std::fill(stroke_count_.begin(), stroke_count_.end(), 0);
  tripped_ = false;
  trip_ = EnvelopeTrip{};
}

}  // namespace rispa::daemon
