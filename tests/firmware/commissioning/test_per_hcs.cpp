// Per-HCS parameters everywhere: the simulated plant's regulator and sensor errors per HCS, the model's
// regulator lag per HCS (the plans built from each HCS's own), and the controller's old key pointing to it.

#include <catch2/catch.hpp>
#include <cmath>

#include "random_rig.hpp"
#include "rispa/config/section_reader.hpp"
#include "rispa/control/program_plan.hpp"
#include "rispa/daemon/configuration.hpp"
#include "rispa/model/reference.hpp"
#include "rispa/model/simulated_plant.hpp"

using rispa::config::ConfigError;
using rispa::testing::ScratchDir;

namespace {

std::string sim_with(const std::string& replace, const std::string& by, const std::string& append = "") {
  std::string text = rispa::testing::read_file(std::string(RISPA_SOURCE_DIR) + "/config/sim.toml");
  if (!replace.empty()) {
    const auto at = text.find(replace);
    REQUIRE(at != std::string::npos);
    text.replace(at, replace.size(), by);
  }
  return text + append;
}

ConfigError config_error(const std::string& text) {
  try {
    (void)rispa::daemon::load_configuration_text(text, "rig.toml");
  } catch (const ConfigError& error) {
    return error;
  }
  FAIL("the configuration was accepted");
  throw std::logic_error("unreachable");
}

}  // namespace

TEST_CASE("[[plant.hcs]] gives each simulated HCS its own regulator and sensor errors", "[commissioning]") {
  const auto configuration = rispa::daemon::load_configuration_text(
      sim_with("", "",
               "\n[[plant.hcs]]\nindex = 2\nregulator_time_constant_s = 0.2\nsensor_gain = 1.08\n"
               "sensor_offset_mm = -0.7\n"),
      "rig.toml");
  const auto& realism = configuration.plant->realism;
  REQUIRE(realism.hcs.size() == 5);
  CHECK(realism.of(0).regulator_time_constant_s == 0.05);  // the ring's
  CHECK(realism.of(1).regulator_time_constant_s == 0.2);
  CHECK(configuration.plant->parameters.hcs[1].regulator_lag_s == 0.2);
  rispa::model::SimulatedPlant plant(configuration.plant->parameters, realism);
  // The sensor: a gain on the curve's scale, its mount 0.7 mm nearer.
  const auto& nominal = plant.sensor_curve();
  CHECK(plant.sensor_curve(0).counts(0.005) == nominal.counts(0.005));
  const double gap = realism.sensor.rest_distance_m - 0.7e-3 + 0.005 + realism.sensor.offset_m;
  CHECK(plant.sensor_curve(1).counts(0.005) ==
        Approx(1.08 * realism.sensor.scale_counts_m2 / (gap * gap) + realism.sensor.baseline_counts));
  // The regulator: after 0.05 s at 40 kPa HCS 1 is at 1 - e^-1 of it, HCS 2 at 1 - e^-0.25.
  plant.set_pressure_setpoints_pa(std::vector<double>(5, 40e3));
  plant.advance(0.05);
  CHECK(plant.regulator_pressure_pa(0) / plant.dac_pressure_pa(0) ==
        Approx(1.0 - std::exp(-1.0)).epsilon(1e-6));
  CHECK(plant.regulator_pressure_pa(1) / plant.dac_pressure_pa(1) ==
        Approx(1.0 - std::exp(-0.25)).epsilon(1e-6));
  // The gauge block of a calibration: held there, then free again.
  plant.hold(2, 0.012);
  plant.advance(0.5);
  CHECK(plant.state(2)(rispa::model::kRadial) == 0.012);
  plant.hold(2, std::nan(""));
  plant.advance(0.5);
  CHECK(plant.state(2)(rispa::model::kRadial) != 0.012);
}

TEST_CASE("bad per-HCS plant keys are errors with file, line and key", "[commissioning]") {
  const std::string base = sim_with("", "");
  const auto lines = static_cast<int64_t>(std::count(base.begin(), base.end(), '\n'));
  auto error = config_error(base + "\n[[plant.hcs]]\nindex = 3\nsensor_gain = 3.0\n");
  CHECK(error.file() == "rig.toml");
  CHECK(error.line() == lines + 4);
  CHECK(error.key() == "plant.hcs[1].sensor_gain");
  error = config_error(base + "\n[[plant.hcs]]\nindex = 1\nregulator_lag_s = 0.1\n");
  CHECK(error.key() == "plant.hcs[1].regulator_lag_s");
  CHECK(error.message().find("regulator_time_constant_s") != std::string::npos);
}

TEST_CASE("the regulator lag is the model's, per HCS; [controller] regulator_lag_s points there",
          "[commissioning]") {
  const auto error = config_error(sim_with("[controller]\n", "[controller]\nregulator_lag_s = 0.08\n"));
  CHECK(error.key() == "controller.regulator_lag_s");
  CHECK(error.message().find("[model] regulator_lag_s") != std::string::npos);

  const auto configuration = rispa::daemon::load_configuration_text(
      sim_with(
          "[model]                        # what the controller believes (shared/design/model.md table)\n"
          "ring_count = 1\n",
          "[model]\nring_count = 1\nregulator_lag_s = 0.06\n[[model.hcs]]\nindex = 3\nregulator_lag_s = "
          "0.15\n"),
      "rig.toml");
  CHECK(configuration.model.hcs[0].regulator_lag_s == 0.06);
  CHECK(configuration.model.hcs[2].regulator_lag_s == 0.15);

  // The plan of each HCS is designed with its own lag: HCS 3's gains are those of a ring whose every
  // regulator is that slow, HCS 1's are not.
  namespace control = rispa::control;
  const rispa::model::RegulationReference reference(std::vector<double>(5, 0.0), std::vector<double>(5, 0.01),
                                                    2.0);
  const auto mixed = control::ProgramPlan::build(configuration.model, configuration.controller, reference);
  auto slow_ring = configuration.model;
  for (auto& hcs : slow_ring.hcs) hcs.regulator_lag_s = 0.15;
  const auto slow = control::ProgramPlan::build(slow_ring, configuration.controller, reference);
  REQUIRE(mixed.plan);
  REQUIRE(slow.plan);
  control::TickGains hcs1, hcs3, slow3;
  REQUIRE(mixed.plan->gains(0, 10, 5.0, control::ControlMode::fh_sdre, hcs1));
  REQUIRE(mixed.plan->gains(2, 10, 5.0, control::ControlMode::fh_sdre, hcs3));
  REQUIRE(slow.plan->gains(2, 10, 5.0, control::ControlMode::fh_sdre, slow3));
  CHECK((hcs3.k - slow3.k).norm() <= 1e-9 * slow3.k.norm());
  CHECK((hcs1.k - hcs3.k).norm() > 0.05 * hcs3.k.norm());
}
