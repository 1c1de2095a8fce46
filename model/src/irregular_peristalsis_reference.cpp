#include <cmath>
#include <numbers>
#include <stdexcept>

#include "rispa/model/random.hpp"
#include "rispa/model/reference.hpp"
#include "smoothstep.hpp"
#include "wave.hpp"

namespace rispa::model {
namespace {

const IrregularPeristalsisSettings& checked(const IrregularPeristalsisSettings& s) {
  detail::check_wave(s.nominal);
  if (!(s.frequency_spread >= 0.0 && s.frequency_spread < 1.0)) {
    throw std::invalid_argument("irregular peristalsis: frequency_spread must be in [0, 1)");
  }
  if (!(s.amplitude_min_fraction >= 0.0 && s.amplitude_min_fraction <= 1.0)) {
    throw std::invalid_argument("irregular peristalsis: amplitude_min_fraction must be in [0, 1]");
  }
  if (!(s.generated_s > 0.0) || !std::isfinite(s.generated_s)) {
    throw std::invalid_argument("irregular peristalsis: generated_s must be finite and > 0");
  }
  return s;
}

}  // namespace

IrregularPeristalsisReference::IrregularPeristalsisReference(std::size_t hcs_count,
                                                             const IrregularPeristalsisSettings& settings)
    : settings_(checked(settings)),
      knot_spacing_s_(1.0 / settings.nominal.frequency_hz),
      phases_rad_(detail::wave_phases(hcs_count, settings.nominal)) {
  const auto count = static_cast<std::size_t>(std::ceil(settings.generated_s / knot_spacing_s_)) + 1;
  Random random(settings.seed);
  knots_.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const double frequency =
        settings.nominal.frequency_hz * (1.0 + settings.frequency_spread * random.uniform(-1.0, 1.0));
    const double amplitude =
        settings.nominal.amplitude_m * random.uniform(settings.amplitude_min_fraction, 1.0);
    knots_.push_back({frequency, amplitude, 0.0});
  }
  for (std::size_t k = 1; k < count; ++k) {
    // ∫ of the smoothstep blend over a whole interval is the mean of its end values.
    knots_[k].phase_rad = knots_[k - 1].phase_rad + std::numbers::pi * knot_spacing_s_ *
                                                        (knots_[k - 1].frequency_hz + knots_[k].frequency_hz);
  }
}

void IrregularPeristalsisReference::sample(double t_s, std::span<ReferenceSample> out) const noexcept {
  const PeristalsisSettings& nominal = settings_.nominal;
  const detail::Smoothstep envelope = detail::start_envelope(t_s, nominal.start_s, nominal.ramp_s);
  const double since = std::max(0.0, t_s - nominal.start_s);
  const double position = since / knot_spacing_s_;
  const std::size_t last = knots_.size() - 1;
  double frequency = knots_[last].frequency_hz;
  double frequency_rate = 0.0;
  double amplitude = knots_[last].amplitude_m;
  double amplitude_rate = 0.0;
  double amplitude_acceleration = 0.0;
  double psi = knots_[last].phase_rad +
               2.0 * std::numbers::pi * frequency * (since - static_cast<double>(last) * knot_spacing_s_);
  if (position < static_cast<double>(last)) {
    const auto k = static_cast<std::size_t>(position);
    const Knot& from = knots_[k];
    const Knot& to = knots_[k + 1];
    const double u = position - static_cast<double>(k);
    const detail::Smoothstep s = detail::smoothstep(u);
    const double d_frequency = to.frequency_hz - from.frequency_hz;
    const double d_amplitude = to.amplitude_m - from.amplitude_m;
    frequency = from.frequency_hz + d_frequency * s.value;
    frequency_rate = d_frequency * s.first / knot_spacing_s_;
    amplitude = from.amplitude_m + d_amplitude * s.value;
    amplitude_rate = d_amplitude * s.first / knot_spacing_s_;
    amplitude_acceleration = d_amplitude * s.second / (knot_spacing_s_ * knot_spacing_s_);
    psi = from.phase_rad + 2.0 * std::numbers::pi * knot_spacing_s_ *
                               (from.frequency_hz * u + d_frequency * detail::smoothstep_integral(u));
  }
  const double psi_rate = 2.0 * std::numbers::pi * frequency;
  const double psi_acceleration = 2.0 * std::numbers::pi * frequency_rate;
  const std::size_t count = std::min(out.size(), phases_rad_.size());
  for (std::size_t i = 0; i < count; ++i) {
    const double c = std::cos(psi - phases_rad_[i]);
    const double s = std::sin(psi - phases_rad_[i]);
    const detail::Signal wave{nominal.offset_m + 0.5 * amplitude * (1.0 - c),
                              0.5 * amplitude_rate * (1.0 - c) + 0.5 * amplitude * s * psi_rate,
                              0.5 * amplitude_acceleration * (1.0 - c) + amplitude_rate * s * psi_rate +
                                  0.5 * amplitude * (c * psi_rate * psi_rate + s * psi_acceleration)};
    const detail::Signal z = detail::modulate(envelope, wave);
    out[i] = {z.value, z.rate, z.acceleration};
  }
}

}  // namespace rispa::model
