#include "sensor_calibration.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace rispa::commissioning {
namespace {

double mean(std::span<const double> values) {
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

std::string number(double value, int precision) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(precision) << value;
  return out.str();
}

// For a given baseline: the least-squares (s, c) of r = s (y − b)^(−1/2) − c and its residual sum of squares.
struct LinearFit {
  double s = 0.0;
  double c = 0.0;
  double sum_squares = std::numeric_limits<double>::infinity();
};
LinearFit fit_for_baseline(const std::vector<GaugePoint>& points, double baseline) {
  const auto n = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd r(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const GaugePoint& p = points[static_cast<std::size_t>(k)];
    a(k, 0) = 1.0 / std::sqrt(p.counts - baseline);
    a(k, 1) = -1.0;
    r(k) = p.position_mm;
  }
  const Eigen::Vector2d x = a.colPivHouseholderQr().solve(r);
  LinearFit fit{x(0), x(1), (a * x - r).squaredNorm()};
  if (!std::isfinite(fit.sum_squares) || !(fit.s > 0.0))
    fit.sum_squares = std::numeric_limits<double>::infinity();
  return fit;
}

}  // namespace

PointStats point_stats(std::span<const double> counts) {
  if (counts.size() < 3) throw std::invalid_argument("a point needs at least 3 samples");
  PointStats stats;
  stats.mean_counts = mean(counts);
  double squares = 0.0;
  for (const double c : counts) squares += (c - stats.mean_counts) * (c - stats.mean_counts);
  stats.noise_counts = std::sqrt(squares / static_cast<double>(counts.size() - 1));
  const std::size_t third = counts.size() / 3;
  stats.drift_counts = mean(counts.subspan(counts.size() - third)) - mean(counts.first(third));
  return stats;
}

std::optional<std::string> rejection(const PointStats& stats, const PointThresholds& thresholds) {
  if (!(stats.noise_counts <= thresholds.max_noise_counts)) {
    return "noise " + number(stats.noise_counts, 1) + " counts > " + number(thresholds.max_noise_counts, 1);
  }
  if (!(std::abs(stats.drift_counts) <= thresholds.max_drift_counts)) {
    return "drift " + number(stats.drift_counts, 1) + " counts > " + number(thresholds.max_drift_counts, 1);
  }
  return std::nullopt;
}

double CurveFit::counts(double position_mm) const {
  const double u = position_mm + c_mm;
  return (s / u) * (s / u) + baseline;
}

double CurveFit::position_mm(double counts_value) const {
  return s / std::sqrt(counts_value - baseline) - c_mm;
}

CurveFit fit_curve(std::vector<GaugePoint> points) {
  if (points.size() < 4) {
    throw std::invalid_argument("a curve needs at least 4 accepted points, has " +
                                std::to_string(points.size()));
  }
  std::sort(points.begin(), points.end(),
            [](const GaugePoint& a, const GaugePoint& b) { return a.position_mm < b.position_mm; });
  for (std::size_t k = 1; k < points.size(); ++k) {
    const GaugePoint& a = points[k - 1];
    const GaugePoint& b = points[k];
    if (!(b.position_mm > a.position_mm) || !(b.counts < a.counts)) {
      throw std::invalid_argument("not monotonic: " + number(a.position_mm, 3) + " mm reads " +
                                  number(a.counts, 1) + " counts, " + number(b.position_mm, 3) +
                                  " mm reads " + number(b.counts, 1) +
                                  " (the counts must fall as the distance grows)");
    }
  }
  // The baseline lies below the smallest reading; scan, then refine by golden section around the best.
  const double top = points.back().counts;
  const double low = -top, high = top * (1.0 - 1e-9);
  constexpr int kScan = 400;
  const auto at = [&](int k) { return low + (high - low) * k / kScan; };
  int best = 0;
  for (int k = 1; k <= kScan; ++k) {
    if (fit_for_baseline(points, at(k)).sum_squares < fit_for_baseline(points, at(best)).sum_squares)
      best = k;
  }
  double a = at(std::max(best - 1, 0)), b = at(std::min(best + 1, kScan));
  const double golden = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int it = 0; it < 200 && b - a > 1e-9 * (1.0 + std::abs(a)); ++it) {
    const double x1 = b - golden * (b - a), x2 = a + golden * (b - a);
    if (fit_for_baseline(points, x1).sum_squares < fit_for_baseline(points, x2).sum_squares) {
      b = x2;
    } else {
      a = x1;
    }
  }
  const double baseline = 0.5 * (a + b);
  const LinearFit linear = fit_for_baseline(points, baseline);
  if (!std::isfinite(linear.sum_squares))
    throw std::invalid_argument("the curve fit failed (no finite solution)");
  CurveFit fit{linear.s, linear.c, baseline, points, {}, 0.0, 0.0};
  double squares = 0.0;
  for (const GaugePoint& p : fit.points) {
    const double residual = fit.position_mm(p.counts) - p.position_mm;
    fit.residual_mm.push_back(residual);
    squares += residual * residual;
    fit.max_mm = std::max(fit.max_mm, std::abs(residual));
  }
  fit.rms_mm = std::sqrt(squares / static_cast<double>(fit.points.size()));
  return fit;
}

