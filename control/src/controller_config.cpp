#include "rispa/control/controller_config.hpp"

#include <cmath>

#include "rispa/config/section_reader.hpp"

namespace rispa::control {

std::optional<std::string> validate(const ControllerConfig& c) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!positive(c.q_r)) return "q_r: must be > 0";
  if (!non_negative(c.q_v) || !non_negative(c.q_theta) || !non_negative(c.q_omega))
    return "q_v, q_theta, q_omega: must be >= 0";
  if (!positive(c.r)) return "r: must be > 0 (R positive definite)";
  if (!non_negative(c.r_rate)) return "r_rate: must be >= 0";
  if (!non_negative(c.f) || !non_negative(c.f_v)) return "f, f_v: must be >= 0";
  if (!positive(c.sample_period_s) || c.sample_period_s > 1.0) return "sample_period_s: must be in (0, 1] s";
  if (!positive(c.horizon_s) || c.horizon_s < c.sample_period_s || c.horizon_s > 3600.0)
    return "horizon_s: must be in [sample_period_s, 3600] s";
  if (c.grid_points < 2 || c.grid_points > 101) return "grid_points: must be in [2, 101]";
  if (!std::isfinite(c.grid_r_min_m) || !std::isfinite(c.grid_r_max_m) || !(c.grid_r_max_m > c.grid_r_min_m))
    return "grid_r_max_m: must be > grid_r_min_m";
  if (!positive(c.kf_sensor_noise_m)) return "kf_sensor_noise_m: must be > 0";
  if (!non_negative(c.kf_position_noise_m) || !non_negative(c.kf_velocity_noise_m_s) ||
      !non_negative(c.kf_pressure_noise_pa) || !non_negative(c.kf_disturbance_walk_pa))
    return "kf_*_noise: must be >= 0";
  if (!std::isfinite(c.pressure_min_pa) || !std::isfinite(c.pressure_max_pa) ||
      !(c.pressure_max_pa > c.pressure_min_pa))
    return "pressure_max_pa: must be > pressure_min_pa";
  return std::nullopt;
}

ControllerConfig load_controller_config(config::SectionReader& s) {
  ControllerConfig c;
  const std::string mode = s.choice_or("mode", "fh_sdre", {"fh_sdre", "sdre"});
  c.mode = mode == "sdre" ? ControlMode::sdre : ControlMode::fh_sdre;
  c.q_r = s.number_or("q_r", c.q_r, 1e-12, 1e12);
  c.q_v = s.number_or("q_v", c.q_v, 0.0, 1e12);
  c.q_theta = s.number_or("q_theta", c.q_theta, 0.0, 1e12);
  c.q_omega = s.number_or("q_omega", c.q_omega, 0.0, 1e12);
  c.r = s.number_or("r", c.r, 1e-12, 1e12);
  c.r_rate = s.number_or("r_rate", c.r_rate, 0.0, 1e12);
  c.f = s.number_or("f", c.f, 0.0, 1e12);
  c.f_v = s.number_or("f_v", c.f_v, 0.0, 1e12);
  c.horizon_s = s.number_or("horizon_s", c.horizon_s, 1e-3, 3600.0);
  c.sample_period_s = s.number_or("sample_period_s", c.sample_period_s, 1e-4, 1.0);
  if (s.has("regulator_lag_s")) {
    s.fail("regulator_lag_s",
           "moved to the model: set [model] regulator_lag_s (every HCS) or [[model.hcs]] regulator_lag_s");
  }
  const std::string terminal = s.choice_or("periodic_terminal", "cost_to_go", {"cost_to_go", "weight_f"});
  c.periodic_terminal = terminal == "weight_f" ? PeriodicTerminal::weight_f : PeriodicTerminal::cost_to_go;
  c.preview = s.boolean_or("preview", c.preview);
  c.saturation_aware = s.boolean_or("saturation_aware", c.saturation_aware);
  c.grid_r_min_m = s.number_or("grid_r_min_m", c.grid_r_min_m, -0.01, 0.05);
  c.grid_r_max_m = s.number_or("grid_r_max_m", c.grid_r_max_m, -0.01, 0.05);
  c.grid_points = static_cast<int>(s.integer_or("grid_points", c.grid_points, 2, 101));
  c.kf_sensor_noise_m = s.number_or("kf_sensor_noise_m", c.kf_sensor_noise_m, 1e-9, 0.01);
  c.kf_position_noise_m = s.number_or("kf_position_noise_m", c.kf_position_noise_m, 0.0, 0.01);
  c.kf_velocity_noise_m_s = s.number_or("kf_velocity_noise_m_s", c.kf_velocity_noise_m_s, 0.0, 1.0);
  c.kf_pressure_noise_pa = s.number_or("kf_pressure_noise_pa", c.kf_pressure_noise_pa, 0.0, 1e5);
  c.kf_disturbance_walk_pa = s.number_or("kf_disturbance_walk_pa", c.kf_disturbance_walk_pa, 0.0, 1e5);
  c.pressure_min_pa = s.number_or("pressure_min_pa", c.pressure_min_pa, 0.0, 1e6);
  c.pressure_max_pa = s.number_or("pressure_max_pa", c.pressure_max_pa, 0.0, 1e6);
  if (c.sample_period_s > c.horizon_s) s.fail("horizon_s", "must be at least sample_period_s");
  if (!(c.grid_r_max_m > c.grid_r_min_m)) s.fail("grid_r_max_m", "must be greater than grid_r_min_m");
  if (!(c.pressure_max_pa > c.pressure_min_pa))
    s.fail("pressure_max_pa", "must be greater than pressure_min_pa");
  s.reject_unknown_keys();
  if (auto error = validate(c)) s.fail("", *error);
  return c;
}

}  // namespace rispa::control
