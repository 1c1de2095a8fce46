#include "rispa/control/estimator.hpp"

#include <cmath>

#include "rispa/control/riccati.hpp"

namespace rispa::control {

EstimatorModel::EstimatorModel(const std::vector<model::HcsParameters>& hcs, const ControllerConfig& c)
    : config_(c), with_disturbance_(c.kf_disturbance_walk_pa > 0.0) {
  const auto grid = static_cast<std::size_t>(c.grid_points);
  phi_.assign(hcs.size() * grid, EstimatorMatrix::Zero());
  gamma_.assign(hcs.size() * grid, EstimatorVector::Zero());
  for (std::size_t i = 0; i < hcs.size(); ++i) {
    for (int j = 0; j < c.grid_points; ++j) {
      // [x5, d], d entering like the command, before the regulator lag: x5's pressure is the effective one
      // (the lag's response to u + d), which the design model's pressure state is. A mismatch of the rig
      // that varies with the motion (its stiffness or damping) is then estimated as the input that, through
      // the lag, explains it, so the law's u = v - d cancels it where it acts rather than one lag late.
      const DesignModel m = design_model(hcs[i], grid_r_mm(c, j) * 1e-3, 0.0);
      EstimatorMatrix a6 = EstimatorMatrix::Zero();
      a6.topLeftCorner<kDesignStates, kDesignStates>() = m.a;
      a6.block<kDesignStates, 1>(0, kDesignStates) = m.b;
      EstimatorVector b6 = EstimatorVector::Zero();
      b6.head<kDesignStates>() = m.b;
      const std::size_t cell = i * grid + static_cast<std::size_t>(j);
      zoh_discretise<kEstimatorStates, 1>(a6, b6, c.sample_period_s, phi_[cell], gamma_[cell]);
    }
  }
  EstimatorVector qd;
  qd << std::pow(c.kf_position_noise_m * 1e3, 2), std::pow(c.kf_velocity_noise_m_s * 1e3, 2), 1e-12, 1e-10,
      std::pow(c.kf_pressure_noise_pa * 1e-3, 2), std::pow(c.kf_disturbance_walk_pa * 1e-3, 2);
  q_ = qd.asDiagonal();
  r_mm2_ = std::pow(c.kf_sensor_noise_m * 1e3, 2);
}

void EstimatorModel::at(std::size_t hcs, double r_mm, EstimatorMatrix& phi,
                        EstimatorVector& gamma) const noexcept {
  const GridPosition g = grid_position(config_, r_mm);
  const std::size_t c = hcs * static_cast<std::size_t>(config_.grid_points) + static_cast<std::size_t>(g.j);
  phi.noalias() = (1.0 - g.w) * phi_[c] + g.w * phi_[c + 1];
  gamma.noalias() = (1.0 - g.w) * gamma_[c] + g.w * gamma_[c + 1];
}

void HcsEstimator::start(const model::HcsParameters& h, const EstimatorModel& model, double r_mm,
                         double pressure_kpa) noexcept {
  const double p_kpa = pressure_kpa;
  x_.setZero();
  x_(0) = r_mm;
  // At rest: k r = A_b p, p the effective pressure (the lag settled at u + d), with r in m and p in Pa: the
  // 1e-3 of mm → m and the 1e-3 of Pa → kPa.
  const double p_rest_kpa = h.stiffness_n_per_m * r_mm * 1e-3 / h.bellows_area_m2 * 1e-3;
  x_(5) = model.with_disturbance() ? p_rest_kpa - p_kpa : 0.0;
  x_(4) = p_kpa + x_(5);
  x_(2) = h.lever_arm_m * h.bellows_area_m2 * x_(4) * 1e3 / h.torsional_stiffness_n_m_per_rad;
  p_.setZero();
  p_.diagonal() << model.sensor_variance_mm2(), 1.0, 1e-4, 1e-4, 1.0, model.with_disturbance() ? 4.0 : 0.0;
}

void HcsEstimator::update(const EstimatorModel& model, std::size_t hcs, double applied_kpa,
                          double measured_mm) noexcept {
  EstimatorMatrix phi;
  EstimatorVector gamma;
  // Predict with the pressure applied over the last period.
  model.at(hcs, x_(0), phi, gamma);
  const EstimatorVector x_pred = phi * x_ + gamma * applied_kpa;
  x_ = x_pred;
  const EstimatorMatrix p_pred = phi * p_ * phi.transpose() + model.process_noise();
  p_ = p_pred;
  if (!model.with_disturbance()) {
    x_(5) = 0.0;
    p_.row(5).setZero();
    p_.col(5).setZero();
  }
  // Correct with the measured r (H = e_1).
  const double innovation = measured_mm - x_(0);
  const double sv = p_(0, 0) + model.sensor_variance_mm2();
  const EstimatorVector gain = p_.col(0) / sv;
  x_.noalias() += gain * innovation;
  const EstimatorMatrix p_upd = p_ - gain * p_.row(0);
  p_ = 0.5 * (p_upd + p_upd.transpose());
}

}  // namespace rispa::control
