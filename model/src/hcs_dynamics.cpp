#include "rispa/model/hcs_dynamics.hpp"

namespace rispa::model {

double HcsDynamics::inertia(double r) const noexcept {
  const double lever = p_.inner_radius_m - r;
  return 0.5 * p_.mass_kg * (lever * lever + p_.outer_radius_m * p_.outer_radius_m);
}

double HcsDynamics::inertia_derivative(double r) const noexcept {
  return -p_.mass_kg * (p_.inner_radius_m - r);
}

HcsState HcsDynamics::drift(const HcsState& x) const noexcept {
  const double r = x(kRadial);
  const double r_dot = x(kRadialRate);
  const double theta = x(kAngle);
  const double theta_dot = x(kAngleRate);
  const double di = inertia_derivative(r);
  HcsState f;
  f << r_dot,
      (-p_.stiffness_n_per_m * r - p_.damping_n_s_per_m * r_dot + 0.5 * di * theta_dot * theta_dot) /
          p_.mass_kg,
      theta_dot,
      (-p_.torsional_stiffness_n_m_per_rad * theta - p_.torsional_damping_n_m_s_per_rad * theta_dot -
       di * r_dot * theta_dot) /
          inertia(r);
  return f;
}

HcsInputVector HcsDynamics::input_gain(const HcsState& x) const noexcept {
  HcsInputVector g;
  g << 0.0, p_.bellows_area_m2 / p_.mass_kg, 0.0, p_.lever_arm_m * p_.bellows_area_m2 / inertia(x(kRadial));
  return g;
}

HcsState HcsDynamics::derivative(const HcsState& x, double pressure_pa) const noexcept {
  return drift(x) + input_gain(x) * pressure_pa;
}

HcsMatrix HcsDynamics::sdc_a(const HcsState& x) const noexcept {
  const double r = x(kRadial);
  const double theta_dot = x(kAngleRate);
  const double i = inertia(r);
  const double di = inertia_derivative(r);
  HcsMatrix a;
  a << 0.0, 1.0, 0.0, 0.0, -p_.stiffness_n_per_m / p_.mass_kg, -p_.damping_n_s_per_m / p_.mass_kg, 0.0,
      di * theta_dot / (2.0 * p_.mass_kg), 0.0, 0.0, 0.0, 1.0, 0.0, -di * theta_dot / i,
      -p_.torsional_stiffness_n_m_per_rad / i, -p_.torsional_damping_n_m_s_per_rad / i;
  return a;
}

double HcsDynamics::kinetic_energy(const HcsState& x) const noexcept {
  return 0.5 * p_.mass_kg * x(kRadialRate) * x(kRadialRate) +
         0.5 * inertia(x(kRadial)) * x(kAngleRate) * x(kAngleRate);
}

double HcsDynamics::potential_energy(const HcsState& x) const noexcept {
  return 0.5 * p_.stiffness_n_per_m * x(kRadial) * x(kRadial) +
         0.5 * p_.torsional_stiffness_n_m_per_rad * x(kAngle) * x(kAngle);
}

}  // namespace rispa::model
