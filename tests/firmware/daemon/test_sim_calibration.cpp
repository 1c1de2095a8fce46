// config/sim.toml's calibration tables are the simulated plant's sensor curve at the configured
// integration time, LED current and pulses (tools/calibration_table.py writes them): every point
// on the curve, and the table's piecewise-linear inverse within 0.02 mm of the curve's inverse.

#include <catch2/catch.hpp>
#include <cmath>

#include "drivers/vcnl4040/config.hpp"
#include "drivers/vcnl4040/registers.hpp"
#include "rispa/model/sensor_curve.hpp"
#include "sim_rig.hpp"

TEST_CASE("sim.toml calibration tables match the plant's sensor curve", "[daemon][config]") {
  namespace vcnl = rispa::drivers::vcnl4040;
  const auto configuration = rispa::testing::sim_configuration();
  const rispa::model::SensorCurve curve(configuration.plant->realism.sensor);
  const auto& sensors = configuration.daemon.sensors;
  REQUIRE(sensors.size() == configuration.hcs_count());
  for (const vcnl::SensorConfig& sensor : sensors) {
    const double gain =
        vcnl::gain_vs_reference(sensor.integration_time, sensor.led_current, sensor.multi_pulse);
    REQUIRE(sensor.calibration.size() >= 2);
    for (const vcnl::CalibrationPoint& point : sensor.calibration) {
      INFO(sensor.name << " at " << point.distance_mm << " mm");
      CHECK(point.counts == Approx(curve.counts(point.distance_mm * 1e-3) * gain).margin(0.06));
      CHECK(point.counts < rispa::model::kSensorFullScaleCounts);
    }
    // The stroke is covered, and interpolating the table inverts the curve closely.
    CHECK(sensor.calibration.front().distance_mm <= 0.0);
    CHECK(sensor.calibration.back().distance_mm >= configuration.model.hcs.front().stroke_m * 1e3);
    const vcnl::Calibration table(sensor.calibration);
    for (double r_mm = 0.05; r_mm < 24.9; r_mm += 0.1) {
      INFO(sensor.name << " at " << r_mm << " mm");
      CHECK(std::abs(table.distance_mm(curve.counts(r_mm * 1e-3) * gain) - r_mm) < 0.02);
    }
  }
}
