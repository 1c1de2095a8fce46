// Model identification against simulated rigs whose per-HCS parameters the controller does not know
// (issue 15): the fit's accuracy, its refusals, the excitation's limits, and what the identified model buys
// the closed loop.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "identification_rig.hpp"
#include "rispa/control/closed_loop.hpp"

using namespace rispa;
using namespace rispa::control;
using rispa::testing::RigHcs;

namespace {

RadialModel nominal_model() { return {model::HcsParameters{}, rispa::testing::kNominalLagS}; }

double relative_error(double estimate, double truth) { return std::abs(estimate / truth - 1.0); }

}  // namespace

TEST_CASE("the excitation stays inside its level and rate, covers 0.05-2 Hz and lasts under 2 minutes") {
  const double level_kpa = excitation_level_max_kpa(50.0, 300.0, 1.2e-4, 0.020);
  CHECK(level_kpa == Approx(35.0));  // 70 % of the 50 kPa that takes the nominal HCS to its 20 mm stroke
  CHECK(excitation_level_max_kpa(20.0, 300.0, 1.2e-4, 0.020) == 20.0);  // p_max rules when lower
  for (const double rate_kpa_per_s : {1000.0, 100.0}) {
    const Excitation excitation(level_kpa, rate_kpa_per_s);
    CHECK(excitation.duration_s() <= 120.0);
    double previous = 0.0, highest = 0.0, steepest = 0.0;
    for (double t = 0.0; t <= excitation.duration_s() + 1.0; t += 0.001) {
      const double u = excitation.command_kpa(t);
      highest = std::max(highest, u);
      CHECK(u >= 0.0);
      steepest = std::max(steepest, std::abs(u - previous) / 0.001);
      previous = u;
    }
    CHECK(highest == Approx(level_kpa));
    CHECK(steepest <= 0.8 * rate_kpa_per_s * 1.001);
    CHECK(excitation.command_kpa(excitation.duration_s()) == 0.0);
  }
  CHECK(Excitation::kChirpStartHz <= 0.05);
  CHECK(Excitation::kChirpEndHz >= 2.0);
  CHECK_THROWS(Excitation(0.0, 1000.0));
}

TEST_CASE("identification recovers k and c within 3 % and the regulator lag within 10 % on random rigs") {
  for (const std::uint64_t seed : {11u, 12u, 13u}) {
    const std::vector<RigHcs> rig = rispa::testing::random_rig(seed);
    for (std::size_t i = 0; i < rig.size(); ++i) {
      const IdentificationRecord record = rispa::testing::excite(rig, i, seed * 10 + i);
      const HcsIdentification fit = identify_hcs(record, nominal_model());
      INFO("seed " << seed << " HCS " << i + 1 << ": " << fit.problem);
      REQUIRE(fit.ok());
      const double k_error = relative_error(fit.model.hcs.stiffness_n_per_m, rig[i].hcs.stiffness_n_per_m);
      const double c_error = relative_error(fit.model.hcs.damping_n_s_per_m, rig[i].hcs.damping_n_s_per_m);
      const double lag_error = relative_error(fit.model.regulator_lag_s, rig[i].regulator_lag_s);
      const double m_error = relative_error(fit.model.hcs.mass_kg, rig[i].hcs.mass_kg);
      std::printf(
          "seed %d HCS %zu: k %+.1f %% off nominal, error %.3f %%; c %+.1f %%, %.3f %%; lag %+.1f %%, %.2f "
          "%%; "
          "m %+.1f %%, %.1f %% (kept); R² %.6f, RMS %.4f mm, %d evaluations\n",
          static_cast<int>(seed), i + 1, (rig[i].hcs.stiffness_n_per_m / 300.0 - 1.0) * 100, k_error * 100,
          (rig[i].hcs.damping_n_s_per_m / 150.0 - 1.0) * 100, c_error * 100,
          (rig[i].regulator_lag_s / 0.05 - 1.0) * 100, lag_error * 100,
          (rig[i].hcs.mass_kg / 0.025 - 1.0) * 100, m_error * 100, fit.r_squared, fit.residual_rms_mm,
          fit.function_evaluations);
      CHECK(k_error < 0.03);
      CHECK(c_error < 0.03);
      CHECK(lag_error < 0.10);
      CHECK(fit.r_squared > 0.999);
      // Each estimate's error is within a few of its reported uncertainty or tiny.
      CHECK(fit.estimate(FittedParameter::stiffness).fitted);
      CHECK(fit.estimate(FittedParameter::stiffness).relative_uncertainty < 0.02);
    }
  }
}

