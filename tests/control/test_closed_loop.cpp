// Closed loop against model/'s simulated plant (50 Hz ZOH, 0-50 kPa, sensor noise, 50 ms regulator lag, DAC),
// with every plant parameter 10 % off the controller's model (control::mismatched_ring).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "rispa/config/section_reader.hpp"
#include "rispa/control/closed_loop.hpp"
#include "rispa/model/params_config.hpp"
#include "rispa/model/reference.hpp"

using namespace rispa;
using namespace rispa::control;

namespace {

const model::RingParameters kModel = model::RingParameters::defaults();
const model::RingParameters kPlant = mismatched_ring(kModel, 0.10);

ClosedLoopResult regulate(const ControllerConfig& c, double t_prescribed, double extra_s = 2.0) {
  const model::RegulationReference ref(std::vector<double>(5, 0.0), std::vector<double>(5, 0.015),
                                       t_prescribed);
  ClosedLoopOptions o;
  o.duration_s = t_prescribed + extra_s;
  o.terminal_time_s = t_prescribed;
  auto r = run_closed_loop(kModel, kPlant, model::PlantRealism{}, c, ref, o);
  REQUIRE(r.error.empty());
  REQUIRE(r.metrics.failed_ticks == 0);
  return r;
}

ClosedLoopResult peristalsis(const ControllerConfig& c, double f_hz, double periods) {
  model::PeristalsisSettings s;
  s.frequency_hz = f_hz;
  s.amplitude_m = 0.015;
  const model::PeristalsisReference ref(5, s);
  ClosedLoopOptions o;
  o.duration_s = periods / f_hz;
  o.metrics_from_s = 1.0 / f_hz;  // after the first period
  auto r = run_closed_loop(kModel, kPlant, model::PlantRealism{}, c, ref, o);
  REQUIRE(r.error.empty());
  REQUIRE(r.metrics.failed_ticks == 0);
  return r;
}

// The simulated rig of config/sim.toml (its [plant]: every HCS 10 % stiffer, 10 % less damped, 10 % heavier).
model::PlantConfiguration sim_rig() {
  const std::string path = std::string(RISPA_SOURCE_DIR) + "/config/sim.toml";
  const toml::table root = config::parse_file(path);
  config::SectionReader plant(*root["plant"].as_table(), path, "plant");
  return model::load_plant(plant, kModel);
}

// [controller] of a shipped configuration.
ControllerConfig shipped_controller(const std::string& file) {
  const std::string path = std::string(RISPA_SOURCE_DIR) + "/config/" + file;
  const toml::table root = config::parse_file(path);
  config::SectionReader section(*root["controller"].as_table(), path, "controller");
  return load_controller_config(section);
}

double mean(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

}  // namespace

TEST_CASE("Regulation 0 -> 15 mm in T = 3 s; FH-SDRE against the conventional SDRE (Fig. 10)") {
  ControllerConfig fh;
  const auto r = regulate(fh, 3.0);
  ControllerConfig sd;
  sd.mode = ControlMode::sdre;
  const auto s = regulate(sd, 3.0);
  std::printf(
      "[regulation T=3 s] FH-SDRE: |r(T)-15mm| max %.4f mm, |r'(T)| max %.4f mm/s, time to 0.3 mm %.2f s, "
      "final offset %.4f mm, control norm %.1f kPa\n",
      r.metrics.max_terminal_error_m * 1e3, r.metrics.max_terminal_velocity_m_s * 1e3,
      r.metrics.max_time_to_band_s, max_abs(r.metrics.final_offset_m) * 1e3, r.metrics.mean_control_norm_kpa);
  std::printf(
      "[regulation T=3 s] SDRE:    |r(T)-15mm| max %.4f mm, |r'(T)| max %.4f mm/s, time to 0.3 mm %.2f s, "
      "final offset %.4f mm, control norm %.1f kPa\n",
      s.metrics.max_terminal_error_m * 1e3, s.metrics.max_terminal_velocity_m_s * 1e3,
      s.metrics.max_time_to_band_s, max_abs(s.metrics.final_offset_m) * 1e3, s.metrics.mean_control_norm_kpa);
  for (std::size_t i = 0; i < 5; ++i) {
    INFO("HCS " << i + 1);
    CHECK(r.metrics.terminal_error_m[i] < 0.2e-3);
    CHECK(r.metrics.terminal_velocity_m_s[i] < 1e-3);
    CHECK(std::abs(r.metrics.final_offset_m[i]) < 0.2e-3);
  }
  CHECK(std::isfinite(s.metrics.max_time_to_band_s));
}

TEST_CASE("Regulation in T = 1.5 s and T = 6 s reaches within 0.3 mm at T") {
  ControllerConfig c;
  for (double t : {1.5, 6.0}) {
    const auto r = regulate(c, t, 1.0);
    std::printf(
        "[regulation T=%.1f s] FH-SDRE: |r(T)-15mm| max %.4f mm, |r'(T)| max %.4f mm/s, control norm %.1f "
        "kPa\n",
        t, r.metrics.max_terminal_error_m * 1e3, r.metrics.max_terminal_velocity_m_s * 1e3,
        r.metrics.mean_control_norm_kpa);
    for (std::size_t i = 0; i < 5; ++i) CHECK(r.metrics.terminal_error_m[i] < 0.3e-3);
  }
}

TEST_CASE("Paced regulation: the contraction takes T along the minimum-jerk path instead of arriving early") {
  const ControllerConfig c;
  for (double t_prescribed : {3.0, 6.0}) {
    ClosedLoopOptions o;
    o.duration_s = t_prescribed + 1.0;
    o.terminal_time_s = t_prescribed;
    ClosedLoopResult by_shape[2];
    for (const auto shape : {model::RegulationShape::finite_time, model::RegulationShape::paced}) {
      const model::RegulationReference ref(std::vector<double>(5, 0.0), std::vector<double>(5, 0.015),
                                           t_prescribed, 0.0, shape);
      auto r = run_closed_loop(kModel, kPlant, model::PlantRealism{}, c, ref, o);
      REQUIRE(r.error.empty());
      REQUIRE(r.metrics.failed_ticks == 0);
      by_shape[shape == model::RegulationShape::paced ? 1 : 0] = std::move(r);
    }
    // Mean true r over the HCS at time t, and the minimum-jerk path 15 mm (10 s^3 - 15 s^4 + 6 s^5), s = t /
    // T.
    const auto r_at = [](const ClosedLoopResult& r, double t) {
      const std::size_t n = r.log.hcs_count;
      const auto k = static_cast<std::size_t>(std::llround(t / (r.log.t_s[1] - r.log.t_s[0])));
      double sum = 0.0;
      for (std::size_t i = 0; i < n; ++i) sum += r.log.true_r_m[k * n + i];
      return sum / static_cast<double>(n) * 1e3;
    };
    const auto path = [&](double t) {
      const double s = t / t_prescribed;
      return 15.0 * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
    };
    const ClosedLoopResult& fast = by_shape[0];
    const ClosedLoopResult& paced = by_shape[1];
    double worst_mm = 0.0;
    for (double t = 0.5; t <= t_prescribed; t += 0.25)
      worst_mm = std::max(worst_mm, std::abs(r_at(paced, t) - path(t)));
    std::printf(
        "[regulation T=%.0f s] at T/4, T/2: finite_time %.2f, %.2f mm; paced %.2f, %.2f mm (path %.2f, "
        "%.2f); "
        "paced off the path by at most %.2f mm, |r(T)-15| %.3f mm, |r'(T)| %.2f mm/s\n",
        t_prescribed, r_at(fast, t_prescribed / 4), r_at(fast, t_prescribed / 2),
        r_at(paced, t_prescribed / 4), r_at(paced, t_prescribed / 2), path(t_prescribed / 4),
        path(t_prescribed / 2), worst_mm, paced.metrics.max_terminal_error_m * 1e3,
        paced.metrics.max_terminal_velocity_m_s * 1e3);
    CHECK(r_at(fast, t_prescribed / 2) > 14.0);  // "there by T": long before T
    CHECK(r_at(paced, t_prescribed / 2) == Approx(7.5).margin(1.0));
    CHECK(worst_mm < 1.0);
    CHECK(paced.metrics.max_terminal_error_m < 0.3e-3);
    CHECK(paced.metrics.max_terminal_velocity_m_s < 2e-3);
  }
}

TEST_CASE(
    "Offset-free: plain state feedback leaves a static offset on the 10 %-off plant, the disturbance state "
    "removes it") {
  ControllerConfig plain;
  plain.kf_disturbance_walk_pa = 0.0;  // no disturbance state: plain state feedback on the estimate
  const auto p = regulate(plain, 3.0, 3.0);
  const auto d = regulate(ControllerConfig{}, 3.0, 3.0);
  std::printf("[offset] final offset, plain state feedback: %.3f mm; with the disturbance state: %.4f mm\n",
              max_abs(p.metrics.final_offset_m) * 1e3, max_abs(d.metrics.final_offset_m) * 1e3);
  CHECK(max_abs(p.metrics.final_offset_m) > 0.3e-3);
  CHECK(max_abs(d.metrics.final_offset_m) < 0.1e-3);
}

// Issue 14: the hold is offset-free over the whole stroke on a rig 20 % off the model. The rig here is
// softer, more damped and heavier (stiffness 0.85, damping 1.2, mass 1.2 times the model), so it needs less
// pressure than the model believes: 20 mm takes 42.5 kPa where the model says 50. With a 45 kPa limit the
// model's pressure for the target lies beyond the limit although the rig's does not; a plan that clipped its
// reference input to the limit (while its state reference kept the unclipped pressure) settled short (19.1
// mm).
TEST_CASE(
    "Offset-free at the stroke end on a rig 20 % off, with and without pressure headroom in the model") {
  model::RingParameters rig = kModel;
  for (model::HcsParameters& h : rig.hcs) {
    h.stiffness_n_per_m *= 0.85;
    h.damping_n_s_per_m *= 1.2;
    h.mass_kg *= 1.2;
  }
  const model::RegulationReference ref(std::vector<double>(5, 0.0), std::vector<double>(5, 0.020), 3.0);
  ClosedLoopOptions o;
  o.duration_s = 8.0;
  for (const double p_max_pa : {50e3, 45e3}) {
    ControllerConfig c;
    c.pressure_max_pa = p_max_pa;
    const auto r = run_closed_loop(kModel, rig, model::PlantRealism{}, c, ref, o);
    REQUIRE(r.error.empty());
    // The final offset of the true position, averaged over the last second (the sensor noise moves it a
    // little).
    const std::size_t n = r.log.hcs_count, samples = r.log.t_s.size();
    double worst_mm = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      double sum = 0.0;
      std::size_t count = 0;
      for (std::size_t k = 0; k < samples; ++k) {
        if (r.log.t_s[k] < o.duration_s - 1.0) continue;
        sum += r.log.true_r_m[k * n + i] - 0.020;
        ++count;
      }
      worst_mm = std::max(worst_mm, std::abs(sum / static_cast<double>(count)) * 1e3);
    }
    std::printf("[offset] 20 mm on the 0.85/1.2/1.2 rig, p_max %.0f kPa: worst mean offset %.4f mm\n",
                p_max_pa * 1e-3, worst_mm);
    CHECK(worst_mm < 0.05);
  }
}

