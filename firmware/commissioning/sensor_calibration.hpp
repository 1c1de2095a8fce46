#pragma once
// The arithmetic of a sensor calibration (rispactl calibrate sensors), kept apart from the socket so that
// tests check it directly: the statistics that accept or reject one gauge point, the fit of the sensor's
// counts→mm curve, the dense table written for the driver, and calibration.toml's text.
//
// The curve is the physical model of the VCNL4040 behind its cover (model/include/rispa/model/
// sensor_curve.hpp): counts = a / (d + d0)^2 + b with d the distance to the target. In the measured
// position r (mm) that is counts = (s / (r + c))^2 + b: three parameters (s = √a, c = the rest distance
// plus d0 and the sensor's mounting offset, b the baseline), fitted by least squares on the positions
// (residuals in mm, what the controller sees): for a given b, r = s (counts − b)^(−1/2) − c is linear in
// (s, c) (solved with Eigen's QR); b is found by a scan then golden-section search.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace rispa::commissioning {

// When a point is rejected: its counts' standard deviation (noise) or the change of their mean from the
// first to the last third of the collection (drift: the gauge block or the target still settling).
struct PointThresholds {
  double max_noise_counts = 25.0;  // 5× the simulated rig's noise; a VCNL4040 at 1T reads a few counts
  double max_drift_counts = 10.0;  // > 5 σ of the difference of two thirds of 50 samples at 5 counts noise
};

struct PointStats {
  double mean_counts = 0.0;
  double noise_counts = 0.0;  // standard deviation
  double drift_counts = 0.0;  // mean of the last third − mean of the first third
};
// At least 3 samples (else std::invalid_argument).
PointStats point_stats(std::span<const double> counts);
// Why the point is rejected ("noise 31.2 counts > 25"), empty if accepted.
std::optional<std::string> rejection(const PointStats& stats, const PointThresholds& thresholds);

struct GaugePoint {
  double position_mm = 0.0;
  double counts = 0.0;
};

struct CurveFit {
  double s = 0.0;     // √(counts·mm²)
  double c_mm = 0.0;  // offset of the pole: counts → ∞ at r = −c
  double baseline = 0.0;
  std::vector<GaugePoint> points;   // sorted by position
  std::vector<double> residual_mm;  // fitted position − gauge position, per point
  double rms_mm = 0.0;
  double max_mm = 0.0;

  [[nodiscard]] double counts(double position_mm) const;
  [[nodiscard]] double position_mm(double counts) const;
};
// At least 4 points at distinct positions whose counts fall strictly as the position grows (else
// std::invalid_argument naming the offending points).
CurveFit fit_curve(std::vector<GaugePoint> points);

struct Table {
  std::vector<double> position_mm;  // strictly increasing
  std::vector<double> counts;       // strictly falling
};
// The fitted curve every `step_mm` from `from_mm` (later if the counts would exceed 98 % of full scale
// there) to at least `to_mm`. 0.1 mm: the driver's linear interpolation is then within 0.002 mm of the curve.
Table dense_table(const CurveFit& fit, double from_mm, double to_mm, double full_scale_counts,
                  double step_mm = 0.1);

struct SensorCalibration {
  std::size_t hcs = 0;  // 1-based
  CurveFit fit;
  Table table;
};
// calibration.toml: marked auto-generated, the date, per HCS its fit and residuals as comments, then one
// [[sensor]] table per HCS (in HCS order: every HCS must be there) with calibration_mm / calibration_counts.
std::string calibration_toml(const std::vector<SensorCalibration>& sensors, const std::string& date_utc,
                             const std::string& how);

}  // namespace rispa::commissioning
