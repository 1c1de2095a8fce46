#pragma once
// Physical parameters of one hollow circular sector (HCS) of the RiSPA, in SI units.
// Defaults are the reconstructed values of model/README.md (the paper's lost Table 1).

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace rispa::model {

struct HcsParameters {
  double mass_kg = 0.025;                          // moving mass of the HCS with its bellows
  double stiffness_n_per_m = 300.0;                // k: 20 mm stroke at 50 kPa
  double damping_n_s_per_m = 150.0;                // c: dominant time constant c/k = 0.5 s
  double bellows_area_m2 = 1.2e-4;                 // A_b: effective area of the bellows
  double inner_radius_m = 0.026;                   // a0: inner radius of the ring
  double outer_radius_m = 0.041;                   // b: outer radius of the ring
  double torsional_stiffness_n_m_per_rad = 0.05;   // k_t
  double torsional_damping_n_m_s_per_rad = 0.025;  // c_t
  double lever_arm_m = 0.5e-3;                     // e: lever arm of the bellows force about the ring axis
  double stroke_m = 0.020;                         // radial stroke of the HCS inner surface
  // First-order lag of the HCS's pressure regulator in the controller's design model (0: no lag state).
  // The simulated plant's own lag is PlantRealism's regulator_time_constant_s: load_plant copies it here.
  double regulator_lag_s = 0.05;

  bool operator==(const HcsParameters&) const = default;
};

// Every member with its configuration key (the member's name): the loader reads them, the telemetry
// header lists them.
struct HcsParameterMember {
  std::string_view key;
  double HcsParameters::*field;
};
inline constexpr std::array<HcsParameterMember, 11> kHcsParameterMembers{{
    {"mass_kg", &HcsParameters::mass_kg},
    {"stiffness_n_per_m", &HcsParameters::stiffness_n_per_m},
    {"damping_n_s_per_m", &HcsParameters::damping_n_s_per_m},
    {"bellows_area_m2", &HcsParameters::bellows_area_m2},
    {"inner_radius_m", &HcsParameters::inner_radius_m},
    {"outer_radius_m", &HcsParameters::outer_radius_m},
    {"torsional_stiffness_n_m_per_rad", &HcsParameters::torsional_stiffness_n_m_per_rad},
    {"torsional_damping_n_m_s_per_rad", &HcsParameters::torsional_damping_n_m_s_per_rad},
    {"lever_arm_m", &HcsParameters::lever_arm_m},
    {"stroke_m", &HcsParameters::stroke_m},
    {"regulator_lag_s", &HcsParameters::regulator_lag_s},
}};
// The member [plant] does not take by this name: the simulated regulator's lag is PlantRealism's.
inline constexpr std::string_view kRegulatorLagKey = "regulator_lag_s";

// A violated constraint: `field` is the member name above (which is also the configuration key).
struct ParameterError {
  std::string field;
  std::string message;
};

// Positive mass, stiffnesses, dampings and area; a0 < b; the stroke inside the geometry (r < a0); the
// regulator lag in [0, 1] s.
std::optional<ParameterError> validate(const HcsParameters& parameters);

}  // namespace rispa::model
