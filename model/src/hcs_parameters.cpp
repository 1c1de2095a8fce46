#include "rispa/model/hcs_parameters.hpp"

#include <array>
#include <cmath>
#include <utility>

namespace rispa::model {
namespace {

std::optional<ParameterError> require_positive(const char* field, double value) {
  if (std::isfinite(value) && value > 0.0) return std::nullopt;
  return ParameterError{field, "must be a finite value > 0, got " + std::to_string(value)};
}

}  // namespace

std::optional<ParameterError> validate(const HcsParameters& p) {
  const auto positive = std::to_array<std::pair<const char*, double>>({
      {"mass_kg", p.mass_kg},
      {"stiffness_n_per_m", p.stiffness_n_per_m},
      {"damping_n_s_per_m", p.damping_n_s_per_m},
      {"bellows_area_m2", p.bellows_area_m2},
      {"inner_radius_m", p.inner_radius_m},
      {"outer_radius_m", p.outer_radius_m},
      {"torsional_stiffness_n_m_per_rad", p.torsional_stiffness_n_m_per_rad},
      {"torsional_damping_n_m_s_per_rad", p.torsional_damping_n_m_s_per_rad},
      {"stroke_m", p.stroke_m},
  });
  for (const auto& [field, value] : positive) {
    if (auto error = require_positive(field, value)) return error;
  }
  if (!std::isfinite(p.lever_arm_m) || p.lever_arm_m < 0.0) {
    return ParameterError{"lever_arm_m",
                          "must be a finite value >= 0 (0 leaves the lateral mode uncontrolled)"};
  }
  if (!std::isfinite(p.regulator_lag_s) || p.regulator_lag_s < 0.0 || p.regulator_lag_s > 1.0) {
    return ParameterError{"regulator_lag_s", "must be in [0, 1] s, got " + std::to_string(p.regulator_lag_s)};
  }
  if (p.inner_radius_m >= p.outer_radius_m) {
    return ParameterError{"inner_radius_m", "must be smaller than outer_radius_m (a0 < b)"};
  }
  if (p.stroke_m >= p.inner_radius_m) {
    return ParameterError{"stroke_m",
                          "must be smaller than inner_radius_m: the HCS cannot contract past the ring axis"};
  }
  return std::nullopt;
}

}  // namespace rispa::model
