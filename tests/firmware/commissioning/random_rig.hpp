#pragma once
// config/sim.toml as a rig the controller does not know: every HCS's mass, stiffness, damping and
// regulator time constant drawn up to ±25 % off the model, its sensor's gain ±10 % and offset ±1 mm
// (fixed seed), the sensor mounted 6 mm from its target (so that a +10 % gain 1 mm nearer stays below full
// scale at rest), sensor noise as sim.toml's unless given. Its calibration tables are in calibration.toml
// (included): the nominal curve of that mount, which the sensors' errors make wrong.

#include <array>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "rispa/model/sensor_curve.hpp"
#include "rispa/model/stroke.hpp"
#include "support/scratch_dir.hpp"
#include "support/text_file.hpp"

namespace rispa::testing {

inline constexpr double kRandomRigRestDistanceM = 0.006;
// The seeds of the rigs that the commissioning tests (calibrate sensors, identify) run on.
inline constexpr std::array<unsigned, 2> kCommissioningRigSeeds{15U, 2026U};

// The nominal tables of the random rig's mount, one [[sensor]] per HCS.
inline std::string nominal_calibration(std::size_t hcs_count) {
  model::SensorCurveParameters mount;
  mount.rest_distance_m = kRandomRigRestDistanceM;
  const model::SensorCurve curve(mount);
  std::ostringstream mm, counts;
  for (double r_mm = -1.5; r_mm <= 25.0 + 1e-9; r_mm += 0.5) {
    mm << (mm.tellp() > 0 ? ", " : "") << r_mm;
    counts << (counts.tellp() > 0 ? ", " : "") << curve.counts(r_mm * 1e-3);
  }
  std::string text = "# nominal tables of the mount (not measured)\n";
  for (std::size_t i = 0; i < hcs_count; ++i) {
    text += "[[sensor]]\ncalibration_mm = [" + mm.str() + "]\ncalibration_counts = [" + counts.str() + "]\n";
  }
  return text;
}

// Writes rig.toml and calibration.toml into `scratch`; returns rig.toml's path.
inline std::string write_random_rig(const ScratchDir& scratch, unsigned seed, bool arm_at_start = false,
                                    double noise_counts = 5.0) {
  std::istringstream sim(read_file(std::string(RISPA_SOURCE_DIR) + "/config/sim.toml"));
  std::string text = "include = [\"calibration.toml\"]\n", line;
  while (std::getline(sim, line)) {
    if (line.rfind("calibration_mm", 0) == 0 || line.rfind("calibration_counts", 0) == 0) continue;
    if (line.rfind("arm_at_start", 0) == 0)
      line = std::string("arm_at_start = ") + (arm_at_start ? "true" : "false");
    if (line.rfind("sensor_noise_counts", 0) == 0)
      line = "sensor_noise_counts = " + std::to_string(noise_counts);
    text += line + "\n";
  }
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> quarter(0.75, 1.25), tenth(0.9, 1.1), millimetre(-1.0, 1.0);
  text += "\n[plant.sensor]\nrest_distance_m = " + std::to_string(kRandomRigRestDistanceM) + "\n";
  for (int i = 1; i <= 5; ++i) {
    std::ostringstream hcs;
    hcs.precision(17);
    hcs << "\n[[plant.hcs]]\nindex = " << i << "\nmass_kg_scale = " << quarter(random)
        << "\nstiffness_n_per_m_scale = " << quarter(random)
        << "\ndamping_n_s_per_m_scale = " << quarter(random)
        << "\nregulator_time_constant_s = " << 0.05 * quarter(random) << "\nsensor_gain = " << tenth(random)
        << "\nsensor_offset_mm = " << millimetre(random) << "\n";
    text += hcs.str();
  }
  write_file(scratch.file("rig.toml"), text);
  write_file(scratch.file("calibration.toml"), nominal_calibration(5));
  return scratch.file("rig.toml");
}

}  // namespace rispa::testing
