#include "rispa/model/sensor_curve.hpp"

#include <cmath>
#include <limits>

namespace rispa::model {

double SensorCurve::counts(double r_m) const noexcept {
  const double gap = p_.rest_distance_m + r_m + p_.offset_m;
  if (gap <= 0.0) return std::numeric_limits<double>::infinity();
  return p_.scale_counts_m2 / (gap * gap) + p_.baseline_counts;
}

std::uint16_t SensorCurve::quantised_counts(double r_m) const noexcept { return saturate(counts(r_m)); }

double SensorCurve::radial_m(double counts_value) const noexcept {
  const double signal = counts_value - p_.baseline_counts;
  if (!(signal > 0.0)) return std::numeric_limits<double>::infinity();
  return std::sqrt(p_.scale_counts_m2 / signal) - p_.offset_m - p_.rest_distance_m;
}

std::uint16_t SensorCurve::saturate(double counts_value) noexcept {
  if (!(counts_value > 0.0)) return 0;  // also NaN
  if (counts_value >= kSensorFullScaleCounts) return static_cast<std::uint16_t>(kSensorFullScaleCounts);
  return static_cast<std::uint16_t>(std::lround(counts_value));
}

}  // namespace rispa::model
