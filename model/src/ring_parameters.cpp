#include "rispa/model/ring_parameters.hpp"

#include <array>
#include <cmath>
#include <string>

namespace rispa::model {

RingParameters RingParameters::defaults(std::size_t ring_count) {
  return RingParameters{ring_count, std::vector<HcsParameters>(ring_count * kHcsPerRing)};
}

std::optional<RingParameterError> validate(const RingParameters& parameters) {
  if (parameters.ring_count == 0) {
    return RingParameterError{std::nullopt, {"ring_count", "must be at least 1"}};
  }
  if (parameters.hcs.size() != parameters.ring_count * kHcsPerRing) {
    return RingParameterError{std::nullopt,
                              {"ring_count", std::to_string(parameters.ring_count) + " rings need " +
                                                 std::to_string(parameters.ring_count * kHcsPerRing) +
                                                 " HCS, got " + std::to_string(parameters.hcs.size())}};
  }
  for (std::size_t i = 0; i < parameters.hcs.size(); ++i) {
    if (auto error = validate(parameters.hcs[i])) return RingParameterError{i, *std::move(error)};
  }
  return std::nullopt;
}

namespace {

// 1/τ enters the exponential of the linear part: a denormal τ makes it infinite and the whole plant NaN.
// Below a microsecond the lag is invisible at any substep: give 0 for "no lag".
std::optional<ParameterError> check_regulator(double time_constant_s) {
  if (!std::isfinite(time_constant_s) || time_constant_s < 0.0 || time_constant_s > 10.0) {
    return ParameterError{"regulator_time_constant_s",
                          "must be in [0, 10] s, got " + std::to_string(time_constant_s)};
  }
  if (time_constant_s > 0.0 && time_constant_s < 1e-6) {
    return ParameterError{"regulator_time_constant_s",
                          "must be 0 (no lag) or at least 1e-6 s, got " + std::to_string(time_constant_s)};
  }
  return std::nullopt;
}

}  // namespace

std::optional<RealismError> validate_per_hcs(const PlantRealism& realism) {
  if (auto error = validate(realism)) return RealismError{std::nullopt, *std::move(error)};
  for (std::size_t i = 0; i < realism.hcs.size(); ++i) {
    const HcsRealism& h = realism.hcs[i];
    if (auto error = check_regulator(h.regulator_time_constant_s)) return RealismError{i, *error};
    if (!std::isfinite(h.sensor_gain) || !(h.sensor_gain > 0.0)) {
      return RealismError{
          i, {"sensor_gain", "must be a finite value > 0, got " + std::to_string(h.sensor_gain)}};
    }
    const SensorCurveParameters curve = realism.sensor_of(i);
    // The target must stay in front of the sensor at rest (the curve has a pole where the gap is 0).
    if (!std::isfinite(h.sensor_offset_m) || !(curve.rest_distance_m > 0.0)) {
      return RealismError{
          i, {"sensor_offset_mm", "leaves no distance between the sensor and its target at rest"}};
    }
  }
  return std::nullopt;
}

std::optional<ParameterError> validate(const PlantRealism& realism) {
  const auto finite_at_least = [](const char* field, double value, double min,
                                  bool strict) -> std::optional<ParameterError> {
    if (std::isfinite(value) && (strict ? value > min : value >= min)) return std::nullopt;
    return ParameterError{field, std::string("must be a finite value ") + (strict ? "> " : ">= ") +
                                     std::to_string(min) + ", got " + std::to_string(value)};
  };
  const SensorCurveParameters& s = realism.sensor;
  const auto checks = std::to_array<std::optional<ParameterError>>({
      finite_at_least("regulator_time_constant_s", realism.regulator_time_constant_s, 0.0, false),
      finite_at_least("dac_full_scale_pa", realism.dac_full_scale_pa, 0.0, true),
      finite_at_least("sensor.scale_counts_m2", s.scale_counts_m2, 0.0, true),
      finite_at_least("sensor.offset_m", s.offset_m, 0.0, false),
      finite_at_least("sensor.baseline_counts", s.baseline_counts, 0.0, false),
      finite_at_least("sensor.rest_distance_m", s.rest_distance_m, 0.0, true),
      finite_at_least("sensor_noise_counts", realism.sensor_noise_counts, 0.0, false),
      finite_at_least("integration_step_s", realism.integration_step_s, 0.0, true),
  });
  for (const auto& check : checks) {
    if (check) return check;
  }
  if (realism.dac_bits < 1 || realism.dac_bits > 24) {
    return ParameterError{"dac_bits", "must be in [1, 24], got " + std::to_string(realism.dac_bits)};
  }
  if (s.baseline_counts >= kSensorFullScaleCounts) {
    return ParameterError{"sensor.baseline_counts", "must be below the 16-bit full scale (65535)"};
  }
  if (realism.regulator_time_constant_s > 0.0) {
    if (auto error = check_regulator(realism.regulator_time_constant_s)) return error;
  }
  // The nonlinear remainder is explicit; beyond 10 ms its own stiffness (≈ 300 s⁻¹) limits stability.
  if (realism.integration_step_s > 0.01) {
    return ParameterError{"integration_step_s", "must be at most 0.01 s"};
  }
  return std::nullopt;
}

}  // namespace rispa::model
