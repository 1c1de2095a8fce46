#include "rispa/control/closed_loop.hpp"

#include <algorithm>
#include <cmath>

#include "rispa/model/simulated_plant.hpp"

namespace rispa::control {

model::RingParameters mismatched_ring(const model::RingParameters& nominal, double fraction) {
  model::RingParameters out = nominal;
  for (std::size_t i = 0; i < out.hcs.size(); ++i) {
    const double s = (i % 2 == 0) ? fraction : -fraction;
    model::HcsParameters& h = out.hcs[i];
    h.stiffness_n_per_m *= 1.0 + s;
    h.bellows_area_m2 *= 1.0 - s;
    h.lever_arm_m *= 1.0 + s;
    h.damping_n_s_per_m *= 1.0 - s;
    h.mass_kg *= 1.0 + s;
    h.torsional_stiffness_n_m_per_rad *= 1.0 - s;
    h.torsional_damping_n_m_s_per_rad *= 1.0 + s;
  }
  return out;
}

ClosedLoopResult run_closed_loop(const model::RingParameters& controller_model,
                                 const model::RingParameters& plant, const model::PlantRealism& realism,
                                 const ControllerConfig& config, const model::Reference& reference,
                                 const ClosedLoopOptions& options) {
  PlanResult built = ProgramPlan::build(controller_model, config, reference);
  if (!built.plan) {
    ClosedLoopResult r;
    r.error = built.error;
    return r;
  }
  ClosedLoopResult r = run_closed_loop(*built.plan, plant, realism, reference, options);
  r.plan_build_s = built.plan->build_time_s();
  return r;
}

ClosedLoopResult run_closed_loop(const ProgramPlan& plan, const model::RingParameters& plant_parameters,
                                 const model::PlantRealism& realism, const model::Reference& reference,
                                 const ClosedLoopOptions& options) {
  ClosedLoopResult result;
  const std::size_t n = plan.hcs_count();
  if (plant_parameters.hcs_count() != n || reference.hcs_count() != n) {
    result.error = "plant, plan and reference HCS counts differ";
    return result;
  }
  model::SimulatedPlant plant(plant_parameters, realism);
  Controller controller(n);
  const double dt = plan.sample_period_s();
  const auto steps = static_cast<std::size_t>(std::llround(options.duration_s / dt));
  // The controller takes mm and kPa (its boundary is the data path's), the plant m and Pa.
  std::vector<double> measured_mm(n), applied_kpa(n, 0.0), command_kpa(n, 0.0), command_pa(n, 0.0);
  std::vector<model::ReferenceSample> ref(n);
  auto measure = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      const double r = plant.sensor_curve().radial_m(plant.sensor_counts(i));
      measured_mm[i] = std::isfinite(r) ? r * 1e3 : 50.0;
    }
  };
  measure();
  controller.arm(plan, measured_mm, applied_kpa);

  ClosedLoopLog& log = result.log;
  log.hcs_count = n;
  ClosedLoopMetrics& m = result.metrics;
  std::vector<double> sq(n, 0.0), norm2(n, 0.0), variation(n, 0.0), previous_kpa(n, 0.0);
  bool variation_started = false;
  std::size_t rmse_count = 0;
  const double t_term =
      std::isnan(options.terminal_time_s) ? static_cast<double>(steps) * dt : options.terminal_time_s;
  m.terminal_error_m.assign(n, std::numeric_limits<double>::quiet_NaN());
  m.terminal_velocity_m_s.assign(n, std::numeric_limits<double>::quiet_NaN());
  std::vector<double> final_ref(n);
  {
    std::vector<model::ReferenceSample> fin(n);
    reference.sample(static_cast<double>(steps) * dt, fin);
    for (std::size_t i = 0; i < n; ++i) final_ref[i] = fin[i].z_m;
  }
  std::vector<double> last_outside(n, -1.0);

  for (std::size_t k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    reference.sample(t, ref);
    // Metrics on the true state at t (before this tick's command acts).
    for (std::size_t i = 0; i < n; ++i) {
      const double r = plant.state(i)(model::kRadial);
      if (t >= options.metrics_from_s - 1e-9) sq[i] += (r - ref[i].z_m) * (r - ref[i].z_m);
      if (std::abs(t - t_term) < 0.5 * dt) {
        m.terminal_error_m[i] = std::abs(r - ref[i].z_m);
        m.terminal_velocity_m_s[i] = std::abs(plant.state(i)(model::kRadialRate));
      }
      if (std::abs(r - final_ref[i]) >= options.band_m) last_outside[i] = t;
    }
    if (t >= options.metrics_from_s - 1e-9) ++rmse_count;
    if (k == steps) {
      for (std::size_t i = 0; i < n; ++i) {
        m.final_offset_m.push_back(plant.state(i)(model::kRadial) - final_ref[i]);
      }
      break;
    }
    measure();
    if (controller.update(plan, t, measured_mm, applied_kpa, command_kpa) != ControlStatus::ok)
      ++m.failed_ticks;
    for (std::size_t i = 0; i < n; ++i) command_pa[i] = command_kpa[i] * 1e3;
    plant.set_pressure_setpoints_pa(command_pa);
    const bool scored = t >= options.metrics_from_s - 1e-9;
    for (std::size_t i = 0; i < n; ++i) {
      applied_kpa[i] = command_kpa[i];
      norm2[i] += command_kpa[i] * command_kpa[i];
      if (scored && variation_started) variation[i] += std::abs(command_kpa[i] - previous_kpa[i]);
      previous_kpa[i] = command_kpa[i];
    }
    variation_started = variation_started || scored;
    if (options.keep_log) {
      log.t_s.push_back(t);
      for (std::size_t i = 0; i < n; ++i) {
        const HcsEstimate e = controller.estimate(i);
        log.reference_m.push_back(ref[i].z_m);
        log.true_r_m.push_back(plant.state(i)(model::kRadial));
        log.true_r_dot_m_s.push_back(plant.state(i)(model::kRadialRate));
        log.estimate_r_m.push_back(e.r_mm * 1e-3);
        log.estimate_r_dot_m_s.push_back(e.r_dot_mm_s * 1e-3);
        log.command_pa.push_back(command_pa[i]);
        log.bellows_pressure_pa.push_back(plant.regulator_pressure_pa(i));
        log.disturbance_estimate_pa.push_back(controller.disturbance_estimate_kpa(i) * 1e3);
      }
    }
    plant.advance(dt);
  }
  m.rmse_m.resize(n);
  m.time_to_band_s.resize(n);
  m.control_norm_kpa.resize(n);
  m.command_variation_kpa = variation;
  for (std::size_t i = 0; i < n; ++i) {
    m.rmse_m[i] = rmse_count > 0 ? std::sqrt(sq[i] / static_cast<double>(rmse_count)) : 0.0;
    const double end = static_cast<double>(steps) * dt;
    m.time_to_band_s[i] = last_outside[i] >= end - 0.5 * dt
                              ? std::numeric_limits<double>::infinity()
                              : (last_outside[i] < 0.0 ? 0.0 : last_outside[i] + dt);
    m.control_norm_kpa[i] = std::sqrt(norm2[i]);
    m.mean_rmse_m += m.rmse_m[i] / static_cast<double>(n);
    m.mean_control_norm_kpa += m.control_norm_kpa[i] / static_cast<double>(n);
    m.max_terminal_error_m = std::max(m.max_terminal_error_m, m.terminal_error_m[i]);
    m.max_terminal_velocity_m_s = std::max(m.max_terminal_velocity_m_s, m.terminal_velocity_m_s[i]);
    m.max_time_to_band_s = std::max(m.max_time_to_band_s, m.time_to_band_s[i]);
  }
  return result;
}

}  // namespace rispa::control
