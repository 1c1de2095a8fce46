#include "calibrate_sensors.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "daemon_reply.hpp"
#include "rispa/config/includes.hpp"
#include "rispa/config/section_reader.hpp"

namespace rispa::commissioning {
namespace {

constexpr const char* kHow = "rispactl calibrate sensors";

struct RigInfo {
  std::size_t hcs = 0;
  bool simulated_gauge = false;
  std::string config;
  double shortest_stroke_mm = 0.0;
  double table_from_mm = 0.0;
  double table_to_mm = 0.0;
  std::vector<double> full_scale_counts;
};

RigInfo rig_info(const Requester& request) {
  const nlohmann::json reply = checked(request({{"cmd", "calibrate"}, {"action", "info"}}));
  RigInfo rig;
  rig.hcs = reply.at("hcs").get<std::size_t>();
  rig.simulated_gauge = reply.at("simulated_gauge").get<bool>();
  rig.config = reply.at("config").get<std::string>();
  const auto strokes = reply.at("stroke_mm").get<std::vector<double>>();
  rig.shortest_stroke_mm = *std::min_element(strokes.begin(), strokes.end());
  rig.table_from_mm = reply.at("table_mm").at(0).get<double>();
  rig.table_to_mm = reply.at("table_mm").at(1).get<double>();
  rig.full_scale_counts = reply.at("full_scale_counts").get<std::vector<double>>();
  return rig;
}

std::vector<double> gauge_points(const CalibrateSensorsOptions& options, const RigInfo& rig) {
  std::vector<double> points = options.points_mm;
  if (points.empty()) {
    for (int k = 0; k <= 10; ++k) points.push_back(rig.shortest_stroke_mm * k / 10.0);
  }
  std::sort(points.begin(), points.end());
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!(points[k] >= 0.0 && points[k] <= rig.shortest_stroke_mm))
      throw Refused("--points: each lies in [0, " + std::to_string(rig.shortest_stroke_mm) +
                    "] mm (the stroke)");
    if (k > 0 && points[k] == points[k - 1]) throw Refused("--points: a position is given twice");
  }
  if (points.size() < 4) throw Refused("--points: at least 4 positions (the curve has 3 parameters)");
  return points;
}

// Asks on `out`, answers from `in`: true to go on (Enter), false to abort ("q" or end of input).
bool confirm(std::istream& in, std::ostream& out, const std::string& prompt) {
  out << prompt << std::flush;
  std::string line;
  if (!std::getline(in, line)) return false;
  return line.find_first_not_of(" \t\r") == std::string::npos || (line[0] != 'q' && line[0] != 'Q');
}

std::string utc_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::ostringstream text;
  text << std::put_time(&utc, "%Y-%m-%dT%H:%M:%SZ");
  return text.str();
}

std::string fixed(double value, int precision) {
  std::ostringstream text;
  text << std::fixed << std::setprecision(precision) << value;
  return text.str();
}

// One gauge position: every HCS's counts (true: measured; false: aborted by the operator).
bool measure(const Requester& request, const CalibrateSensorsOptions& options, const RigInfo& rig,
             double position_mm, std::vector<std::vector<GaugePoint>>& accepted, std::istream& in,
             std::ostream& out) {
  for (;;) {
    nlohmann::json sample = {{"cmd", "calibrate"},
                             {"action", "sample"},
                             {"samples", options.samples},
                             {"settle_s", options.settle_s}};
    if (rig.simulated_gauge) {
      sample["hold_mm"] = position_mm;
    } else if (options.interactive &&
               !confirm(in, out,
                        "Place the " + fixed(position_mm, 3) +
                            " mm gauge block in every HCS, then press Enter (q: abort): ")) {
      return false;
    }
    const nlohmann::json reply = checked(request(sample));
    const auto series = reply.at("counts").get<std::vector<std::vector<double>>>();
    bool all_accepted = true;
    std::vector<std::string> rejected(rig.hcs);
    for (std::size_t i = 0; i < rig.hcs; ++i) {
      const PointStats stats = point_stats(series.at(i));
      out << "  HCS " << i + 1 << " at " << std::setw(7) << fixed(position_mm, 3) << " mm: " << std::setw(9)
          << fixed(stats.mean_counts, 1) << " counts, noise " << fixed(stats.noise_counts, 1) << ", drift "
          << fixed(stats.drift_counts, 1);
      if (auto reason = rejection(stats, options.thresholds)) {
        out << "  REJECTED: " << *reason << "\n";
        rejected[i] = *reason;
        all_accepted = false;
      } else {
        out << "\n";
      }
    }
    const bool retry = !all_accepted && options.interactive &&
                       confirm(in, out,
                               "Some HCS were rejected: Enter measures this point again, q keeps the "
                               "others and drops it for them: ");
    if (retry) continue;
    for (std::size_t i = 0; i < rig.hcs; ++i) {
      if (rejected[i].empty()) accepted[i].push_back({position_mm, point_stats(series.at(i)).mean_counts});
    }
    return true;
  }
}

