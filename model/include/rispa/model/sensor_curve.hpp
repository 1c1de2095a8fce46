#pragma once
// VCNL4040-like proximity curve: counts fall with the square of the distance to the target,
//   counts(d) = a / (d + d0)^2 + b,   d = rest_distance + r,
// where d0 models the cover's optical offset and b the crosstalk/ambient baseline (drivers/README.md, the
// VCNL4040). The sensor sits at the bottom of the bellows, so the distance grows as the HCS contracts (r >
// 0).

#include <cstdint>

namespace rispa::model {

inline constexpr double kSensorFullScaleCounts = 65535.0;  // 16-bit PS_DATA (PS_HD set)

// Defaults: 4 mm from the sensor to the target at rest, d0 = 1.2 mm and a = 1.6 counts·m² give about 59 700
// counts at r = 0 (10 % head-room below saturation for noise and a slight over-extension) falling to about
// 3 000 counts at the 20 mm stroke: the whole stroke stays inside the 16-bit range, and one count is still
// about 5 µm at the far end of the stroke (the steepest loss of resolution with distance).
struct SensorCurveParameters {
  double scale_counts_m2 = 1.6;    // a
  double offset_m = 0.0012;        // d0
  double baseline_counts = 500.0;  // b
  double rest_distance_m = 0.004;  // sensor to target at r = 0

  bool operator==(const SensorCurveParameters&) const = default;
};

class SensorCurve {
 public:
  explicit SensorCurve(const SensorCurveParameters& parameters = {}) noexcept : p_(parameters) {}

  [[nodiscard]] const SensorCurveParameters& parameters() const noexcept { return p_; }

  // Ideal (noise-free, unquantised, unsaturated) counts at radial contraction r_m.
  [[nodiscard]] double counts(double r_m) const noexcept;
  // The ideal counts rounded and saturated to the 16-bit output range.
  [[nodiscard]] std::uint16_t quantised_counts(double r_m) const noexcept;
  // Inverse of counts(): the radial contraction that gives `counts`. Counts at or below the baseline
  // have no finite inverse and give +infinity.
  [[nodiscard]] double radial_m(double counts) const noexcept;

  // Rounds and saturates any count value to [0, 65535].
  [[nodiscard]] static std::uint16_t saturate(double counts) noexcept;

 private:
  SensorCurveParameters p_;
};

}  // namespace rispa::model