Table dense_table(const CurveFit& fit, double from_mm, double to_mm, double full_scale_counts,
                  double step_mm) {
  // Where the curve reaches 98 % of full scale: nearer, the sensor saturates anyway.
  const double nearest_mm = fit.position_mm(0.98 * full_scale_counts);
  const double start_mm = std::max(from_mm, std::ceil(nearest_mm / step_mm) * step_mm);
  Table table;
  const auto steps = static_cast<long>(std::ceil((to_mm - start_mm) / step_mm - 1e-9));
  for (long k = 0; k <= steps; ++k) {
    const double position = start_mm + static_cast<double>(k) * step_mm;
    table.position_mm.push_back(std::round(position * 1e4) / 1e4);
    table.counts.push_back(std::round(fit.counts(position) * 100.0) / 100.0);
  }
  return table;
}

std::string calibration_toml(const std::vector<SensorCalibration>& sensors, const std::string& date_utc,
                             const std::string& how) {
  std::ostringstream out;
  out << "# AUTO-GENERATED by `" << how << "` on " << date_utc << ": do not edit by hand, run it again.\n"
      << "# Per HCS: the sensor's counts→mm curve fitted to its gauge points, counts = (s / (r_mm + c_mm))^2 "
         "+ b,\n"
      << "# written as a dense table for the driver's interpolation. Residual: fitted − gauge position.\n";
  for (const SensorCalibration& sensor : sensors) {
    const CurveFit& f = sensor.fit;
    out << "#\n# HCS " << sensor.hcs << ": s = " << number(f.s, 3) << ", c = " << number(f.c_mm, 4)
        << " mm, b = " << number(f.baseline, 1) << " counts; " << f.points.size() << " points, residual rms "
        << number(f.rms_mm, 4) << " mm, max " << number(f.max_mm, 4) << " mm\n";
    for (std::size_t k = 0; k < f.points.size(); ++k) {
      out << "#   " << std::setw(8) << number(f.points[k].position_mm, 3) << " mm  " << std::setw(9)
          << number(f.points[k].counts, 1) << " counts  residual " << std::showpos
          << number(f.residual_mm[k], 4) << std::noshowpos << " mm\n";
    }
  }
  for (const SensorCalibration& sensor : sensors) {
    out << "\n[[sensor]]                     # HCS " << sensor.hcs << "\ncalibration_mm = [";
    for (std::size_t k = 0; k < sensor.table.position_mm.size(); ++k)
      out << (k == 0 ? "" : ", ") << sensor.table.position_mm[k];
    out << "]\ncalibration_counts = [";
    for (std::size_t k = 0; k < sensor.table.counts.size(); ++k)
      out << (k == 0 ? "" : ", ") << number(sensor.table.counts[k], 2);
    out << "]\n";
  }
  return out.str();
}

}  // namespace rispa::commissioning
