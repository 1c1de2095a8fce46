#include <cmath>
#include <numbers>
#include <stdexcept>

#include "rispa/model/reference.hpp"
#include "rispa/model/ring_parameters.hpp"
#include "smoothstep.hpp"
#include "wave.hpp"

namespace rispa::model {
namespace detail {

std::vector<double> wave_phases(std::size_t hcs_count, const PeristalsisSettings& s) {
  std::vector<double> phases(hcs_count, 0.0);
  if (s.pattern == WavePattern::travelling) {
    for (std::size_t i = 0; i < hcs_count; ++i) {
      const std::size_t ring = i / kHcsPerRing;
      const std::size_t sector = i % kHcsPerRing;
      phases[i] = 2.0 * std::numbers::pi * static_cast<double>(sector) / static_cast<double>(kHcsPerRing) +
                  static_cast<double>(ring) * s.ring_phase_lag_rad;
    }
  }
  return phases;
}

void check_wave(const PeristalsisSettings& s) {
  if (!(s.frequency_hz > 0.0) || !std::isfinite(s.frequency_hz)) {
    throw std::invalid_argument("peristalsis: frequency_hz must be > 0");
  }
  if (!(s.amplitude_m >= 0.0) || !(s.offset_m >= 0.0) || !(s.ramp_s >= 0.0) || !std::isfinite(s.start_s) ||
      !std::isfinite(s.amplitude_m + s.offset_m + s.ramp_s + s.ring_phase_lag_rad)) {
    throw std::invalid_argument("peristalsis: amplitude_m, offset_m and ramp_s must be finite and >= 0");
  }
}

}  // namespace detail

PeristalsisReference::PeristalsisReference(std::size_t hcs_count, const PeristalsisSettings& settings)
    : settings_(settings),
      phases_rad_((detail::check_wave(settings), detail::wave_phases(hcs_count, settings))) {}

void PeristalsisReference::sample(double t_s, std::span<ReferenceSample> out) const noexcept {
  const PeristalsisSettings& s = settings_;
  const detail::Smoothstep envelope = detail::start_envelope(t_s, s.start_s, s.ramp_s);
  const double omega = 2.0 * std::numbers::pi * s.frequency_hz;
  const double half = 0.5 * s.amplitude_m;
  const std::size_t count = std::min(out.size(), phases_rad_.size());
  for (std::size_t i = 0; i < count; ++i) {
    const double psi = omega * (t_s - s.start_s) - phases_rad_[i];
    const detail::Signal wave{s.offset_m + half * (1.0 - std::cos(psi)), half * omega * std::sin(psi),
                              half * omega * omega * std::cos(psi)};
    const detail::Signal z = detail::modulate(envelope, wave);
    out[i] = {z.value, z.rate, z.acceleration};
  }
}

}  // namespace rispa::model
