// Motility presets (model/README.md "References"; the paper's introduction for the pathologies).
//
// normal         0.05 Hz, 15 mm, travelling: the antral contraction wave of a healthy stomach, 3 per minute,
//                the paper's base frequency; 15 mm is its contraction depth (its regulation target), inside
//                the 20 mm stroke.
// dumping        0.5 Hz, 15 mm: dumping syndrome accelerates motility and empties the stomach too fast. 0.5
// Hz
//                (30 per minute) is the paper's "rapid" wave and the top of the 3–30 per minute range it
//                reports; the depth stays normal (the contractions are vigorous, not weak). Tracking it
//                needs at most ≈ 40 kPa on the model, inside the 50 kPa bound.
// gastroparesis  0.025 Hz, 6 mm: the partly paralysed stomach (vagus damage) contracts late, slowly
//                (1.5 per minute, bradygastric: each contraction comes 20 s after the normal one would)
//                and weakly (40 % depth).
// dyspepsia      the normal wave with irregular timing and depth: each cycle's frequency is drawn in
//                ±50 % of 0.05 Hz (periods 13–40 s) and its depth in 20–100 % of 15 mm, from the seed:
//                functional dyspepsia disturbs peristalsis with abnormal, irregular antral contractions.
//                It lasts kDyspepsiaDurationS (then the program ends), because an irregular reference is
//                planned over its whole duration.
//
// The periodic presets start at t = 0 with no delay or ramp: the controller's plan for a periodic reference
// covers one period and wraps, so the reference must be periodic from its first sample.

#include <array>

#include "rispa/model/reference.hpp"

namespace rispa::model {
namespace {

constexpr double kNormalFrequencyHz = 0.05;
constexpr double kNormalDepthM = 0.015;
constexpr double kDyspepsiaDurationS = 300.0;  // 15 irregular cycles

constexpr std::array<std::pair<Preset, std::string_view>, 4> kNames{{
    {Preset::normal, "normal"},
    {Preset::dumping, "dumping"},
    {Preset::gastroparesis, "gastroparesis"},
    {Preset::dyspepsia, "dyspepsia"},
}};

PeristalsisSettings normal_wave() {
  PeristalsisSettings s;
  s.frequency_hz = kNormalFrequencyHz;
  s.amplitude_m = kNormalDepthM;
  s.pattern = WavePattern::travelling;
  return s;
}

// The regular wave of a preset; for dyspepsia the nominal wave its irregular cycles vary below.
PeristalsisSettings preset_wave(Preset preset) {
  PeristalsisSettings wave = normal_wave();
  switch (preset) {
    case Preset::normal:
    case Preset::dyspepsia:
      break;
    case Preset::dumping:
      wave.frequency_hz = 0.5;
      break;
    case Preset::gastroparesis:
      wave.frequency_hz = 0.025;
      wave.amplitude_m = 0.4 * kNormalDepthM;
      break;
  }
  return wave;
}

}  // namespace

std::unique_ptr<Reference> make_preset(Preset preset, std::size_t hcs_count, std::uint64_t seed) {
  const PeristalsisSettings wave = preset_wave(preset);
  if (preset == Preset::dyspepsia) {
    IrregularPeristalsisSettings irregular;
    irregular.nominal = wave;
    irregular.frequency_spread = 0.5;
    irregular.amplitude_min_fraction = 0.2;
    irregular.generated_s = kDyspepsiaDurationS;
    irregular.seed = seed;
    return std::make_unique<IrregularPeristalsisReference>(hcs_count, irregular);
  }
  return std::make_unique<PeristalsisReference>(hcs_count, wave);
}

double preset_depth_m(Preset preset) noexcept {
  // Every cycle of a preset stays between its wave's offset and offset + amplitude (dyspepsia's irregular
  // depths are fractions of the nominal amplitude, at most 1).
  const PeristalsisSettings wave = preset_wave(preset);
  return wave.offset_m + wave.amplitude_m;
}

std::optional<Preset> preset_from_name(std::string_view name) {
  for (const auto& [preset, preset_name] : kNames) {
    if (preset_name == name) return preset;
  }
  return std::nullopt;
}

std::string_view preset_name(Preset preset) noexcept {
  for (const auto& [candidate, name] : kNames) {
    if (candidate == preset) return name;
  }
  return "unknown";
}

}  // namespace rispa::model
