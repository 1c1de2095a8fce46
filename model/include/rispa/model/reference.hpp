#pragma once
// References for every HCS: position z (radial contraction, m), ż and z̈ (model/README.md, "References").
//
// sample() is a pure function of t: the controller samples ahead over its horizon, in any order. It is
// noexcept and allocation-free; whatever a reference needs (random draws, file data) is prepared at
// construction. `out` receives min(out.size(), hcs_count()) samples.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "rispa/model/text_file.hpp"

namespace rispa::model {

struct ReferenceSample {
  double z_m = 0.0;
  double z_dot_m_s = 0.0;
  double z_ddot_m_s2 = 0.0;
};

class Reference {
 public:
  virtual ~Reference() = default;
  [[nodiscard]] virtual std::size_t hcs_count() const noexcept = 0;
  virtual void sample(double t_s, std::span<ReferenceSample> out) const noexcept = 0;
  // Time after which the reference holds still (+inf if it never does).
  [[nodiscard]] virtual double duration_s() const noexcept { return std::numeric_limits<double>::infinity(); }
  // Period of a periodic reference once its start-up ramp is over (0 if not periodic).
  [[nodiscard]] virtual double period_s() const noexcept { return 0.0; }
  // When that start-up is over: from here on z(t + period_s()) = z(t).
  [[nodiscard]] virtual double periodic_from_s() const noexcept { return 0.0; }
};

// ---- Peristalsis: z_i = e(t) · (r0 + (S/2)(1 − cos(2π f (t − t0) − φ_i))) ----
enum class WavePattern {
  travelling,  // φ_i = 2π (sector of i) / kHcsPerRing + ring of i · ring_phase_lag_rad
  symmetric,   // φ_i = 0: every HCS contracts together
};

struct PeristalsisSettings {
  double frequency_hz = 0.05;
  double amplitude_m = 0.015;  // S, peak-to-trough
  double offset_m = 0.0;       // r0, the least contraction of the wave
  WavePattern pattern = WavePattern::travelling;
  double ring_phase_lag_rad = 0.0;  // extra lag per ring (aboral travel along several rings)
  // Before start_s the reference rests at z = 0; the envelope e(t) rises from 0 to 1 over ramp_s with a
  // quintic smoothstep (continuous z, ż, z̈), so the wave can start from rest. ramp_s = 0: no ramp.
  double start_s = 0.0;
  double ramp_s = 0.0;
};

class PeristalsisReference final : public Reference {
 public:
  // Throws std::invalid_argument for a non-positive frequency, a negative amplitude, offset or ramp.
  PeristalsisReference(std::size_t hcs_count, const PeristalsisSettings& settings);

  [[nodiscard]] std::size_t hcs_count() const noexcept override { return phases_rad_.size(); }
  void sample(double t_s, std::span<ReferenceSample> out) const noexcept override;
  [[nodiscard]] double period_s() const noexcept override { return 1.0 / settings_.frequency_hz; }
  // The rest before start_s and the ramp are not repeated.
  [[nodiscard]] double periodic_from_s() const noexcept override {
    return settings_.start_s + settings_.ramp_s > 0.0 ? settings_.start_s + settings_.ramp_s : 0.0;
  }
  [[nodiscard]] const PeristalsisSettings& settings() const noexcept { return settings_; }

 private:
  PeristalsisSettings settings_;
  std::vector<double> phases_rad_;
};

// ---- Irregular peristalsis (functional dyspepsia): frequency and amplitude vary from cycle to cycle ----
struct IrregularPeristalsisSettings {
  PeristalsisSettings nominal{};        // frequency, amplitude, offset, pattern, start and ramp
  double frequency_spread = 0.4;        // each knot's frequency is nominal · (1 ± spread), uniform
  double amplitude_min_fraction = 0.3;  // each knot's amplitude is nominal · uniform(min_fraction, 1)
  double generated_s = 3600.0;          // random knots cover [start, start + generated]; then regular
  std::uint64_t seed = 1;
};

// The frequency f(t) and amplitude S(t) are blended between random knots, one per nominal period, with a
// quintic smoothstep; the phase is ψ(t) = 2π ∫ f. So z, ż and z̈ stay continuous while both the timing and
// the depth of the contractions wander.
class IrregularPeristalsisReference final : public Reference {
 public:
  IrregularPeristalsisReference(std::size_t hcs_count, const IrregularPeristalsisSettings& settings);

  [[nodiscard]] std::size_t hcs_count() const noexcept override { return phases_rad_.size(); }
  void sample(double t_s, std::span<ReferenceSample> out) const noexcept override;
  // The irregular part: after it the wave goes on regular, so a program ends here.
  [[nodiscard]] double duration_s() const noexcept override {
    return settings_.nominal.start_s + settings_.generated_s;
  }

