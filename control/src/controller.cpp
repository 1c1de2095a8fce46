#include "rispa/control/controller.hpp"

#include <algorithm>
#include <cmath>

namespace rispa::control {

Controller::Controller(std::size_t hcs_count) : state_(hcs_count) {}

namespace {
bool finite(std::span<const double> v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}
}  // namespace

ControlStatus Controller::arm(const ProgramPlan& plan, std::span<const double> measured_r_m,
                              std::span<const double> applied_pressure_pa) noexcept {
  const std::size_t n = state_.size();
  if (plan.hcs_count() != n || measured_r_m.size() != n || applied_pressure_pa.size() != n)
    return ControlStatus::size_mismatch;
  if (!finite(measured_r_m) || !finite(applied_pressure_pa)) return ControlStatus::non_finite_input;
  for (std::size_t i = 0; i < n; ++i) {
    const model::HcsParameters& h = plan.hcs(i);
    const double r_mm = measured_r_m[i] * 1e3;
    const double p_kpa = applied_pressure_pa[i] * 1e-3;
    HcsState& s = state_[i];
    s.x.setZero();
    s.x(0) = r_mm;
    s.x(4) = p_kpa;
    // At rest: k r = A_b (p + d).
    const double p_rest_kpa = h.stiffness_n_per_m * measured_r_m[i] / h.bellows_area_m2 * 1e-3;
    s.x(5) = plan.config().kf_disturbance_walk_pa > 0.0 ? p_rest_kpa - p_kpa : 0.0;
    s.x(2) = h.lever_arm_m * h.bellows_area_m2 * (p_kpa + s.x(5)) * 1e3 / h.torsional_stiffness_n_m_per_rad;
    s.p.setZero();
    const double sensor_var = plan.estimator_sensor_variance_mm2();
    s.p.diagonal() << sensor_var, 1.0, 1e-4, 1e-4, 1.0, plan.config().kf_disturbance_walk_pa > 0.0 ? 4.0 : 0.0;
  }
  armed_ = true;
  return ControlStatus::ok;
}

void Controller::disarm() noexcept { armed_ = false; }

ControlStatus Controller::update(const ProgramPlan& plan, double t_s, std::span<const double> measured_r_m,
                                 std::span<const double> applied_pressure_pa, std::span<double> command_pa) noexcept {
  const std::size_t n = state_.size();
  if (command_pa.size() != n || plan.hcs_count() != n || measured_r_m.size() != n || applied_pressure_pa.size() != n) {
    std::fill(command_pa.begin(), command_pa.end(), 0.0);
    return ControlStatus::size_mismatch;
  }
  if (!armed_) {
    std::fill(command_pa.begin(), command_pa.end(), 0.0);
    return ControlStatus::not_armed;
  }
  if (!finite(measured_r_m) || !finite(applied_pressure_pa) || !std::isfinite(t_s)) {
    std::fill(command_pa.begin(), command_pa.end(), 0.0);
    return ControlStatus::non_finite_input;
  }
  const ControllerConfig& c = plan.config();
  const auto sample = static_cast<std::int64_t>(std::llround(t_s / plan.sample_period_s()));
  const EstimatorMatrix& q = plan.estimator_process_noise();
  const double r_var = plan.estimator_sensor_variance_mm2();
  const bool with_disturbance = c.kf_disturbance_walk_pa > 0.0;
  EstimatorMatrix phi;
  EstimatorVector gamma;
  TickGains g;
  for (std::size_t i = 0; i < n; ++i) {
    HcsState& s = state_[i];
    // Predict with the pressure applied over the last period.
    plan.estimator_model(i, s.x(0), phi, gamma);
    const EstimatorVector x_pred = phi * s.x + gamma * (applied_pressure_pa[i] * 1e-3);
    s.x = x_pred;
    const EstimatorMatrix p_pred = phi * s.p * phi.transpose() + q;
    s.p = p_pred;
    if (!with_disturbance) {
      s.x(5) = 0.0;
      s.p.row(5).setZero();
      s.p.col(5).setZero();
    }
    // Correct with the measured r (H = e_1).
    const double innovation = measured_r_m[i] * 1e3 - s.x(0);
    const double sv = s.p(0, 0) + r_var;
    const EstimatorVector gain = s.p.col(0) / sv;
    s.x.noalias() += gain * innovation;
    const EstimatorMatrix p_upd = s.p - gain * s.p.row(0);
    s.p = 0.5 * (p_upd + p_upd.transpose());

    plan.gains(i, sample, s.x(0), c.mode, g);
    // The design model's pressure state is the effective pressure p + d (the set-point v = u + d passes the same
    // lag), so the law is v = u_ff - K [r, r', theta, theta', p + d] and the command u = v - d.
    DesignVector xd = s.x.head<kDesignStates>();
    xd(4) += s.x(5);
    const double u_kpa = g.u_ff_kpa - g.k.dot(xd) - s.x(5);
    command_pa[i] = std::clamp(u_kpa * 1e3, c.pressure_min_pa, c.pressure_max_pa);
    if (!std::isfinite(command_pa[i])) command_pa[i] = 0.0;
  }
  return ControlStatus::ok;
}

HcsEstimate Controller::estimate(std::size_t i) const noexcept {
  const EstimatorVector& x = state_[i].x;
  return {x(0) * 1e-3, x(1) * 1e-3, x(2), x(3)};
}

double Controller::regulator_pressure_estimate_pa(std::size_t i) const noexcept { return state_[i].x(4) * 1e3; }
double Controller::disturbance_estimate_pa(std::size_t i) const noexcept { return state_[i].x(5) * 1e3; }

}  // namespace rispa::control