int run(const Requester& request, const CalibrateSensorsOptions& options, std::istream& in,
        std::ostream& out) {
  const RigInfo rig = rig_info(request);
  const std::vector<double> points = gauge_points(options, rig);
  out << kHow << ": " << rig.hcs << " HCS, " << points.size() << " gauge positions, "
      << (rig.simulated_gauge ? "simulated gauge (the plant holds each HCS)" : "gauge blocks by hand")
      << "\n";
  std::vector<std::vector<GaugePoint>> accepted(rig.hcs);
  for (const double position_mm : points) {
    if (!measure(request, options, rig, position_mm, accepted, in, out)) {
      out << "aborted: nothing written\n";
      return 1;
    }
  }
  std::vector<SensorCalibration> sensors;
  bool failed = false;
  for (std::size_t i = 0; i < rig.hcs; ++i) {
    try {
      SensorCalibration sensor{i + 1, fit_curve(accepted[i]), {}};
      sensor.table = dense_table(sensor.fit, rig.table_from_mm, rig.table_to_mm, rig.full_scale_counts.at(i));
      out << "HCS " << i + 1 << ": fit residual rms " << fixed(sensor.fit.rms_mm, 4) << " mm, max "
          << fixed(sensor.fit.max_mm, 4) << " mm over " << sensor.fit.points.size() << " points (";
      for (std::size_t k = 0; k < sensor.fit.points.size(); ++k)
        out << (k == 0 ? "" : " ") << std::showpos << fixed(sensor.fit.residual_mm[k], 4) << std::noshowpos;
      out << " mm)\n";
      sensors.push_back(std::move(sensor));
    } catch (const std::invalid_argument& problem) {
      out << "HCS " << i + 1 << ": " << problem.what() << "\n";
      failed = true;
    }
  }
  if (failed) {
    out << "calibration failed: nothing written\n";
    return 1;
  }
  const std::string text = calibration_toml(sensors, utc_now(), kHow);
  if (!options.output.empty()) {
    config::write_file_atomically(options.output, text);
    out << "wrote " << options.output << " (not included: add it to the configuration's include = [...])\n";
    return 0;
  }
  const std::filesystem::path config(rig.config);
  const std::filesystem::path output = config.parent_path() / "calibration.toml";
  config::write_file_atomically(output.string(), text);
  const std::string entry = "calibration.toml";
  const bool included = config::add_include(config.string(), entry);
  const int moved = config::remove_array_table_keys(config.string(), "sensor",
                                                    {"calibration_mm", "calibration_counts"}, entry);
  (void)config::parse_file_with_includes(config.string());  // the configuration still reads
  out << "wrote " << output.string() << (included ? "; included it from " : "; already included from ")
      << config.string();
  if (moved > 0) out << " (its own " << moved << " table keys removed)";
  out << "\nrestart rispad to use the new calibration\n";
  return 0;
}

}  // namespace

int calibrate_sensors(const Requester& request, const CalibrateSensorsOptions& options, std::istream& in,
                      std::ostream& out) {
  try {
    return run(request, options, in, out);
  } catch (const Refused& problem) {
    out << "calibration refused: " << problem.what() << "\n";
  } catch (const config::ConfigError& problem) {
    out << "calibration not saved: " << problem.what() << "\n";
  } catch (const nlohmann::json::exception& problem) {
    out << "calibration failed: unexpected reply from rispad (" << problem.what() << ")\n";
  }
  return 1;
}

}  // namespace rispa::commissioning
