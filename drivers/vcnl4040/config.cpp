#include "drivers/vcnl4040/config.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <tuple>

namespace rispa::drivers::vcnl4040 {

std::optional<std::string> validate_calibration(const std::string& sensor_name,
                                                std::span<const CalibrationPoint> points) {
  if (points.size() < 2) {
    return "sensor " + sensor_name + ": calibration needs at least 2 points, has " +
           std::to_string(points.size());
  }
  if (points.size() > kMaxCalibrationPoints) {
    return "sensor " + sensor_name + ": calibration has " + std::to_string(points.size()) +
           " points, more than " + std::to_string(kMaxCalibrationPoints);
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const CalibrationPoint& p = points[i];
    std::ostringstream where;
    where << "sensor " << sensor_name << ": calibration point " << i << " (" << p.counts << " counts, "
          << p.distance_mm << " mm)";
    if (!std::isfinite(p.counts) || !std::isfinite(p.distance_mm) || p.counts < 0.0) {
      return where.str() + ": counts and distance must be finite, counts >= 0";
    }
    if (i == 0) continue;
    const CalibrationPoint& prev = points[i - 1];
    if (!(p.distance_mm > prev.distance_mm)) {
      return where.str() + ": distance must grow strictly from point to point (previous point " +
             std::to_string(prev.distance_mm) + " mm)";
    }
    if (!(p.counts < prev.counts)) {
      return where.str() + ": counts must fall strictly as distance grows (previous point " +
             std::to_string(prev.counts) + " counts)";
    }
  }
  return std::nullopt;
}

std::optional<std::string> SensorConfig::validate() const {
  if (name.empty()) return std::string("a sensor has an empty name");
  if (bus_path.empty()) return "sensor " + name + ": empty bus path";
  if (mux) {
    if (mux->address < 0x70 || mux->address > 0x77) {
      return "sensor " + name + ": mux address " + std::to_string(mux->address) + " outside 0x70..0x77";
    }
    if (mux->channel > 7)
      return "sensor " + name + ": mux channel " + std::to_string(mux->channel) + " outside 0..7";
  }
  return validate_calibration(name, calibration);
}

std::optional<std::string> validate(std::span<const SensorConfig> sensors) {
  if (sensors.empty()) return std::string("no sensors configured");
  std::set<std::string> names;
  std::set<std::tuple<std::string, int, int>> slots;
  std::set<std::string> direct_buses;
  std::set<std::string> used_buses;
  for (const SensorConfig& s : sensors) {
    if (auto error = s.validate()) return error;
    if (!names.insert(s.name).second) return "sensor " + s.name + ": duplicate name";
    if (s.mux) {
      if (direct_buses.contains(s.bus_path)) {
        return "sensor " + s.name + ": " + s.bus_path +
               " already has a sensor wired directly (both answer 0x60)";
      }
      if (!slots.insert({s.bus_path, s.mux->address, s.mux->channel}).second) {
        return "sensor " + s.name + ": another sensor uses the same bus, mux and channel";
      }
    } else {
      if (used_buses.contains(s.bus_path)) {
        return "sensor " + s.name + ": wired directly to " + s.bus_path +
               ", which has other sensors (all answer 0x60)";
      }
      direct_buses.insert(s.bus_path);
    }
    used_buses.insert(s.bus_path);
  }
  return std::nullopt;
}

double Calibration::distance_mm(double counts) const noexcept {
  // Counts fall with distance: the first point has the most counts (nearest).
  if (counts >= points_.front().counts) return points_.front().distance_mm;
  if (counts <= points_.back().counts) return points_.back().distance_mm;
  // Binary search: the first point with counts <= counts (one exists, the last; the first has more).
  const auto next = std::partition_point(points_.begin(), points_.end(),
                                         [counts](const CalibrationPoint& p) { return p.counts > counts; });
  const CalibrationPoint& a = *(next - 1);
  const CalibrationPoint& b = *next;
  const double t = (a.counts - counts) / (a.counts - b.counts);
  return a.distance_mm + t * (b.distance_mm - a.distance_mm);
}

std::array<RegisterWrite, kInitWriteCount> init_table(const SensorConfig& config) noexcept {
  const PsConf12 conf12{config.duty, config.persistence, config.integration_time, false, config.output_16bit};
  const PsConf3Ms conf3ms{config.multi_pulse, config.smart_persistence, false, config.led_current};
  // Every writable register, whole: ALS off, no interrupts (thresholds zero), no cancellation.
  return {{{reg::kAlsConf, kAlsSd},
           {reg::kAlsThdh, 0x0000},
           {reg::kAlsThdl, 0x0000},
           {reg::kPsConf3Ms, encode(conf3ms)},
           {reg::kPsCanc, 0x0000},
           {reg::kPsThdl, 0x0000},
           {reg::kPsThdh, 0x0000},
           // Last: switching the sensor on only after everything else is configured.
           {reg::kPsConf12, encode(conf12)}}};
}

}  // namespace rispa::drivers::vcnl4040
