#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numeric>

#include "reference_checks.hpp"
#include "rispa/model/reference.hpp"

using namespace rispa::model;
using namespace rispa::testing;

namespace {

struct Peaks {
  std::vector<double> times_s;
  std::vector<double> heights_m;
};

// Local maxima of HCS `i`'s z, sampled every 10 ms over [from, to].
Peaks peaks(const Reference& reference, std::size_t i, double from_s, double to_s) {
  Peaks found;
  double t_prev = from_s;
  double z_prev2 = sample_at(reference, from_s - 0.02)[i].z_m;
  double z_prev = sample_at(reference, from_s - 0.01)[i].z_m;
  for (double t = from_s; t <= to_s; t += 0.01) {
    const double z = sample_at(reference, t)[i].z_m;
    if (z_prev > z_prev2 && z_prev >= z && z_prev > 1e-4) {
      found.times_s.push_back(t_prev);
      found.heights_m.push_back(z_prev);
    }
    z_prev2 = z_prev;
    z_prev = z;
    t_prev = t;
  }
  return found;
}

double relative_spread(const std::vector<double>& values) {
  const double mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  double variance = 0.0;
  for (const double v : values) variance += (v - mean) * (v - mean);
  return std::sqrt(variance / static_cast<double>(values.size())) / mean;
}

std::vector<double> intervals(const std::vector<double>& times) {
  std::vector<double> d;
  for (std::size_t k = 1; k < times.size(); ++k) d.push_back(times[k] - times[k - 1]);
  return d;
}

void check_inside_stroke(const Reference& reference, double to_s) {
  for (const double t : linspace(0.0, to_s, 2001)) {
    for (const auto& sample : sample_at(reference, t)) {
      CHECK(sample.z_m >= -1e-12);
      CHECK(sample.z_m <= kStrokeM);
    }
  }
}

}  // namespace

TEST_CASE("Preset names round-trip") {
  for (const Preset p : {Preset::normal, Preset::dumping, Preset::gastroparesis, Preset::dyspepsia}) {
    CHECK(preset_from_name(preset_name(p)) == p);
  }
  CHECK_FALSE(preset_from_name("healthy").has_value());
}

TEST_CASE("Normal motility: a 0.05 Hz wave travelling round the ring") {
  const auto normal = make_preset(Preset::normal, 5);
  CHECK(normal->hcs_count() == 5);
  CHECK(normal->period_s() == Approx(20.0));
  const Peaks p0 = peaks(*normal, 0, 20.0, 200.0);
  REQUIRE(p0.times_s.size() >= 8);
  for (const double d : intervals(p0.times_s)) CHECK(d == Approx(20.0).margin(0.02));
  for (const double h : p0.heights_m) CHECK(h == Approx(0.015).margin(1e-6));
  // HCS i peaks i/5 of a period after HCS 1.
  const Peaks p2 = peaks(*normal, 2, p0.times_s[2], p0.times_s[2] + 19.99);
  REQUIRE_FALSE(p2.times_s.empty());
  CHECK(p2.times_s[0] - p0.times_s[2] == Approx(8.0).margin(0.02));
  // Periodic from its first sample (the controller's plan wraps one period).
  const auto start = sample_at(*normal, 0.0);
  const auto one_period_later = sample_at(*normal, 20.0);
  for (std::size_t i = 0; i < start.size(); ++i)
    CHECK(start[i].z_m == Approx(one_period_later[i].z_m).margin(1e-12));
  check_inside_stroke(*normal, 100.0);
  check_derivatives(*normal, linspace(0.1, 60.0, 50));
}

TEST_CASE("Dumping syndrome: accelerated motility") {
  const auto normal = make_preset(Preset::normal, 5);
  const auto dumping = make_preset(Preset::dumping, 5);
  CHECK(dumping->period_s() < normal->period_s() / 4);
  const Peaks p = peaks(*dumping, 0, 5.0, 60.0);
  REQUIRE(p.times_s.size() >= 10);
  for (const double d : intervals(p.times_s)) CHECK(d == Approx(dumping->period_s()).margin(0.02));
  for (const double h : p.heights_m) CHECK(h == Approx(0.015).margin(1e-4));
  check_inside_stroke(*dumping, 30.0);
  check_derivatives(*dumping, linspace(0.1, 20.0, 50));
}

TEST_CASE("Gastroparesis: delayed, slower and weaker") {
  const auto normal = make_preset(Preset::normal, 5);
  const auto paresis = make_preset(Preset::gastroparesis, 5);
  // Delayed: each contraction comes later than the normal one (a longer period).
  CHECK(paresis->period_s() > normal->period_s());
  const Peaks weak = peaks(*paresis, 0, 50.0, 400.0);
  const Peaks healthy = peaks(*normal, 0, 50.0, 400.0);
  REQUIRE(weak.times_s.size() >= 4);
  CHECK(*std::max_element(weak.heights_m.begin(), weak.heights_m.end()) <
        0.6 * *std::min_element(healthy.heights_m.begin(), healthy.heights_m.end()));
  check_inside_stroke(*paresis, 200.0);
  check_derivatives(*paresis, linspace(0.1, 120.0, 50));
}

TEST_CASE("Functional dyspepsia: irregular timing and amplitude, deterministic from the seed") {
  const auto dyspepsia = make_preset(Preset::dyspepsia, 5, 42);
  CHECK(dyspepsia->duration_s() == Approx(300.0));  // a finite program: planned over its whole duration
  const Peaks p = peaks(*dyspepsia, 0, 10.0, dyspepsia->duration_s());
  REQUIRE(p.times_s.size() >= 12);
  CHECK(relative_spread(intervals(p.times_s)) > 0.1);
  CHECK(relative_spread(p.heights_m) > 0.1);
  // Still about three per minute on average.
  const double mean_interval =
      (p.times_s.back() - p.times_s.front()) / static_cast<double>(p.times_s.size() - 1);
  CHECK(mean_interval == Approx(20.0).epsilon(0.25));
  check_inside_stroke(*dyspepsia, 1000.0);
  check_derivatives(*dyspepsia, linspace(0.1, 500.0, 200));

  const auto same = make_preset(Preset::dyspepsia, 5, 42);
  const auto other = make_preset(Preset::dyspepsia, 5, 43);
  bool differs = false;
  for (const double t : linspace(0.0, 500.0, 251)) {
    CHECK(sample_at(*same, t)[3].z_m == sample_at(*dyspepsia, t)[3].z_m);
    differs = differs || sample_at(*other, t)[3].z_m != sample_at(*dyspepsia, t)[3].z_m;
  }
  CHECK(differs);
}

TEST_CASE("Preset depth: what the stroke rule checks is the deepest contraction each preset reaches") {
  for (const Preset preset : {Preset::normal, Preset::dumping, Preset::gastroparesis, Preset::dyspepsia}) {
    const auto reference = make_preset(preset, 5, 7);
    const double depth_m = preset_depth_m(preset);
    double deepest_m = 0.0;
    for (const double t : linspace(0.0, 300.0, 300001)) {
      for (const auto& sample : sample_at(*reference, t)) deepest_m = std::max(deepest_m, sample.z_m);
    }
    INFO(preset_name(preset) << ": deepest " << deepest_m << " m, depth " << depth_m << " m");
    CHECK(deepest_m <= depth_m * (1.0 + 1e-12));
    // The regular waves reach their depth (dyspepsia's random cycles only approach it).
    if (preset != Preset::dyspepsia) CHECK(deepest_m == Approx(depth_m).epsilon(1e-5));
  }
}
