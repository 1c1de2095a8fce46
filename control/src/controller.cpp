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

ControlStatus Controller::arm(const ProgramPlan& plan, std::span<const double> measured_r_mm,
                              std::span<const double> applied_pressure_kpa) noexcept {
  const std::size_t n = state_.size();
  if (plan.hcs_count() != n || measured_r_mm.size() != n || applied_pressure_kpa.size() != n)
    return ControlStatus::size_mismatch;
  if (!finite(measured_r_mm) || !finite(applied_pressure_kpa)) return ControlStatus::non_finite_input;
  for (std::size_t i = 0; i < n; ++i)
    state_[i].start(plan.hcs(i), plan.estimator(), measured_r_mm[i], applied_pressure_kpa[i]);
  armed_ = true;
  return ControlStatus::ok;
}

void Controller::disarm() noexcept { armed_ = false; }

ControlStatus Controller::update(const ProgramPlan& plan, double t_s, std::span<const double> measured_r_mm,
                                 std::span<const double> applied_pressure_kpa,
                                 std::span<double> command_kpa) noexcept {
  const std::size_t n = state_.size();
  const auto vent = [&](ControlStatus status) {
    std::fill(command_kpa.begin(), command_kpa.end(), 0.0);
    return status;
  };
  if (command_kpa.size() != n || plan.hcs_count() != n || measured_r_mm.size() != n ||
      applied_pressure_kpa.size() != n) {
    return vent(ControlStatus::size_mismatch);
  }
  if (!armed_) return vent(ControlStatus::not_armed);
  if (!finite(measured_r_mm) || !finite(applied_pressure_kpa) || !std::isfinite(t_s)) {
    return vent(ControlStatus::non_finite_input);
  }
  const ControllerConfig& c = plan.config();
  const std::int64_t sample = plan.sample_at(t_s);
  if (!plan.ready(sample)) return vent(ControlStatus::plan_not_ready);
  TickGains g;
  for (std::size_t i = 0; i < n; ++i) {
    HcsEstimator& estimator = state_[i];
    estimator.update(plan.estimator(), i, applied_pressure_kpa[i], measured_r_mm[i]);
    const EstimatorVector& x = estimator.state();
    plan.gains(i, sample, x(0), c.mode, g);
    // The estimator's pressure state is the effective pressure, the lag's response to v = u + d (d enters
    // before the lag, estimator.cpp), as the design model's: the law is v = u_ff - K x, the command v - d.
    const double u_kpa = g.u_ff_kpa - g.k.dot(x.head<kDesignStates>()) - x(5);
    command_kpa[i] = std::clamp(u_kpa, c.pressure_min_pa * 1e-3, c.pressure_max_pa * 1e-3);
    if (!std::isfinite(command_kpa[i])) command_kpa[i] = 0.0;
  }
  return ControlStatus::ok;
}

HcsEstimate Controller::estimate(std::size_t i) const noexcept {
  const EstimatorVector& x = state_[i].state();
  return {x(0), x(1), x(2), x(3)};
}

double Controller::disturbance_estimate_kpa(std::size_t i) const noexcept { return state_[i].state()(5); }

}  // namespace rispa::control