TEST_CASE("Peristalsis, 15 mm travelling wave: RMSE after the first period at 0.05, 0.5 and 1 Hz") {
  const ControllerConfig c;
  struct Case {
    double f_hz, periods, limit_mm;
  };
  for (const Case& k : {Case{0.05, 2.0, 0.3}, Case{0.5, 5.0, 1.5}, Case{1.0, 6.0, 3.4}}) {
    const auto r = peristalsis(c, k.f_hz, k.periods);
    ControllerConfig no_preview = c;
    no_preview.preview = false;
    no_preview.saturation_aware = false;
    const auto np = peristalsis(no_preview, k.f_hz, k.periods);
    ControllerConfig sd = c;
    sd.mode = ControlMode::sdre;
    const auto s = peristalsis(sd, k.f_hz, k.periods);
    std::printf(
        "[peristalsis %.2f Hz] RMSE mean over 5 HCS: FH-SDRE %.3f mm (limit %.1f; plan build %.1f ms), "
        "without preview/saturation awareness %.3f mm, conventional SDRE %.3f mm\n",
        k.f_hz, r.metrics.mean_rmse_m * 1e3, k.limit_mm, r.plan_build_s * 1e3, np.metrics.mean_rmse_m * 1e3,
        s.metrics.mean_rmse_m * 1e3);
    CHECK(r.metrics.mean_rmse_m < k.limit_mm * 1e-3);
  }
}

