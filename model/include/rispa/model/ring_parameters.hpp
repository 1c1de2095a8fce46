#pragma once
// Parameters of N rings × kHcsPerRing HCS, and the imperfections the simulated plant adds on top of the
// model. HCS index i = ring · kHcsPerRing + sector (ring-major); sector 0..kHcsPerRing-1 round the ring.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "rispa/model/hcs_parameters.hpp"
#include "rispa/model/sensor_curve.hpp"

namespace rispa::model {

inline constexpr std::size_t kHcsPerRing = 5;

struct RingParameters {
  std::size_t ring_count = 1;
  std::vector<HcsParameters> hcs;  // kHcsPerRing * ring_count entries

  [[nodiscard]] std::size_t hcs_count() const noexcept { return hcs.size(); }
  // the table of model/README.md for every HCS.
  [[nodiscard]] static RingParameters defaults(std::size_t ring_count = 1);

  bool operator==(const RingParameters&) const = default;
};

// validate() of every HCS plus hcs.size() == kHcsPerRing * ring_count >= 1. The index says which HCS failed
// (nullopt for a size error).
struct RingParameterError {
  std::optional<std::size_t> hcs_index;
  ParameterError error;
};
std::optional<RingParameterError> validate(const RingParameters& parameters);

// How one simulated HCS's regulator and sensor differ from the ring's (PlantRealism, [[plant.hcs]]).
struct HcsRealism {
  double regulator_time_constant_s = 0.05;
  // The sensor's gain error: a factor on the curve's scale_counts_m2 (what a calibration must undo).
  double sensor_gain = 1.0;
  // The sensor's offset error: added to the curve's rest_distance_m (mounted that much farther from its
  // target; negative: nearer).
  double sensor_offset_m = 0.0;

  bool operator==(const HcsRealism&) const = default;
};

// What a real rig adds that the controller's model does not know (model/README.md, "The simulated rig").
struct PlantRealism {
  // First-order lag of the proportional pressure regulator between its set-point and the bellows pressure
  // (0: the bellows pressure follows the DAC output instantly).
  double regulator_time_constant_s = 0.05;
  // The DAC codes 0..2^dac_bits-1 span 0..dac_full_scale_pa; set-points are clamped to that range, then
  // rounded to the nearest code.
  double dac_full_scale_pa = 100e3;
  int dac_bits = 16;
  SensorCurveParameters sensor{};
  // Standard deviation of the Gaussian noise added to the ideal counts before rounding and saturation.
  double sensor_noise_counts = 5.0;
  // Seeds every random stream of the plant (one per sensor).
  std::uint64_t seed = 1;
  // Longest substep of the plant integrator (see SimulatedPlant), at most 10 ms. The stiff linear part is
  // exact at any step; this step sets the accuracy of the nonlinear coupling only. At 2 ms: with both
  // dampings zero T + V drifts by 4e-7 over 10 s; after a hard lateral kick (θ̇ = 8 rad/s) the state stays
  // within 2e-5 of its range from a 2 µs RK4 (1 ms: 4e-6, 0.5 ms: 5e-7); 100 s of five HCS at 50 Hz cost
  // 25–40 ms on the 2-core build machine (bench_plant; 1 ms: about twice that).
  double integration_step_s = 2e-3;
  // Per HCS (index 0-based) the regulator and sensor errors; empty: every HCS as the ring's members above
  // (regulator_time_constant_s, no gain or offset error).
  std::vector<HcsRealism> hcs;

  // HCS i's regulator time constant and true sensor curve.
  [[nodiscard]] HcsRealism of(std::size_t i) const noexcept {
    return i < hcs.size() ? hcs[i] : HcsRealism{regulator_time_constant_s, 1.0, 0.0};
  }
  [[nodiscard]] SensorCurveParameters sensor_of(std::size_t i) const noexcept {
    const HcsRealism h = of(i);
    SensorCurveParameters curve = sensor;
    curve.scale_counts_m2 *= h.sensor_gain;
    curve.rest_distance_m += h.sensor_offset_m;
    return curve;
  }

  bool operator==(const PlantRealism&) const = default;
};

// Names the offending member (also its configuration key) of PlantRealism or of its sensor curve
// ("sensor.offset_m"); for a per-HCS member, `hcs_index` says which HCS.
struct RealismError {
  std::optional<std::size_t> hcs_index;
  ParameterError error;
};
std::optional<RealismError> validate_per_hcs(const PlantRealism& realism);
std::optional<ParameterError> validate(const PlantRealism& realism);

}  // namespace rispa::model
