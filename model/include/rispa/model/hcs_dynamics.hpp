#pragma once
// Nonlinear mass-spring-damper model of one HCS (model/README.md, "One HCS"), SI units:
// state x = [r, r_dot, theta, theta_dot] (m, m/s, rad, rad/s), input u = bellows gauge pressure (Pa).
//
//   m r'' + c r' + k r - 1/2 I'(r) theta'^2        = A_b p
//   I(r) theta'' + I'(r) r' theta' + c_t theta' + k_t theta = e A_b p
//   I(r) = m/2 ((a0 - r)^2 + b^2),   I'(r) = -m (a0 - r)
//
// Every function is allocation-free and noexcept: they run inside the control loop.

#include <Eigen/Core>

#include "rispa/model/hcs_parameters.hpp"

namespace rispa::model {

inline constexpr int kHcsStateSize = 4;
using HcsState = Eigen::Matrix<double, kHcsStateSize, 1>;
using HcsMatrix = Eigen::Matrix<double, kHcsStateSize, kHcsStateSize>;
using HcsInputVector = Eigen::Matrix<double, kHcsStateSize, 1>;

enum HcsStateIndex : Eigen::Index { kRadial = 0, kRadialRate = 1, kAngle = 2, kAngleRate = 3 };

class HcsDynamics {
 public:
  explicit HcsDynamics(const HcsParameters& parameters) noexcept : p_(parameters) {}

  [[nodiscard]] const HcsParameters& parameters() const noexcept { return p_; }

  // Moment of inertia about the ring axis and its derivative with respect to r.
  [[nodiscard]] double inertia(double r) const noexcept;
  [[nodiscard]] double inertia_derivative(double r) const noexcept;

  // Input-affine form x' = f(x) + g(x) u.
  [[nodiscard]] HcsState drift(const HcsState& x) const noexcept;
  [[nodiscard]] HcsInputVector input_gain(const HcsState& x) const noexcept;
  [[nodiscard]] HcsState derivative(const HcsState& x, double pressure_pa) const noexcept;

  // State-dependent coefficient form: A(x) x = f(x), B(x) = g(x).
  [[nodiscard]] HcsMatrix sdc_a(const HcsState& x) const noexcept;
  [[nodiscard]] HcsInputVector sdc_b(const HcsState& x) const noexcept { return input_gain(x); }

  // T + V, for energy checks.
  [[nodiscard]] double kinetic_energy(const HcsState& x) const noexcept;
  [[nodiscard]] double potential_energy(const HcsState& x) const noexcept;

 private:
  HcsParameters p_;
};

}  // namespace rispa::model
