#pragma once
// A small stand-in for model's SimulatedPlant behind sim::PlantPort: a target distance per channel
// with the VCNL4040-like curve counts = gain * (a / (d + d0)^2 + b), and a regulator whose outlet
// pressure follows its set-point with a first-order lag advanced by step().
#include <array>
#include <chrono>
#include <cstddef>
#include <vector>

#include "drivers/sim/plant_port.hpp"
#include "drivers/vcnl4040/config.hpp"

namespace rispa::drivers::testing {

inline constexpr std::size_t kChannels = 5;

struct FakePlant final : sim::PlantPort {
  static constexpr double kA = 1.6e6;  // counts mm^2
  static constexpr double kD0 = 1.2;   // mm
  static constexpr double kB = 500.0;  // counts

  std::array<double, kChannels> distance_mm{10, 10, 10, 10, 10};
  std::array<double, kChannels> setpoint_kpa{};
  std::array<double, kChannels> outlet_kpa{};
  std::array<double, kChannels> last_gain{};
  std::size_t setpoint_calls = 0;

  static double counts_at(double d_mm, double gain) {
    return gain * (kA / ((d_mm + kD0) * (d_mm + kD0)) + kB);
  }

  double proximity_counts(std::size_t channel, double gain) override {
    last_gain[channel] = gain;
    return counts_at(distance_mm[channel], gain);
  }
  void set_pressure_setpoint_kpa(std::size_t channel, double p) override {
    setpoint_kpa[channel] = p;
    ++setpoint_calls;
  }
  double outlet_pressure_kpa(std::size_t channel) override { return outlet_kpa[channel]; }

  // First-order regulator lag, time constant tau, over dt.
  void step(double dt_s, double tau_s = 0.05) {
    for (std::size_t i = 0; i < kChannels; ++i)
      outlet_kpa[i] += (setpoint_kpa[i] - outlet_kpa[i]) * (dt_s / (tau_s + dt_s));
  }
};

// A calibration table for the fake curve at gain 1, 1..40 mm.
inline std::vector<vcnl4040::CalibrationPoint> fake_calibration() {
  std::vector<vcnl4040::CalibrationPoint> points;
  for (double d = 1.0; d <= 40.0; d += 0.5) points.push_back({FakePlant::counts_at(d, 1.0), d});
  return points;
}

// Five sensors on /dev/i2c-1 behind a TCA9548A at 0x70, channels 0..4 (the board's wiring).
inline std::vector<vcnl4040::SensorConfig> board_sensor_configs() {
  std::vector<vcnl4040::SensorConfig> configs;
  for (std::size_t i = 0; i < kChannels; ++i) {
    vcnl4040::SensorConfig c;
    c.name = "hcs" + std::to_string(i + 1);
    c.mux = vcnl4040::MuxChannel{0x70, static_cast<std::uint8_t>(i)};
    c.calibration = fake_calibration();
    c.recovery_periods = 3;
    c.stuck_periods = 0;  // the fake plant is noise-free: tests that want stuck detection enable it
    configs.push_back(c);
  }
  return configs;
}

}  // namespace rispa::drivers::testing
