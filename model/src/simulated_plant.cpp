#include "rispa/model/simulated_plant.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "matrix_exponential.hpp"

namespace rispa::model {
namespace {

// The integrator's linear part L acts on [r, ṙ, θ, θ̇, p, p_set].
constexpr int kExtendedSize = 6;
using ExtendedMatrix = Eigen::Matrix<double, kExtendedSize, kExtendedSize>;
enum ExtendedIndex : Eigen::Index { kPressure = 4, kSetpoint = 5 };

std::uint64_t stream_seed(std::uint64_t seed, std::size_t index) noexcept {
  return seed ^ (0xD1B54A32D192ED03ULL * (static_cast<std::uint64_t>(index) + 1));
}

// The θ subsystem uses the inertia at mid-stroke, which halves the largest remainder.
double reference_inertia(const HcsDynamics& dynamics) noexcept {
  return dynamics.inertia(0.5 * dynamics.parameters().stroke_m);
}

ExtendedMatrix linear_part(const HcsDynamics& dynamics, double regulator_time_constant_s) noexcept {
  const HcsParameters& p = dynamics.parameters();
  const double inverse_inertia = 1.0 / reference_inertia(dynamics);
  ExtendedMatrix l = ExtendedMatrix::Zero();
  l(kRadial, kRadialRate) = 1.0;
  l(kRadialRate, kRadial) = -p.stiffness_n_per_m / p.mass_kg;
  l(kRadialRate, kRadialRate) = -p.damping_n_s_per_m / p.mass_kg;
  l(kRadialRate, kPressure) = p.bellows_area_m2 / p.mass_kg;
  l(kAngle, kAngleRate) = 1.0;
  l(kAngleRate, kAngle) = -p.torsional_stiffness_n_m_per_rad * inverse_inertia;
  l(kAngleRate, kAngleRate) = -p.torsional_damping_n_m_s_per_rad * inverse_inertia;
  l(kAngleRate, kPressure) = p.lever_arm_m * p.bellows_area_m2 * inverse_inertia;
  if (regulator_time_constant_s > 0.0) {
    l(kPressure, kPressure) = -1.0 / regulator_time_constant_s;
    l(kPressure, kSetpoint) = 1.0 / regulator_time_constant_s;
  }
  return l;
}

HcsState lift(const Eigen::Vector2d& n) noexcept { return {0.0, n(0), 0.0, n(1)}; }

}  // namespace

SimulatedPlant::SimulatedPlant(const RingParameters& plant, const PlantRealism& realism)
    : parameters_(plant), realism_(realism), sensor_(realism.sensor) {
  if (plant.hcs.empty()) throw std::invalid_argument("SimulatedPlant: the ring has no HCS");
  if (auto error = validate_per_hcs(realism)) {
    const std::string where = error->hcs_index ? "HCS " + std::to_string(*error->hcs_index + 1) + ": " : "";
    throw std::invalid_argument("SimulatedPlant: " + where + error->error.field + ": " +
                                error->error.message);
  }
  if (!realism.hcs.empty() && realism.hcs.size() != plant.hcs.size()) {
    throw std::invalid_argument("SimulatedPlant: realism.hcs needs one entry per HCS");
  }
  hcs_.reserve(plant.hcs.size());
  for (std::size_t i = 0; i < plant.hcs.size(); ++i) {
    const HcsParameters& p = plant.hcs[i];
    Hcs hcs{HcsDynamics{p}, SensorCurve{realism.sensor_of(i)}, realism.of(i).regulator_time_constant_s};
    hcs.inverse_mass = 1.0 / p.mass_kg;
    hcs.inverse_reference_inertia = 1.0 / reference_inertia(hcs.dynamics);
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
    const double requested =
        std::isfinite(setpoints_pa[i]) ? std::clamp(setpoints_pa[i], 0.0, full_scale) : 0.0;
    Hcs& hcs = hcs_[i];
    hcs.dac_pa = std::round(requested / full_scale * levels) * full_scale / levels;
    if (hcs.regulator_time_constant_s <= 0.0) hcs.pressure_pa = hcs.dac_pa;
  }
}

void SimulatedPlant::prepare_step(double h_s) noexcept {
  for (Hcs& hcs : hcs_) {
    const auto e = detail::matrix_exponential<ExtendedMatrix>(
        linear_part(hcs.dynamics, hcs.regulator_time_constant_s) * (0.5 * h_s));
    HalfStep& half = hcs.half;
    half.mechanics = e.topLeftCorner<kHcsStateSize, kHcsStateSize>();
    half.pressures = e.topRightCorner<kHcsStateSize, 2>();
    half.remainder.col(0) = half.mechanics.col(kRadialRate);
    half.remainder.col(1) = half.mechanics.col(kAngleRate);
    half.pressure_decay = e(kPressure, kPressure);
    half.pressure_gain = e(kPressure, kSetpoint);
  }
  step_s_ = h_s;
}

inline SimulatedPlant::Remainder SimulatedPlant::remainder(const Hcs& hcs, const HcsState& x,
                                                           double pressure_pa) noexcept {
  const HcsParameters& p = hcs.dynamics.parameters();
  const double r_dot = x(kRadialRate);
  const double theta_dot = x(kAngleRate);
  // I(r) and I'(r) as in HcsDynamics, spelt out here so that they inline into the integrator.
  const double lever = p.inner_radius_m - x(kRadial);
  const double inverse_inertia = 2.0 / (p.mass_kg * (lever * lever + p.outer_radius_m * p.outer_radius_m));
  const double inertia_derivative = -p.mass_kg * lever;
  const double torque = -p.torsional_stiffness_n_m_per_rad * x(kAngle) -
                        p.torsional_damping_n_m_s_per_rad * theta_dot +
                        p.lever_arm_m * p.bellows_area_m2 * pressure_pa;
  return Remainder{0.5 * inertia_derivative * theta_dot * theta_dot * hcs.inverse_mass,
                   torque * (inverse_inertia - hcs.inverse_reference_inertia) -
                       inertia_derivative * r_dot * theta_dot * inverse_inertia};
}

// Lawson RK4 (integrating factor e^{tL}); with P = e^{hL/2} and N the remainder:
//   a = P x,  k1 = N(x),  k2 = N(a + h/2 P k1),  k3 = N(a + h/2 k2),  k4 = N(P (a + h k3)),
//   x' = P (a + h/6 P k1 + h/3 (k2 + k3)) + h/6 k4.
// N never touches the pressures, so they follow the regulator exactly: p(a) = P p, p(x') = P² p.
void SimulatedPlant::lawson_step(const Hcs& hcs, HcsState& x, double& pressure_pa, double h_s) noexcept {
  const HalfStep& half = hcs.half;
  const double setpoint_pa = hcs.dac_pa;
  const double half_pressure = half.pressure_decay * pressure_pa + half.pressure_gain * setpoint_pa;
  const double full_pressure = half.pressure_decay * half_pressure + half.pressure_gain * setpoint_pa;
  const HcsState from_pressure_now = half.pressures * Eigen::Vector2d(pressure_pa, setpoint_pa);
  const HcsState from_pressure_half = half.pressures * Eigen::Vector2d(half_pressure, setpoint_pa);

  const HcsState a = half.mechanics * x + from_pressure_now;
  const Remainder k1 = remainder(hcs, x, pressure_pa);
  const HcsState p_k1 = half.remainder * k1;
  const Remainder k2 = remainder(hcs, a + (0.5 * h_s) * p_k1, half_pressure);
  const Remainder k3 = remainder(hcs, a + lift((0.5 * h_s) * k2), half_pressure);
  const HcsState end = half.mechanics * (a + lift(h_s * k3)) + from_pressure_half;
  const Remainder k4 = remainder(hcs, end, full_pressure);
  const HcsState inner = a + (h_s / 6.0) * p_k1 + lift((h_s / 3.0) * (k2 + k3));
  x = half.mechanics * inner + from_pressure_half + lift((h_s / 6.0) * k4);
  pressure_pa = full_pressure;
}

void SimulatedPlant::advance(double dt_s) noexcept {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;
  // The small tolerance keeps dt = n · step from becoming n + 1 substeps through rounding.
  const double substeps = std::max(1.0, std::ceil(dt_s / realism_.integration_step_s - 1e-9));
  const double h_s = dt_s / substeps;
  if (h_s != step_s_) prepare_step(h_s);
  const auto count = static_cast<long>(substeps);
  // Substeps outside, HCS inside: consecutive steps are independent, so the CPU overlaps their latency.
  for (long k = 0; k < count; ++k) {
    for (Hcs& hcs : hcs_) lawson_step(hcs, hcs.state, hcs.pressure_pa, h_s);
  }
  for (Hcs& hcs : hcs_) {
    if (!std::isnan(hcs.held_at_m)) {
      hcs.state(kRadial) = hcs.held_at_m;
      hcs.state(kRadialRate) = 0.0;
    }
  }
  time_s_ += dt_s;
}

std::uint16_t SimulatedPlant::sensor_counts(std::size_t i) noexcept {
  Hcs& hcs = hcs_[i];
  const double noise = realism_.sensor_noise_counts * hcs.noise.normal();
  return SensorCurve::saturate(hcs.sensor.counts(hcs.state(kRadial)) + noise);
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
    hcs.held_at_m = std::numeric_limits<double>::quiet_NaN();
  }
  time_s_ = 0.0;
}

}  // namespace rispa::model
