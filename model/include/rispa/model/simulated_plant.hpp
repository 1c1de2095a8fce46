#pragma once
// The simulated RiSPA rig: every HCS's nonlinear dynamics (hcs_dynamics.hpp) behind a DAC, a first-order
// pressure regulator and a VCNL4040-like sensor (ring_parameters.hpp, PlantRealism).
//
// Signal path per HCS: set-point → clamp to [0, dac_full_scale] → DAC rounding → regulator lag → bellows
// pressure p → dynamics → r → sensor curve + noise → 16-bit counts.
//
// Integration: per HCS the state [r, ṙ, θ, θ̇, p, p_set] is split into a constant linear part L (the r and
// regulator subsystems exactly, the θ subsystem at the inertia of mid-stroke) and the nonlinear remainder
// N(x) (centrifugal term, I(r) variation, Coriolis term). An integrating-factor (Lawson) RK4 step
// propagates L exactly with e^{hL} and e^{hL/2}, so the stiff modes (−6000 and −850 s⁻¹) impose no step
// limit, and the method is 4th order in the remainder. e^{hL/2} is computed at construction and again only
// when advance() needs a different substep (advance(dt) takes ceil(dt / integration_step_s) equal substeps).
//
// After construction nothing allocates: set_pressure_setpoints_pa(), advance() and sensor_counts() are
// meant for a real-time loop. Deterministic: the same parameters, seed and call sequence give the same
// results; each sensor has its own noise stream, so reading one sensor does not change another's noise.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "rispa/model/hcs_dynamics.hpp"
#include "rispa/model/random.hpp"
#include "rispa/model/ring_parameters.hpp"
#include "rispa/model/sensor_curve.hpp"

namespace rispa::model {

class SimulatedPlant {
 public:
  // Throws std::invalid_argument if the ring is empty, validate_per_hcs(realism) fails or realism.hcs is
  // neither empty nor one entry per HCS. The HCS parameters are
  // not validated (the configuration loader does that): zero dampings, for instance, are accepted.
  SimulatedPlant(const RingParameters& plant, const PlantRealism& realism);

  [[nodiscard]] std::size_t hcs_count() const noexcept { return hcs_.size(); }
  [[nodiscard]] const RingParameters& parameters() const noexcept { return parameters_; }
  [[nodiscard]] const PlantRealism& realism() const noexcept { return realism_; }
  // The ring's nominal sensor curve, and HCS i's true one (with its gain and offset errors).
  [[nodiscard]] const SensorCurve& sensor_curve() const noexcept { return sensor_; }
  [[nodiscard]] const SensorCurve& sensor_curve(std::size_t i) const noexcept { return hcs_[i].sensor; }

  // Regulator set-points in Pa, one per HCS (extra entries are ignored, missing ones keep their value).
  // Non-finite values are treated as 0 (vent).
  void set_pressure_setpoints_pa(std::span<const double> setpoints_pa) noexcept;
  // Integrates dt_s ≥ 0 seconds with the set-points held.
  void advance(double dt_s) noexcept;
  [[nodiscard]] double time_s() const noexcept { return time_s_; }

  // True state [r, ṙ, θ, θ̇] (SI) and its injection (for tests and initial conditions).
  [[nodiscard]] const HcsState& state(std::size_t i) const noexcept { return hcs_[i].state; }
  void set_state(std::size_t i, const HcsState& x) noexcept { hcs_[i].state = x; }
  // The DAC's output (quantised set-point) and the regulator's output (the bellows pressure).
  [[nodiscard]] double dac_pressure_pa(std::size_t i) const noexcept { return hcs_[i].dac_pa; }
  [[nodiscard]] double regulator_pressure_pa(std::size_t i) const noexcept { return hcs_[i].pressure_pa; }

  // One sensor reading of HCS i: ideal counts at the true r, plus noise, rounded, saturated. Each call
  // draws new noise.
  [[nodiscard]] std::uint16_t sensor_counts(std::size_t i) noexcept;

  // Mechanical energy T + V (J) of HCS i and of the whole ring.
  [[nodiscard]] double energy_j(std::size_t i) const noexcept;
  [[nodiscard]] double energy_j() const noexcept;

  // Simulation only (commissioning: the gauge block of a sensor calibration): pins HCS i's radial position
  // at r_m (at rest) after every advance() until released with NaN; the pressures keep evolving.
  void hold(std::size_t i, double r_m) noexcept {
    hcs_[i].held_at_m = r_m;
    if (!std::isnan(r_m)) {
      hcs_[i].state(kRadial) = r_m;
      hcs_[i].state(kRadialRate) = 0.0;
    }
  }

  // Back to rest: zero state, vented, t = 0, noise streams re-seeded, holds released.
  void reset() noexcept;

 private:
  using Remainder = Eigen::Vector2d;  // the nonlinear remainder's non-zero entries, in r̈ and θ̈
  using Columns = Eigen::Matrix<double, kHcsStateSize, 2>;

  // e^{hL/2} by blocks: L never couples the mechanics into the pressures, so the mechanical rows are
  // [mechanics | (p, p_set)] and the regulator row is p ← decay · p + gain · p_set.
  struct HalfStep {
    HcsMatrix mechanics = HcsMatrix::Zero();
    Columns pressures = Columns::Zero();
    Columns remainder = Columns::Zero();  // the mechanics columns of ṙ and θ̇, where N enters
    double pressure_decay = 1.0;
    double pressure_gain = 0.0;
  };
  struct Hcs {
    HcsDynamics dynamics;
    SensorCurve sensor;
    double regulator_time_constant_s = 0.0;
    double held_at_m = std::numeric_limits<double>::quiet_NaN();  // NaN: free
    HcsState state = HcsState::Zero();
    double dac_pa = 0.0;
    double pressure_pa = 0.0;
    double inverse_mass = 0.0;
    double inverse_reference_inertia = 0.0;  // 1 / I used in L
    HalfStep half{};
    Random noise{0};
  };

  void prepare_step(double h_s) noexcept;
  [[nodiscard]] static Remainder remainder(const Hcs& hcs, const HcsState& x, double pressure_pa) noexcept;
  static void lawson_step(const Hcs& hcs, HcsState& x, double& pressure_pa, double h_s) noexcept;

  RingParameters parameters_;
  PlantRealism realism_;
  SensorCurve sensor_;
  std::vector<Hcs> hcs_;
  double step_s_ = 0.0;  // substep the exponentials were computed for
  double time_s_ = 0.0;
};

}  // namespace rispa::model
