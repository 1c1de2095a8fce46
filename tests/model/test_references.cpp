#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "reference_checks.hpp"
#include "rispa/model/reference.hpp"
#include "rispa/model/ring_parameters.hpp"

using namespace rispa::model;
using rispa::testing::check_derivatives;
using rispa::testing::linspace;
using rispa::testing::sample_at;

TEST_CASE("Peristalsis follows model.md Eq. 17 with the travelling phase pattern") {
  PeristalsisSettings s;
  s.frequency_hz = 0.5;
  s.amplitude_m = 0.012;
  s.offset_m = 0.002;
  const PeristalsisReference reference(10, s);
  CHECK(reference.hcs_count() == 10);
  CHECK(reference.period_s() == Approx(2.0));
  CHECK(std::isinf(reference.duration_s()));
  for (const double t : linspace(0.0, 7.0, 57)) {
    const auto z = sample_at(reference, t);
    for (std::size_t i = 0; i < z.size(); ++i) {
      const double phase =
          2 * std::numbers::pi * static_cast<double>(i % kHcsPerRing) / static_cast<double>(kHcsPerRing);
      CHECK(z[i].z_m ==
            Approx(0.002 + 0.006 * (1 - std::cos(2 * std::numbers::pi * 0.5 * t - phase))).margin(1e-15));
    }
  }
  check_derivatives(reference, linspace(0.1, 6.9, 40));
}

TEST_CASE("Symmetric peristalsis contracts every HCS together") {
  PeristalsisSettings s;
  s.pattern = WavePattern::symmetric;
  const PeristalsisReference reference(5, s);
  for (const double t : linspace(0.0, 40.0, 31)) {
    const auto z = sample_at(reference, t);
    for (const auto& sample : z) CHECK(sample.z_m == z[0].z_m);
  }
}

TEST_CASE("A start time and ramp start the wave from rest with continuous derivatives") {
  PeristalsisSettings s;
  s.frequency_hz = 0.2;
  s.offset_m = 0.003;
  s.start_s = 2.0;
  s.ramp_s = 4.0;
  const PeristalsisReference reference(5, s);
  for (const double t : {0.0, 1.0, 2.0}) {
    for (const auto& sample : sample_at(reference, t)) {
      CHECK(sample.z_m == 0.0);
      CHECK(sample.z_dot_m_s == 0.0);
      CHECK(sample.z_ddot_m_s2 == 0.0);
    }
  }
  // Just after the start everything is still tiny (quintic: z ~ (t - t0)^3).
  for (const auto& sample : sample_at(reference, 2.01)) CHECK(std::abs(sample.z_m) < 1e-7);
  check_derivatives(reference, linspace(2.05, 12.0, 60));
  // After the ramp it is the plain wave.
  PeristalsisSettings plain = s;
  plain.ramp_s = 0.0;
  const PeristalsisReference unramped(5, plain);
  const auto a = sample_at(reference, 9.3);
  const auto b = sample_at(unramped, 9.3);
  for (std::size_t i = 0; i < a.size(); ++i) CHECK(a[i].z_m == Approx(b[i].z_m).margin(1e-15));
}

TEST_CASE("Peristalsis rejects impossible settings") {
  PeristalsisSettings s;
  s.frequency_hz = 0.0;
  CHECK_THROWS_AS(PeristalsisReference(5, s), std::invalid_argument);
  s = PeristalsisSettings{};
  s.amplitude_m = -0.001;
  CHECK_THROWS_AS(PeristalsisReference(5, s), std::invalid_argument);
}

TEST_CASE("Regulation reaches the targets at rest in the prescribed time, then holds") {
  const RegulationReference reference({0.0, 0.001, 0.0, 0.01, 0.005}, {0.015, 0.015, 0.0, 0.002, 0.02}, 3.0,
                                      0.5);
  CHECK(reference.prescribed_time_s() == 3.0);
  CHECK(reference.start_time_s() == 0.5);
  CHECK(reference.duration_s() == 3.5);
  REQUIRE(reference.targets_m().size() == 5);
  CHECK(reference.targets_m()[4] == 0.02);
  const auto start = sample_at(reference, 0.5);
  const auto end = sample_at(reference, 3.5);
  const auto later = sample_at(reference, 100.0);
  for (std::size_t i = 0; i < 5; ++i) {
    CHECK(start[i].z_m == Approx(std::vector<double>{0.0, 0.001, 0.0, 0.01, 0.005}[i]));
    CHECK(end[i].z_m == Approx(reference.targets_m()[i]));
    CHECK(later[i].z_m == reference.targets_m()[i]);
    CHECK(start[i].z_dot_m_s == 0.0);
    CHECK(end[i].z_dot_m_s == 0.0);
    CHECK(later[i].z_ddot_m_s2 == 0.0);
  }
  // Monotone transition.
  double previous = 0.0;
  for (const double t : linspace(0.5, 3.5, 100)) {
    const double z = sample_at(reference, t)[0].z_m;
    CHECK(z >= previous);
    previous = z;
  }
  check_derivatives(reference, linspace(0.6, 3.4, 30));
  CHECK_THROWS_AS(RegulationReference({0.0}, {0.01, 0.01}, 3.0), std::invalid_argument);
  CHECK_THROWS_AS(RegulationReference({0.0}, {0.01}, 0.0), std::invalid_argument);
}

TEST_CASE("Irregular peristalsis has continuous derivatives and is seeded") {
  IrregularPeristalsisSettings s;
  s.nominal.frequency_hz = 0.1;
  s.nominal.ramp_s = 3.0;
  s.generated_s = 200.0;
  s.seed = 7;
  const IrregularPeristalsisReference reference(5, s);
  // Across knots (every 10 s) and past the generated range (regular from there on).
  check_derivatives(reference, linspace(0.5, 260.0, 400), 1e-4, 1e-7, 1e-5);
  const IrregularPeristalsisReference same(5, s);
  s.seed = 8;
  const IrregularPeristalsisReference other(5, s);
  bool differs = false;
  for (const double t : linspace(0.0, 200.0, 101)) {
    const auto a = sample_at(reference, t);
    const auto b = sample_at(same, t);
    const auto c = sample_at(other, t);
    for (std::size_t i = 0; i < 5; ++i) {
      CHECK(a[i].z_m == b[i].z_m);
      differs = differs || a[i].z_m != c[i].z_m;
    }
  }
  CHECK(differs);
}