TEST_CASE("Peristalsis that rests, then ramps in: only the period after the start-up repeats") {
  // A user program with start_s / ramp_s: planned over the start-up and one period, wrapping back to the end
  // of the start-up. (Wrapping to t = 0 would replay the rest and the ramp every period.)
  const ControllerConfig c;
  struct Case {
    double f_hz, start_s, ramp_s, periods, limit_mm;
  };
  for (const Case& k : {Case{0.05, 2.0, 10.0, 3.0, 0.3}, Case{0.5, 0.0, 3.0, 6.0, 1.5}}) {
    model::PeristalsisSettings s;
    s.frequency_hz = k.f_hz;
    s.amplitude_m = 0.015;
    s.start_s = k.start_s;
    s.ramp_s = k.ramp_s;
    const model::PeristalsisReference ref(5, s);
    ClosedLoopOptions o;
    o.duration_s = k.start_s + k.ramp_s + k.periods / k.f_hz;
    o.metrics_from_s =
        k.start_s + k.ramp_s + 1.0 / k.f_hz;  // after the start-up and one period, as without it
    const auto r = run_closed_loop(kModel, kPlant, model::PlantRealism{}, c, ref, o);
    REQUIRE(r.error.empty());
    REQUIRE(r.metrics.failed_ticks == 0);
    // The plan's own reference is the wave itself at every sample, also periods later.
    const auto plan = ProgramPlan::build(kModel, c, ref).plan;
    REQUIRE(plan);
    const double dt = plan->sample_period_s();
    CHECK(plan->wrap_start_samples() == std::llround((k.start_s + k.ramp_s) / dt));
    std::vector<model::ReferenceSample> z(5);
    double worst_mm = 0.0;
    for (std::int64_t n = 0; n < std::llround(o.duration_s / dt); n += 7) {
      ref.sample(static_cast<double>(n) * dt, z);
      for (std::size_t i = 0; i < 5; ++i)
        worst_mm = std::max(worst_mm, std::abs(plan->reference_r_mm(i, n) - z[i].z_m * 1e3));
    }
    std::printf(
        "[peristalsis %.2f Hz, start %.0f s, ramp %.0f s] RMSE mean over 5 HCS %.3f mm (limit %.1f); plan "
        "reference off the wave by at most %.2g mm\n",
        k.f_hz, k.start_s, k.ramp_s, r.metrics.mean_rmse_m * 1e3, k.limit_mm, worst_mm);
    CHECK(worst_mm < 1e-6);
    CHECK(r.metrics.mean_rmse_m < k.limit_mm * 1e-3);
  }
}

