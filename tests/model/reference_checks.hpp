#pragma once
// Shared checks for references: ż and z̈ against central differences of z and ż.

#include <catch2/catch.hpp>
#include <vector>

#include "rispa/model/reference.hpp"

namespace rispa::testing {

inline constexpr double kStrokeM = 0.020;  // HcsParameters' default stroke_m

inline std::vector<model::ReferenceSample> sample_at(const model::Reference& reference, double t_s) {
  std::vector<model::ReferenceSample> out(reference.hcs_count());
  reference.sample(t_s, out);
  return out;
}

// Central differences with step h at each time; the tolerances are absolute (m/s and m/s²).
inline void check_derivatives(const model::Reference& reference, const std::vector<double>& times_s,
                              double h_s = 1e-4, double rate_tolerance = 1e-7,
                              double acceleration_tolerance = 1e-5) {
  for (const double t : times_s) {
    const auto before = sample_at(reference, t - h_s);
    const auto at = sample_at(reference, t);
    const auto after = sample_at(reference, t + h_s);
    for (std::size_t i = 0; i < at.size(); ++i) {
      INFO("t = " << t << " s, HCS " << i + 1);
      CHECK(at[i].z_dot_m_s == Approx((after[i].z_m - before[i].z_m) / (2 * h_s)).margin(rate_tolerance));
      CHECK(at[i].z_ddot_m_s2 ==
            Approx((after[i].z_dot_m_s - before[i].z_dot_m_s) / (2 * h_s)).margin(acceleration_tolerance));
    }
  }
}

inline std::vector<double> linspace(double from, double to, int count) {
  std::vector<double> values;
  for (int k = 0; k < count; ++k) values.push_back(from + (to - from) * k / (count - 1));
  return values;
}

}  // namespace rispa::testing
