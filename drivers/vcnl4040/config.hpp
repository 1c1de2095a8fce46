#pragma once
// Per-sensor configuration (plain struct; the firmware fills it from the TOML file) and the
// counts -> millimetres calibration table.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "drivers/vcnl4040/registers.hpp"

namespace rispa::drivers::vcnl4040 {

// A table of more points says nothing more: 1000 points are 0.025 mm apart over a 25 mm table, finer than
// the sensor's noise; the bound keeps the configuration small (the lookup is a binary search, ~10 steps).
inline constexpr std::size_t kMaxCalibrationPoints = 1000;

struct CalibrationPoint {
  double counts = 0.0;
  double distance_mm = 0.0;
};

struct MuxChannel {
  std::uint8_t address = 0x70;  // TCA9548A, 0x70..0x77
  std::uint8_t channel = 0;     // 0..7
};

struct SensorConfig {
  std::string name = "hcs1";  // used in every message about this sensor
  std::string bus_path = "/dev/i2c-1";
  std::optional<MuxChannel> mux;  // none: the sensor sits directly on the bus
  // Defaults: the reference configuration of sim::PlantPort (gain 1): 1T at 1/40 samples every 5 ms.
  IntegrationTime integration_time = IntegrationTime::t1;
  Duty duty = Duty::d1_40;
  LedCurrent led_current = LedCurrent::ma50;
  MultiPulse multi_pulse = MultiPulse::p1;
  Persistence persistence = Persistence::p1;
  bool smart_persistence = false;
  bool output_16bit = true;
  // Points in order of increasing distance; counts must fall strictly (closer = brighter).
  std::vector<CalibrationPoint> calibration;
  std::uint32_t recovery_periods = 5;  // good periods before a recovered sensor is healthy again
  std::uint32_t stuck_periods = 50;    // identical PS_DATA for this many periods = stuck; 0 disables

  // Empty when valid, otherwise a message naming the sensor (and the calibration point).
  [[nodiscard]] std::optional<std::string> validate() const;
};

// Checks a set of sensors together: each valid, unique names, no two sensors on the same bus and
// mux channel, a sensor wired directly to a bus is the only one on that bus (they all answer 0x60).
[[nodiscard]] std::optional<std::string> validate(std::span<const SensorConfig> sensors);

// Piecewise-linear counts -> mm over a validated table, clamped at both ends; the segment is found by
// binary search (O(log n) per lookup). No allocation after construction.
class Calibration {
 public:
  explicit Calibration(std::vector<CalibrationPoint> points) : points_(std::move(points)) {}
  [[nodiscard]] double distance_mm(double counts) const noexcept;

 private:
  std::vector<CalibrationPoint> points_;
};

// Validates one table; message names the sensor and the point index (0-based).
[[nodiscard]] std::optional<std::string> validate_calibration(const std::string& sensor_name,
                                                              std::span<const CalibrationPoint> points);

// The register words init() writes, in order, derived from the configuration (sensor switched on).
struct RegisterWrite {
  std::uint8_t reg;
  std::uint16_t value;
};
inline constexpr std::size_t kInitWriteCount = 8;
[[nodiscard]] std::array<RegisterWrite, kInitWriteCount> init_table(const SensorConfig& config) noexcept;

}  // namespace rispa::drivers::vcnl4040
