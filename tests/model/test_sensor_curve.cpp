#include <catch2/catch.hpp>

#include "rispa/model/sensor_curve.hpp"

using rispa::model::SensorCurve;
using rispa::model::SensorCurveParameters;

TEST_CASE("Sensor curve: default counts span the stroke inside the 16-bit range") {
  const SensorCurve curve;
  const SensorCurveParameters p = curve.parameters();
  const double gap0 = p.rest_distance_m + p.offset_m;
  CHECK(curve.counts(0.0) == Approx(p.scale_counts_m2 / (gap0 * gap0) + p.baseline_counts));
  CHECK(curve.counts(0.0) > 50000.0);
  CHECK(curve.counts(0.0) < 65535.0);
  CHECK(curve.counts(0.020) > 1000.0);
  CHECK(curve.counts(0.020) < 5000.0);
  // Monotone: counts fall as the HCS contracts away from the sensor.
  for (double r = 0.0; r < 0.020; r += 0.001) CHECK(curve.counts(r + 0.001) < curve.counts(r));
}

TEST_CASE("Sensor curve: radial_m inverts counts over and beyond the stroke") {
  const SensorCurve curve(SensorCurveParameters{2.0, 0.001, 300.0, 0.005});
  for (double r = -0.002; r <= 0.030; r += 0.0005) {
    CHECK(curve.radial_m(curve.counts(r)) == Approx(r).margin(1e-12));
  }
  CHECK(std::isinf(curve.radial_m(300.0)));
  CHECK(std::isinf(curve.radial_m(10.0)));
}

TEST_CASE("Sensor curve: quantisation rounds and saturates") {
  const SensorCurve curve;
  CHECK(SensorCurve::saturate(1234.4) == 1234);
  CHECK(SensorCurve::saturate(1234.6) == 1235);
  CHECK(SensorCurve::saturate(-3.0) == 0);
  CHECK(SensorCurve::saturate(1e9) == 65535);
  CHECK(SensorCurve::saturate(std::nan("")) == 0);
  // Closer than the rest distance the signal saturates; behind the optical offset it is infinite.
  CHECK(curve.quantised_counts(-0.001) == 65535);
  CHECK(curve.quantised_counts(-1.0) == 65535);
  CHECK(curve.quantised_counts(0.010) == SensorCurve::saturate(curve.counts(0.010)));
}
