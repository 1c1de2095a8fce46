#pragma once
// The open-loop pressure excitation of one HCS for model identification (README.md, "Identifying the
// model"): rest, pressure steps at several levels, a logarithmic chirp from 0.05 to 2 Hz, rest. Every command
// lies in [0, level_max_kpa] and changes by at most 80 % of the rate limit per second, so the daemon's output
// shaper never has to clip it (what the fit sees is what the valve got). Pure and allocation-free: the
// control thread evaluates command_kpa() once per period.

namespace rispa::control {

class Excitation {
 public:
  // level_max_kpa: the highest pressure the excitation commands (> 0); rate_limit_kpa_per_s: the daemon's
  // rate limit (> 0). Throws std::invalid_argument otherwise.
  Excitation(double level_max_kpa, double rate_limit_kpa_per_s);

  [[nodiscard]] static double duration_s() noexcept;
  // The pressure set-point at time t_s from the start (0 before the start and from duration_s() on).
  [[nodiscard]] double command_kpa(double t_s) const noexcept;

  static constexpr double kChirpStartHz = 0.05;
  static constexpr double kChirpEndHz = 2.0;

 private:
  [[nodiscard]] double steps_kpa(double t_s) const noexcept;
  [[nodiscard]] double chirp_kpa(double t_s) const noexcept;

  double level_max_kpa_;
  double ramp_kpa_per_s_;
  double chirp_amplitude_kpa_;
};

// The highest level an excitation may use on an HCS: p_max, and no more than 70 % of the pressure that
// would take the model's HCS to the end of its stroke (so a rig up to 25 % softer than its model stays
// inside the stroke), in kPa.
[[nodiscard]] double excitation_level_max_kpa(double p_max_kpa, double stiffness_n_per_m,
                                              double bellows_area_m2, double stroke_m) noexcept;

}  // namespace rispa::control