TEST_CASE(
    "The finite-time effect: same Q and R, the FH law within 0.3 mm in at most 0.6 x the conventional time") {
  // config/fh_vs_sdre.toml's weights on sim.toml's rig, regulation 0 -> 15 mm with T = 1 s
  // (control/README.md, "The finite-time effect"); the conventional law on the same weights needs about 2.1
  // s.
  ControllerConfig fh = shipped_controller("fh_vs_sdre.toml");
  REQUIRE(fh.mode == ControlMode::fh_sdre);
  ControllerConfig sd = fh;
  sd.mode = ControlMode::sdre;
  const model::PlantConfiguration rig = sim_rig();
  const model::RegulationReference ref(std::vector<double>(5, 0.0), std::vector<double>(5, 0.015), 1.0);
  ClosedLoopOptions o;
  o.duration_s = 4.0;
  o.terminal_time_s = 1.0;
  const auto r = run_closed_loop(kModel, rig.parameters, rig.realism, fh, ref, o);
  const auto s = run_closed_loop(kModel, rig.parameters, rig.realism, sd, ref, o);
  REQUIRE(r.error.empty());
  REQUIRE(s.error.empty());
  // Saturated samples (at 50 kPa) during the FH law's rise.
  const std::size_t n = r.log.hcs_count;
  std::size_t saturated = 0, rise = 0;
  for (std::size_t k = 0; k < r.log.t_s.size() && r.log.t_s[k] < r.metrics.max_time_to_band_s; ++k, ++rise) {
    for (std::size_t i = 0; i < n; ++i) {
      if (r.log.command_pa[k * n + i] >= fh.pressure_max_pa - 1.0) ++saturated;
    }
  }
  const double ratio = r.metrics.max_time_to_band_s / s.metrics.max_time_to_band_s;
  std::printf(
      "[finite-time effect, T = 1 s] within 0.3 mm: FH-SDRE %.2f s, SDRE %.2f s, ratio %.2f; at T: %.3f / "
      "%.3f "
      "mm off; control norm %.1f / %.1f kPa; FH saturated %.1f %% of its rise; final offset %.4f / %.4f mm\n",
      r.metrics.max_time_to_band_s, s.metrics.max_time_to_band_s, ratio, r.metrics.max_terminal_error_m * 1e3,
      s.metrics.max_terminal_error_m * 1e3, r.metrics.mean_control_norm_kpa, s.metrics.mean_control_norm_kpa,
      100.0 * static_cast<double>(saturated) / static_cast<double>(rise * n),
      max_abs(r.metrics.final_offset_m) * 1e3, max_abs(s.metrics.final_offset_m) * 1e3);
  CHECK(ratio <= 0.6);
  CHECK(r.metrics.max_time_to_band_s <= 1.0 + 1e-9);   // there by T
  CHECK(s.metrics.max_terminal_error_m > 1e-3);        // the conventional law is not, at T
  CHECK(saturated * 2 < rise * n);                     // not saturated for most of the rise
  CHECK(max_abs(r.metrics.final_offset_m) < 0.05e-3);  // both offset-free
  CHECK(max_abs(s.metrics.final_offset_m) < 0.05e-3);
  CHECK(r.metrics.mean_control_norm_kpa >
        s.metrics.mean_control_norm_kpa);  // faster at a higher control norm
}