 private:
  struct Knot {
    double frequency_hz;
    double amplitude_m;
    double phase_rad;  // ψ at the knot
  };
  IrregularPeristalsisSettings settings_;
  double knot_spacing_s_;
  std::vector<Knot> knots_;
  std::vector<double> phases_rad_;
};

// ---- Contractive regulation: from start positions to targets in a prescribed time, then hold ----
// How the controller gets there:
enum class RegulationShape {
  finite_time,  // the FH-SDRE regulates straight to the targets with horizon T: there by T, as fast as the
                // weights and the pressure limits allow (the paper's Fig. 10)
  paced,        // it tracks the minimum-jerk path: the contraction takes T and arrives at rest
};

class RegulationReference final : public Reference {
 public:
  // The transition is a minimum-jerk quintic from start_m (at rest) at start_time_s to targets_m (at rest)
  // at start_time_s + prescribed_time_s. Throws std::invalid_argument for different sizes or T ≤ 0.
  RegulationReference(std::vector<double> start_m, std::vector<double> targets_m, double prescribed_time_s,
                      double start_time_s = 0.0, RegulationShape shape = RegulationShape::finite_time);

  [[nodiscard]] std::size_t hcs_count() const noexcept override { return targets_m_.size(); }
  void sample(double t_s, std::span<ReferenceSample> out) const noexcept override;
  [[nodiscard]] double duration_s() const noexcept override { return start_time_s_ + prescribed_time_s_; }

  // What the FH-SDRE regulates to, with horizon T.
  [[nodiscard]] std::span<const double> targets_m() const noexcept { return targets_m_; }
  [[nodiscard]] double prescribed_time_s() const noexcept { return prescribed_time_s_; }
  [[nodiscard]] double start_time_s() const noexcept { return start_time_s_; }
  [[nodiscard]] RegulationShape shape() const noexcept { return shape_; }

 private:
  std::vector<double> start_m_;
  std::vector<double> targets_m_;
  double prescribed_time_s_;
  double start_time_s_;
  RegulationShape shape_;
};

// ---- Presets (numbers and their reasoning in presets.cpp) ----
enum class Preset { normal, dumping, gastroparesis, dyspepsia };

[[nodiscard]] std::unique_ptr<Reference> make_preset(Preset preset, std::size_t hcs_count,
                                                     std::uint64_t seed = 1);
// The deepest contraction the preset's reference reaches (m): what is checked against the stroke.
[[nodiscard]] double preset_depth_m(Preset preset) noexcept;
[[nodiscard]] std::optional<Preset> preset_from_name(std::string_view name);
[[nodiscard]] std::string_view preset_name(Preset preset) noexcept;

// ---- Trajectory file: CSV `t,z1,...,zN`, seconds and millimetres ----
class TrajectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;  // what() is "FILE:LINE: problem" or "FILE: problem", never the
                                            // file's text
};

// An optional header line (first non-blank, non-comment line whose first field is not a number) must have
// N + 1 columns too. Blank lines and lines starting with '#' are skipped. Times strictly increase; every
// z lies in [0, stroke] of its HCS (within_stroke(), stroke.hpp). Interpolation is monotone cubic Hermite
// (Fritsch–Carlson): C¹, never overshoots the samples (so it stays inside the stroke), with zero slope at
// both ends so that holding the first and last values outside the time range keeps ż continuous.
class TrajectoryReference final : public Reference {
 public:
  // One z column per HCS, `stroke_m` holding each HCS's stroke. The file is read within `limits`
  // (regular files only, bounded size and time: text_file.hpp).
  [[nodiscard]] static TrajectoryReference load(const std::string& path, std::span<const double> stroke_m,
                                                const FileLimits& limits = {});

  [[nodiscard]] std::size_t hcs_count() const noexcept override { return hcs_count_; }
  void sample(double t_s, std::span<ReferenceSample> out) const noexcept override;
  [[nodiscard]] double duration_s() const noexcept override { return times_s_.back(); }
  [[nodiscard]] std::span<const double> times_s() const noexcept { return times_s_; }

 private:
  TrajectoryReference(std::size_t hcs_count, std::vector<double> times_s, std::vector<double> values_m);
  [[nodiscard]] static TrajectoryReference read(const std::string& path, std::span<const double> stroke_m,
                                                const FileLimits& limits);

  std::size_t hcs_count_;
  std::vector<double> times_s_;
  std::vector<double> values_m_;  // row-major: values_m_[k * hcs_count + i]
  std::vector<double> slopes_m_s_;
};

}  // namespace rispa::model
