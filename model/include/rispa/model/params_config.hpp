#pragma once
// Reading [model] and [plant] with the strict section reader. SI units, unit-suffixed keys; every error
// names the file, the line and the key.
//
//   [model]
//   ring_count = 1                 # HCS count = 5 · ring_count
//   mass_kg = 0.025                # any HcsParameters member name: applies to every HCS
//   regulator_lag_s = 0.05         # the pressure regulator's first-order lag (also a member)
//   [[model.hcs]]                  # optional per-HCS overrides
//   index = 3                      # 1-based HCS index, ring-major (ring 2 sector 1 is index 6)
//   stiffness_n_per_m = 320.0
//
//   [plant]                        # the simulated rig; defaults to the model
//   stiffness_n_per_m_scale = 1.1  # <member>_scale: a factor on the model's value ("10 % stiffer")
//   damping_n_s_per_m = 160.0      # <member>: an absolute value (not both for the same member)
//   [[plant.hcs]]                  # per-HCS overrides, same two forms
//   index = 2
//   mass_kg_scale = 0.9
//   regulator_time_constant_s = 0.06   # this HCS's regulator (default: [plant]'s)
//   sensor_gain = 1.05             # its sensor's gain error: a factor on [plant.sensor] scale_counts_m2
//   sensor_offset_mm = -0.4        # its sensor's offset error: added to rest_distance_m
//   regulator_time_constant_s = 0.05   # PlantRealism members
//   dac_full_scale_pa = 100000.0
//   dac_bits = 16
//   sensor_noise_counts = 5.0
//   seed = 1
//   integration_step_s = 0.001
//   [plant.sensor]                 # SensorCurveParameters members
//   rest_distance_m = 0.004
//
// The plant keeps the model's ring count. Its regulator lag is regulator_time_constant_s, not the model's
// regulator_lag_s (load_plant copies it into the plant's HcsParameters).

#include "rispa/model/ring_parameters.hpp"

// Declared only: the loaders take a reader by reference, so the many units that include this header for
// PlantConfiguration do not parse toml++ (section_reader.hpp), which only the loaders' callers need.
namespace rispa::config {
class SectionReader;
}  // namespace rispa::config

namespace rispa::model {

// Reads and validates [model], then rejects unknown keys in it.
RingParameters load_ring_parameters(config::SectionReader& model_section);

struct PlantConfiguration {
  RingParameters parameters;
  PlantRealism realism;
};

// Reads and validates the whole [plant] section (both parts below), then rejects unknown keys in it.
PlantConfiguration load_plant(config::SectionReader& plant_section, const RingParameters& model);

// The two parts of [plant]; each leaves the other's keys alone, so a caller using them separately must
// call plant_section.reject_unknown_keys() after both.
RingParameters load_plant_parameters(config::SectionReader& plant_section, const RingParameters& model);
// `hcs_count` sizes the per-HCS part ([[plant.hcs]] regulator_time_constant_s, sensor_gain,
// sensor_offset_mm).
PlantRealism load_plant_realism(config::SectionReader& plant_section, std::size_t hcs_count);

}  // namespace rispa::model