TEST_CASE(
    "Command-rate weight: at 0.5 Hz on the simulated rig the command's variation halves for <= 5 % more "
    "RMSE") {
  // sim.toml's [controller] (r_rate chosen from control/README.md's trade-off table) against the same without
  // it.
  const ControllerConfig shipped = shipped_controller("sim.toml");
  REQUIRE(shipped.r_rate > 0.0);
  ControllerConfig without = shipped;
  without.r_rate = 0.0;
  model::PeristalsisSettings settings;
  settings.frequency_hz = 0.5;
  settings.amplitude_m = 0.015;
  const model::PeristalsisReference ref(5, settings);
  ClosedLoopOptions o;
  o.duration_s = 12.0;
  o.metrics_from_s = 2.0;  // after the first period: 5 periods scored
  const model::PlantConfiguration rig = sim_rig();
  const auto with_rate = run_closed_loop(kModel, rig.parameters, rig.realism, shipped, ref, o);
  const auto plain = run_closed_loop(kModel, rig.parameters, rig.realism, without, ref, o);
  REQUIRE(with_rate.error.empty());
  REQUIRE(plain.error.empty());
  const double periods = 5.0;
  const double tv_with = mean(with_rate.metrics.command_variation_kpa) / periods;
  const double tv_plain = mean(plain.metrics.command_variation_kpa) / periods;
  std::printf(
      "[command rate, 0.5 Hz] r_rate %.2g: RMSE %.3f mm, command variation %.1f kPa per period; r_rate 0: "
      "RMSE %.3f mm, %.1f kPa per period\n",
      shipped.r_rate, with_rate.metrics.mean_rmse_m * 1e3, tv_with, plain.metrics.mean_rmse_m * 1e3,
      tv_plain);
  CHECK(tv_with <= 0.5 * tv_plain);
  CHECK(with_rate.metrics.mean_rmse_m <= 1.05 * plain.metrics.mean_rmse_m);
}

