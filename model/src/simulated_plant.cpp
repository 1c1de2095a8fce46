#include "rispa/model/simulated_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "matrix_exponential.hpp"

namespace rispa::model {
namespace {

enum ExtendedIndex : Eigen::Index { kPressure = 4, kSetpoint = 5 };

std::uint64_t stream_seed(std::uint64_t seed, std::size_t index) noexcept {
  return seed ^ (0xD1B54A32D192ED03ULL * (static_cast<std::uint64_t>(index) + 1));
}

}  // namespace

SimulatedPlant::SimulatedPlant(const RingParameters& plant, const PlantRealism& realism)
    : parameters_(plant), realism_(realism), sensor_(realism.sensor) {
  if (plant.hcs.empty()) throw std::invalid_argument("SimulatedPlant: the ring has no HCS");
  if (auto error = validate(realism)) {
    throw std::invalid_argument("SimulatedPlant: " + error->field + ": " + error->message);
  }
  hcs_.reserve(plant.hcs.size());
  for (const HcsParameters& p : plant.hcs) {
    Hcs hcs{HcsDynamics{p}};
    // The θ subsystem's linear part uses the inertia at mid-stroke, which halves the largest remainder.
    const double inverse_inertia = 1.0 / hcs.dynamics.inertia(0.5 * p.stroke_m);
    hcs.inverse_reference_inertia = inverse_inertia;
    ExtendedMatrix& l = hcs.linear;
    l(kRadial, kRadialRate) = 1.0;
    l(kRadialRate, kRadial) = -p.stiffness_n_per_m / p.mass_kg;
    l(kRadialRate, kRadialRate) = -p.damping_n_s_per_m / p.mass_kg;
    l(kRadialRate, kPressure) = p.bellows_area_m2 / p.mass_kg;
    l(kAngle, kAngleRate) = 1.0;
    l(kAngleRate, kAngle) = -p.torsional_stiffness_n_m_per_rad * inverse_inertia;
    l(kAngleRate, kAngleRate) = -p.torsional_damping_n_m_s_per_rad * inverse_inertia;
    l(kAngleRate, kPressure) = p.lever_arm_m * p.bellows_area_m2 * inverse_inertia;
    if (realism.regulator_time_constant_s > 0.0) {
      l(kPressure, kPressure) = -1.0 / realism.regulator_time_constant_s;
      l(kPressure, kSetpoint) = 1.0 / realism.regulator_time_constant_s;
    }
    hcs_.push_back(hcs);
  }
  reset();
  prepare_step(realism.integration_step_s);
}

void SimulatedPlant::set_pressure_setpoints_pa(std::span<const double> setpoints_pa) noexcept {
  const double full_scale = realism_.dac_full_scale_pa;
  const double levels = std::ldexp(1.0, realism_.dac_bits) - 1.0;
  const std::size_t count = std::min(setpoints_pa.size(), hcs_.size());
  for (std::size_t i = 0; i < count; ++i) {
    const double requested = std::isfinite(setpoints_pa[i]) ? std::clamp(setpoints_pa[i], 0.0, full_scale) : 0.0;
    Hcs& hcs = hcs_[i];
    hcs.dac_pa = std::round(requested / full_scale * levels) * full_scale / levels;
    if (realism_.regulator_time_constant_s <= 0.0) hcs.pressure_pa = hcs.dac_pa;
  }
}

void SimulatedPlant::prepare_step(double h_s) noexcept {
  for (Hcs& hcs : hcs_) {
    hcs.exp_half = detail::matrix_exponential<ExtendedMatrix>(hcs.linear * (0.5 * h_s));
    hcs.exp_half_remainder.col(0) = hcs.exp_half.col(kRadialRate);
    hcs.exp_half_remainder.col(1) = hcs.exp_half.col(kAngleRate);
  }
  step_s_ = h_s;
}

SimulatedPlant::Remainder SimulatedPlant::remainder(const Hcs& hcs, const Extended& x) noexcept {
  const HcsParameters& p = hcs.dynamics.parameters();
  const double r_dot = x(kRadialRate);
  const double theta_dot = x(kAngleRate);
  const double inertia = hcs.dynamics.inertia(x(kRadial));
  const double inertia_derivative = hcs.dynamics.inertia_derivative(x(kRadial));
  const double torque = -p.torsional_stiffness_n_m_per_rad * x(kAngle) -
                        p.torsional_damping_n_m_s_per_rad * theta_dot +
                        p.lever_arm_m * p.bellows_area_m2 * x(kPressure);
  return Remainder{0.5 * inertia_derivative * theta_dot * theta_dot / p.mass_kg,
                   torque * (1.0 / inertia - hcs.inverse_reference_inertia) -
                       inertia_derivative * r_dot * theta_dot / inertia};
}

// Lawson RK4 (integrating factor e^{tL}); with P = e^{hL/2} and N the remainder:
//   a = P x,  k1 = N(x),  k2 = N(a + h/2 P k1),  k3 = N(a + h/2 k2),  k4 = N(P (a + h k3)),
//   x' = P (a + h/6 P k1 + h/3 (k2 + k3)) + h/6 k4.
SimulatedPlant::Extended SimulatedPlant::lawson_step(const Hcs& hcs, const Extended& x, double h_s) noexcept {
  const auto lift = [](const Remainder& n) {
    Extended v = Extended::Zero();
    v(kRadialRate) = n(0);
    v(kAngleRate) = n(1);
    return v;
  };
  const Extended a = hcs.exp_half * x;
  const Remainder k1 = remainder(hcs, x);
  const Extended p_k1 = hcs.exp_half_remainder * k1;
  const Remainder k2 = remainder(hcs, a + (0.5 * h_s) * p_k1);
  const Remainder k3 = remainder(hcs, a + lift((0.5 * h_s) * k2));
  const Remainder k4 = remainder(hcs, hcs.exp_half * (a + lift(h_s * k3)));
  const Extended inner = a + (h_s / 6.0) * p_k1 + lift((h_s / 3.0) * (k2 + k3));
  return hcs.exp_half * inner + lift((h_s / 6.0) * k4);
}

void SimulatedPlant::advance(double dt_s) noexcept {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;
  // The small tolerance keeps dt = n · step from becoming n + 1 substeps through rounding.
  const double substeps = std::max(1.0, std::ceil(dt_s / realism_.integration_step_s - 1e-9));
  const double h_s = dt_s / substeps;
  if (h_s != step_s_) prepare_step(h_s);
  const auto count = static_cast<long>(substeps);
  for (Hcs& hcs : hcs_) {
    Extended x;
    x << hcs.state, hcs.pressure_pa, hcs.dac_pa;
    for (long k = 0; k < count; ++k) x = lawson_step(hcs, x, h_s);
    hcs.state = x.head<kHcsStateSize>();
    hcs.pressure_pa = x(kPressure);
  }
  time_s_ += dt_s;
}

std::uint16_t SimulatedPlant::sensor_counts(std::size_t i) noexcept {
  Hcs& hcs = hcs_[i];
  const double noise = realism_.sensor_noise_counts * hcs.noise.normal();
  return SensorCurve::saturate(sensor_.counts(hcs.state(kRadial)) + noise);
}

double SimulatedPlant::energy_j(std::size_t i) const noexcept {
  const Hcs& hcs = hcs_[i];
  return hcs.dynamics.kinetic_energy(hcs.state) + hcs.dynamics.potential_energy(hcs.state);
}

double SimulatedPlant::energy_j() const noexcept {
  double total = 0.0;
  for (std::size_t i = 0; i < hcs_.size(); ++i) total += energy_j(i);
  return total;
}

void SimulatedPlant::reset() noexcept {
  for (std::size_t i = 0; i < hcs_.size(); ++i) {
    Hcs& hcs = hcs_[i];
    hcs.state.setZero();
    hcs.dac_pa = 0.0;
    hcs.pressure_pa = 0.0;
    hcs.noise = Random(stream_seed(realism_.seed, i));
  }
  time_s_ = 0.0;
}

}  // namespace rispa::model
