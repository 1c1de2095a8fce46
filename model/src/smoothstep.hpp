#pragma once
// The quintic (minimum-jerk) smoothstep s(u) = 10u³ − 15u⁴ + 6u⁵ on [0, 1]: s, s' and s'' vanish or reach
// 1 at the ends, so blending with it keeps position, velocity and acceleration continuous.

#include <algorithm>

namespace rispa::model::detail {

struct Smoothstep {
  double value;
  double first;   // ds/du
  double second;  // d²s/du²
};

inline Smoothstep smoothstep(double u) noexcept {
  if (u <= 0.0) return {0.0, 0.0, 0.0};
  if (u >= 1.0) return {1.0, 0.0, 0.0};
  const double u2 = u * u;
  return {u2 * u * (10.0 - 15.0 * u + 6.0 * u2), 30.0 * u2 * (1.0 - 2.0 * u + u2),
          60.0 * u * (1.0 - 3.0 * u + 2.0 * u2)};
}

// ∫₀ᵘ s(v) dv for u in [0, 1].
inline double smoothstep_integral(double u) noexcept {
  u = std::clamp(u, 0.0, 1.0);
  const double u4 = u * u * u * u;
  return u4 * (2.5 - 3.0 * u + u * u);
}

// The envelope that starts a wave from rest: 0 before start_s, rising to 1 over ramp_s (or at once).
inline Smoothstep start_envelope(double t_s, double start_s, double ramp_s) noexcept {
  const double since = t_s - start_s;
  if (since < 0.0) return {0.0, 0.0, 0.0};
  if (ramp_s <= 0.0) return {1.0, 0.0, 0.0};
  const Smoothstep s = smoothstep(since / ramp_s);
  return {s.value, s.first / ramp_s, s.second / (ramp_s * ramp_s)};
}

// z = e · w with the envelope e and the wave w, by the product rule.
struct Signal {
  double value;
  double rate;
  double acceleration;
};
inline Signal modulate(const Smoothstep& e, const Signal& w) noexcept {
  return {e.value * w.value, e.first * w.value + e.value * w.rate,
          e.second * w.value + 2.0 * e.first * w.rate + e.value * w.acceleration};
}

}  // namespace rispa::model::detail
