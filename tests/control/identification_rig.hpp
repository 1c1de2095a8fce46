#pragma once
// Simulated rigs for the identification tests: per-HCS parameters drawn up to ±25 % off the nominal model
// (fixed seeds), and the open-loop excitation run on one HCS with the others vented, as `rispactl identify`
// does (measured position through the sensor curve's inverse of the noisy counts, as the daemon sees it).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "rispa/control/excitation.hpp"
#include "rispa/control/identification.hpp"
#include "rispa/model/random.hpp"
#include "rispa/model/ring_parameters.hpp"
#include "rispa/model/simulated_plant.hpp"

namespace rispa::testing {

inline constexpr double kNominalLagS = 0.05;
inline constexpr double kLoopPeriodS = 0.02;

// One HCS of a rig as the identification sees it: its mechanical parameters and its regulator lag.
struct RigHcs {
  model::HcsParameters hcs;
  double regulator_lag_s = kNominalLagS;
};

// Five HCS, each of k, c, m and the regulator lag scaled by a factor uniform in [1 - spread, 1 + spread].
inline std::vector<RigHcs> random_rig(std::uint64_t seed, double spread = 0.25) {
  model::Random random(seed);
  std::vector<RigHcs> rig(model::kHcsPerRing);
  for (RigHcs& h : rig) {
    h.hcs.stiffness_n_per_m *= random.uniform(1.0 - spread, 1.0 + spread);
    h.hcs.damping_n_s_per_m *= random.uniform(1.0 - spread, 1.0 + spread);
    h.hcs.mass_kg *= random.uniform(1.0 - spread, 1.0 + spread);
    h.regulator_lag_s *= random.uniform(1.0 - spread, 1.0 + spread);
  }
  return rig;
}

// A ring of five copies of one HCS (the HCS are decoupled, so one HCS's behaviour in a ring of copies is its
// behaviour in any ring; the plant's regulator lag is whole-ring, so each HCS runs on a plant of its own).
inline model::RingParameters ring_of(const model::HcsParameters& hcs) {
  model::RingParameters ring = model::RingParameters::defaults();
  for (model::HcsParameters& h : ring.hcs) h = hcs;
  return ring;
}

// `command_kpa(t)` on HCS `index` of the rig (the others vented) for duration_s, sampled at the loop period:
// the command held over each period, the position measured at its start.
template <typename Command>
control::IdentificationRecord record_response(const std::vector<RigHcs>& rig, std::size_t index,
                                              std::uint64_t noise_seed, double duration_s,
                                              const Command& command_kpa) {
  model::RingParameters ring = model::RingParameters::defaults();
  for (std::size_t i = 0; i < rig.size(); ++i) ring.hcs[i] = rig[i].hcs;
  model::PlantRealism realism;  // config/sim.toml's: 5 counts of noise, 16-bit DAC at 100 kPa
  realism.regulator_time_constant_s = rig[index].regulator_lag_s;
  realism.seed = noise_seed;
  model::SimulatedPlant plant(ring, realism);
  control::IdentificationRecord record;
  record.sample_period_s = kLoopPeriodS;
  std::vector<double> setpoints_pa(rig.size(), 0.0);
  for (std::size_t k = 0; static_cast<double>(k) * kLoopPeriodS < duration_s; ++k) {
    const double counts = plant.sensor_counts(index);
    record.position_mm.push_back(plant.sensor_curve().radial_m(counts) * 1e3);
    const double u_kpa = command_kpa(static_cast<double>(k) * kLoopPeriodS);
    record.command_kpa.push_back(u_kpa);
    setpoints_pa[index] = u_kpa * 1e3;
    plant.set_pressure_setpoints_pa(setpoints_pa);
    plant.advance(kLoopPeriodS);
  }
  return record;
}

// The identification excitation (config/sim.toml's limits: 50 kPa, 1000 kPa/s) on HCS `index`; the whole
// of it unless duration_s is given.
inline control::IdentificationRecord excite(const std::vector<RigHcs>& rig, std::size_t index,
                                            std::uint64_t noise_seed, double duration_s = -1.0) {
  const model::HcsParameters nominal;
  const control::Excitation excitation(
      control::excitation_level_max_kpa(50.0, nominal.stiffness_n_per_m, nominal.bellows_area_m2,
                                        nominal.stroke_m),
      1000.0);
  return record_response(rig, index, noise_seed, duration_s < 0.0 ? excitation.duration_s() : duration_s,
                         [&](double t_s) { return excitation.command_kpa(t_s); });
}

}  // namespace rispa::testing