TEST_CASE(
    "The shipped rate limit can act (below the full swing per period) and does not in normal operation") {
  // sim.toml's [limits] rate_limit_kpa_per_s against the largest step between two commands of the controller
  // on sim.toml's rig: waves at 0.05, 0.5 and 1 Hz and a regulation to 15 mm in 3 s. (The first command after
  // arming, from rest, may be larger: the limit spreads it over two periods, a soft start.)
  const std::string path = std::string(RISPA_SOURCE_DIR) + "/config/sim.toml";
  const toml::table root = config::parse_file(path);
  const double limit_kpa_per_s = root["limits"]["rate_limit_kpa_per_s"].value_or(0.0);
  const ControllerConfig c = shipped_controller("sim.toml");
  const double limit_kpa = limit_kpa_per_s * c.sample_period_s;
  const model::PlantConfiguration rig = sim_rig();
  const auto largest_step_kpa = [](const ClosedLoopResult& r) {
    const std::size_t n = r.log.hcs_count;
    double step = 0.0;
    for (std::size_t k = 1; k < r.log.t_s.size(); ++k) {
      for (std::size_t i = 0; i < n; ++i) {
        step =
            std::max(step, std::abs(r.log.command_pa[k * n + i] - r.log.command_pa[(k - 1) * n + i]) * 1e-3);
      }
    }
    return step;
  };
  double worst_kpa = 0.0;
  for (double f_hz : {0.05, 0.5, 1.0}) {
    model::PeristalsisSettings settings;
    settings.frequency_hz = f_hz;
    settings.amplitude_m = 0.015;
    ClosedLoopOptions o;
    o.duration_s = std::min(3.0 / f_hz, 20.0);
    const auto r =
        run_closed_loop(kModel, rig.parameters, rig.realism, c, model::PeristalsisReference(5, settings), o);
    REQUIRE(r.error.empty());
    worst_kpa = std::max(worst_kpa, largest_step_kpa(r));
    std::printf("[rate limit] %.2f Hz: largest command step %.2f kPa per period\n", f_hz,
                largest_step_kpa(r));
  }
  ClosedLoopOptions o;
  o.duration_s = 5.0;
  const model::RegulationReference regulation(std::vector<double>(5, 0.0), std::vector<double>(5, 0.015),
                                              3.0);
  const auto r = run_closed_loop(kModel, rig.parameters, rig.realism, c, regulation, o);
  REQUIRE(r.error.empty());
  std::printf(
      "[rate limit] regulation 0 -> 15 mm in 3 s: largest command step %.2f kPa per period; limit %.1f kPa "
      "per period\n",
      largest_step_kpa(r), limit_kpa);
  worst_kpa = std::max(worst_kpa, largest_step_kpa(r));
  CHECK(limit_kpa < 0.5 * c.pressure_max_pa * 1e-3);  // can act: well below the full swing
  CHECK(limit_kpa > worst_kpa);                       // does not, while the controller works as designed
}
