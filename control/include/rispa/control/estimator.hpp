#pragma once
// The controller's Kalman filter, per HCS, on the sampled design model with an input disturbance:
// state [r, r', theta, theta', p, d] (mm, mm/s, rad, rad/s, kPa, kPa), measurement r.
//
// EstimatorModel tabulates the ZOH model x+ = phi x + gamma u on the plan's grid over r (built with the plan,
// off the control thread); HcsEstimator is one HCS's filter, noexcept and allocation-free.

#include <cstddef>
#include <vector>

#include "rispa/control/controller_config.hpp"
#include "rispa/control/design_model.hpp"
#include "rispa/model/hcs_parameters.hpp"

namespace rispa::control {

class EstimatorModel {
 public:
  EstimatorModel() = default;
  // Allocates: one (phi, gamma) per HCS and grid point.
  EstimatorModel(const std::vector<model::HcsParameters>& hcs, const ControllerConfig& config);

  // The model interpolated at r (mm).
  void at(std::size_t hcs, double r_mm, EstimatorMatrix& phi, EstimatorVector& gamma) const noexcept;
  [[nodiscard]] const EstimatorMatrix& process_noise() const noexcept { return q_; }
  [[nodiscard]] double sensor_variance_mm2() const noexcept { return r_mm2_; }
  [[nodiscard]] bool with_disturbance() const noexcept { return with_disturbance_; }

 private:
  ControllerConfig config_;
  std::vector<EstimatorMatrix> phi_;  // [hcs][grid point]
  std::vector<EstimatorVector> gamma_;
  EstimatorMatrix q_ = EstimatorMatrix::Zero();
  double r_mm2_ = 0.01;
  bool with_disturbance_ = true;
};

class HcsEstimator {
 public:
  // Bumpless start: at rest at the measured r (mm) with the applied pressure (kPa), the disturbance estimate
  // explaining any static mismatch between them.
  void start(const model::HcsParameters& hcs, const EstimatorModel& model, double r_mm,
             double pressure_kpa) noexcept;
  // One period: predict with the pressure applied over it (kPa), correct with the measured r (mm).
  void update(const EstimatorModel& model, std::size_t hcs, double applied_kpa, double measured_mm) noexcept;
  [[nodiscard]] const EstimatorVector& state() const noexcept { return x_; }

 private:
  EstimatorVector x_ = EstimatorVector::Zero();
  EstimatorMatrix p_ = EstimatorMatrix::Identity();
};

}  // namespace rispa::control
