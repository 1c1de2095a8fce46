#pragma once
// The controller's design model of one HCS (controller units: mm, mm/s, rad, rad/s, kPa) and the scheduling
// grid over r that the plan's gains and the estimator's model are tabulated on.

#include <Eigen/Core>
#include <cstddef>

#include "rispa/control/controller_config.hpp"
#include "rispa/model/hcs_parameters.hpp"

namespace rispa::control {

inline constexpr int kDesignStates = 5;     // [r mm, r' mm/s, theta rad, theta' rad/s, p kPa]
inline constexpr int kEstimatorStates = 6;  // design states + input disturbance d (kPa)
using DesignVector = Eigen::Matrix<double, kDesignStates, 1>;
using DesignMatrix = Eigen::Matrix<double, kDesignStates, kDesignStates>;
using GainRow = Eigen::Matrix<double, 1, kDesignStates>;
using EstimatorVector = Eigen::Matrix<double, kEstimatorStates, 1>;
using EstimatorMatrix = Eigen::Matrix<double, kEstimatorStates, kEstimatorStates>;

// The design model of one HCS in controller units (continuous time), with the lag state of its
// regulator_lag_s (0 is modelled as a 0.1 ms lag: p follows u within the period).
struct DesignModel {
  DesignMatrix a = DesignMatrix::Zero();
  DesignVector b = DesignVector::Zero();
};
DesignModel design_model(const model::HcsParameters& hcs, double r_m, double theta_dot_rad_s);

// Where r (mm) falls on the grid: between points j and j + 1, weight w on j + 1 (clamped to the grid; a
// non-finite r reads as the grid's first point).
struct GridPosition {
  int j = 0;
  double w = 0.0;
};
[[nodiscard]] GridPosition grid_position(const ControllerConfig& config, double r_mm) noexcept;
[[nodiscard]] double grid_r_mm(const ControllerConfig& config, int grid_index) noexcept;

}  // namespace rispa::control