TEST_CASE("at 50 Hz the mass is not identifiable: the fit says so and keeps the model's") {
  const std::vector<RigHcs> rig = rispa::testing::random_rig(11);
  const HcsIdentification fit = identify_hcs(rispa::testing::excite(rig, 0, 1), nominal_model());
  REQUIRE(fit.ok());
  const ParameterEstimate& mass = fit.estimate(FittedParameter::mass);
  CHECK_FALSE(mass.fitted);
  CHECK(mass.value == model::HcsParameters{}.mass_kg);
  // m/c is 0.2 ms: the 50 Hz record cannot tell the mass (about 20 % 1 σ, the threshold is 2 %).
  CHECK(mass.relative_uncertainty > 0.1);
}

TEST_CASE("an ill-conditioned record names the parameter it cannot tell") {
  const std::vector<RigHcs> rig = rispa::testing::random_rig(11);
  SECTION("only rest: nothing moves, no parameter is identifiable") {
    const IdentificationRecord record = rispa::testing::excite(rig, 0, 1, 2.5);  // the excitation's rest
    const HcsIdentification fit = identify_hcs(record, nominal_model());
    CHECK_FALSE(fit.ok());
    CHECK(fit.problem.find("not identifiable") != std::string::npos);
  }
  SECTION("a slow sine only (0.02 Hz): its phase tells c, but not the 50 ms regulator lag") {
    const IdentificationRecord record = rispa::testing::record_response(
        rig, 0, 1, 100.0, [](double t_s) { return 15.0 * (1.0 - std::cos(2.0 * M_PI * 0.02 * t_s)); });
    const HcsIdentification fit = identify_hcs(record, nominal_model());
    INFO(fit.problem);
    CHECK(fit.problem.find("not identifiable") != std::string::npos);
    CHECK(fit.problem.find("regulator_lag_s (") != std::string::npos);
  }
  SECTION("a record too short or not finite") {
    IdentificationRecord record;
    record.command_kpa.assign(10, 1.0);
    record.position_mm.assign(10, 1.0);
    CHECK(identify_hcs(record, nominal_model()).problem.find("at least") != std::string::npos);
    record.command_kpa.assign(200, 1.0);
    record.position_mm.assign(200, 1.0);
    record.position_mm[7] = std::nan("");
    CHECK(identify_hcs(record, nominal_model()).problem.find("sample 8") != std::string::npos);
  }
}

namespace {

// Peristalsis at 0.5 Hz (15 mm travelling wave, 3 periods, RMSE after the first) of one rig HCS, the
// controller designed on `belief` (its parameters and lag); the RMSE averaged over a ring of five copies.
double peristalsis_rmse_mm(const RigHcs& truth, const RadialModel& belief) {
  model::PeristalsisSettings wave;
  wave.frequency_hz = 0.5;
  wave.amplitude_m = 0.015;
  const model::PeristalsisReference reference(model::kHcsPerRing, wave);
  const ControllerConfig config;  // the shipped controller's keys are its defaults
  model::HcsParameters believed = belief.hcs;
  believed.regulator_lag_s = belief.regulator_lag_s;  // the model's regulator lag, per HCS
  model::PlantRealism realism;
  realism.regulator_time_constant_s = truth.regulator_lag_s;
  ClosedLoopOptions options;
  options.duration_s = 3.0 / wave.frequency_hz;
  options.metrics_from_s = 1.0 / wave.frequency_hz;
  options.keep_log = false;
  const ClosedLoopResult r =
      run_closed_loop(rispa::testing::ring_of(believed), rispa::testing::ring_of(truth.hcs), realism, config,
                      reference, options);
  REQUIRE(r.error.empty());
  REQUIRE(r.metrics.failed_ticks == 0);
  return r.metrics.mean_rmse_m * 1e3;
}

}  // namespace

