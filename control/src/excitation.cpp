#include "rispa/control/excitation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rispa::control {
namespace {

constexpr double kRestS = 3.0;        // vented rest before and after
constexpr double kStepHoldS = 5.0;    // each level is held 10 times the nominal c/k
constexpr double kChirpS = 80.0;      // 0.05 → 2 Hz, about 42 cycles
constexpr double kRateShare = 0.8;    // of the rate limit
constexpr double kChirpShare = 0.35;  // chirp amplitude: it swings 0 .. 0.7 of the level
// Step levels as fractions of the highest level, in order; the last one (0) ends the steps vented.
constexpr std::array<double, 5> kStepLevels{0.3, 1.0, 0.15, 0.6, 0.0};

constexpr double steps_end_s() { return kRestS + kStepHoldS * static_cast<double>(kStepLevels.size()); }

}  // namespace

Excitation::Excitation(double level_max_kpa, double rate_limit_kpa_per_s)
    : level_max_kpa_(level_max_kpa), ramp_kpa_per_s_(kRateShare * rate_limit_kpa_per_s) {
  if (!(level_max_kpa > 0.0) || !std::isfinite(level_max_kpa) || !(rate_limit_kpa_per_s > 0.0))
    throw std::invalid_argument("excitation: the level and the rate limit must be positive");
  // The chirp's steepest slope, amplitude · 2π f_end, stays within the ramp rate.
  chirp_amplitude_kpa_ =
      std::min(kChirpShare * level_max_kpa, ramp_kpa_per_s_ / (2.0 * std::numbers::pi * kChirpEndHz));
}

double Excitation::duration_s() noexcept { return steps_end_s() + kChirpS + kRestS; }

double Excitation::steps_kpa(double t_s) const noexcept {
  // Each level is approached from the previous one along a ramp at the ramp rate, then held.
  const auto index = static_cast<std::size_t>((t_s - kRestS) / kStepHoldS);
  const double from = index == 0 ? 0.0 : kStepLevels[index - 1] * level_max_kpa_;
  const double to = kStepLevels[index] * level_max_kpa_;
  const double since_s = t_s - kRestS - kStepHoldS * static_cast<double>(index);
  const double travelled = ramp_kpa_per_s_ * since_s;
  return to > from ? std::min(to, from + travelled) : std::max(to, from - travelled);
}

double Excitation::chirp_kpa(double t_s) const noexcept {
  // Logarithmic sweep f(t) = f0 K^(t/T), K = f1/f0; phase 2π f0 T (K^(t/T) - 1) / ln K. The command
  // A (1 - cos φ) starts and ends at rest-side values without a jump.
  constexpr double ratio = kChirpEndHz / kChirpStartHz;
  const double tau = t_s - steps_end_s();
  const double phase = 2.0 * std::numbers::pi * kChirpStartHz * kChirpS *
                       (std::pow(ratio, tau / kChirpS) - 1.0) / std::log(ratio);
  return chirp_amplitude_kpa_ * (1.0 - std::cos(phase));
}

double Excitation::command_kpa(double t_s) const noexcept {
  if (!(t_s >= kRestS)) return 0.0;  // also NaN
  if (t_s < steps_end_s()) return steps_kpa(t_s);
  const double chirp_end_s = steps_end_s() + kChirpS;
  if (t_s < chirp_end_s) return chirp_kpa(t_s);
  // The chirp may end anywhere on its swing: ramp down to vented.
  const double end_kpa = chirp_kpa(chirp_end_s);
  return std::max(0.0, end_kpa - ramp_kpa_per_s_ * (t_s - chirp_end_s));
}

double excitation_level_max_kpa(double p_max_kpa, double stiffness_n_per_m, double bellows_area_m2,
                                double stroke_m) noexcept {
  const double stroke_kpa = stiffness_n_per_m * stroke_m / bellows_area_m2 * 1e-3;
  return std::min(p_max_kpa, 0.7 * stroke_kpa);
}

}  // namespace rispa::control