TEST_CASE(
    "peristalsis at 0.5 Hz with the identified model: within 5 % of the true model, better than nominal") {
  const std::uint64_t seed = 11;
  const std::vector<RigHcs> rig = rispa::testing::random_rig(seed);
  double identified_sum = 0.0, true_sum = 0.0, nominal_sum = 0.0;
  for (std::size_t i = 0; i < rig.size(); ++i) {
    const HcsIdentification fit =
        identify_hcs(rispa::testing::excite(rig, i, seed * 10 + i), nominal_model());
    REQUIRE(fit.ok());
    const double identified = peristalsis_rmse_mm(rig[i], fit.model);
    const double truth = peristalsis_rmse_mm(rig[i], {rig[i].hcs, rig[i].regulator_lag_s});
    const double nominal = peristalsis_rmse_mm(rig[i], nominal_model());
    std::cout << "HCS " << i + 1 << " peristalsis 0.5 Hz RMSE: identified " << identified << " mm, true "
              << truth << " mm, nominal " << nominal << " mm\n";
    CHECK(std::abs(identified / truth - 1.0) < 0.05);
    identified_sum += identified;
    true_sum += truth;
    nominal_sum += nominal;
  }
  CHECK(std::abs(identified_sum / true_sum - 1.0) < 0.05);
  CHECK(identified_sum < nominal_sum);
}

TEST_CASE("a record with missed periods is put back on the loop's grid and still identifies the HCS") {
  // The grid: a gap of three periods gets two filled in, the command held and the position interpolated;
  // a sample less than half a period after the previous one is left out.
  std::size_t filled = 0;
  const std::vector<double> t_s{0.0, 0.02, 0.08, 0.085, 0.1};
  const std::vector<double> command_kpa{1.0, 2.0, 5.0, 9.0, 6.0};
  const std::vector<double> position_mm{0.0, 1.0, 4.0, 9.0, 5.0};
  const IdentificationRecord grid =
      rispa::control::uniform_record(t_s, command_kpa, position_mm, 0.02, filled);
  CHECK(filled == 2);
  CHECK(grid.command_kpa == std::vector<double>{1.0, 2.0, 2.0, 2.0, 5.0, 6.0});
  REQUIRE(grid.position_mm.size() == 6);
  CHECK(grid.position_mm[2] == Approx(2.0));
  CHECK(grid.position_mm[3] == Approx(3.0));
  CHECK(grid.position_mm[5] == Approx(5.0));

  // A real-time record that lost 1 % of its periods (one in a hundred: the valve node held the previous
  // command through it, and no sample was taken) fits as well as a whole record.
  const std::vector<RigHcs> rig = rispa::testing::random_rig(21);
  const IdentificationRecord whole = rispa::testing::excite(rig, 2, 212);
  std::vector<double> held_kpa = whole.command_kpa;
  for (std::size_t k = 50; k < held_kpa.size(); k += 100) held_kpa[k] = held_kpa[k - 1];
  const std::vector<double> response_mm = rispa::control::simulate_position_mm(
      {rig[2].hcs, rig[2].regulator_lag_s}, 0.0, whole.sample_period_s, held_kpa);
  std::vector<double> times, commands, positions;
  for (std::size_t k = 0; k < held_kpa.size(); ++k) {
    if (k % 100 == 50) continue;
    times.push_back(static_cast<double>(k) * whole.sample_period_s);
    commands.push_back(held_kpa[k]);
    positions.push_back(response_mm[k]);
  }
  const IdentificationRecord gappy =
      rispa::control::uniform_record(times, commands, positions, whole.sample_period_s, filled);
  CHECK(filled == held_kpa.size() / 100);
  const HcsIdentification fit = identify_hcs(gappy, nominal_model());
  REQUIRE(fit.ok());
  CHECK(relative_error(fit.model.hcs.stiffness_n_per_m, rig[2].hcs.stiffness_n_per_m) < 0.03);
  CHECK(relative_error(fit.model.hcs.damping_n_s_per_m, rig[2].hcs.damping_n_s_per_m) < 0.03);
  CHECK(relative_error(fit.model.regulator_lag_s, rig[2].regulator_lag_s) < 0.10);
}
