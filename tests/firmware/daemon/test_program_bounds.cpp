// The rules a program spec meets before its plan is built (program.hpp): the stroke rule per HCS and the
// plan's size, through ProgramBuilder as every entry point calls it.

#include <catch2/catch.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/program.hpp"

using rispa::daemon::ProgramKind;
using rispa::daemon::ProgramSpec;

namespace {

rispa::daemon::Configuration base_configuration() {
  return rispa::daemon::load_configuration(std::string(RISPA_SOURCE_DIR) +
                                           "/tests/firmware/daemon/configs/valid_base.toml");
}

ProgramSpec regulation(std::vector<double> target_mm) {
  ProgramSpec spec;
  spec.kind = ProgramKind::regulation;
  spec.target_mm = std::move(target_mm);
  spec.time_s = 3.0;
  return spec;
}

}  // namespace

TEST_CASE("stroke rule: each HCS's target against its own stroke, the wave against every stroke",
          "[daemon][stroke]") {
  rispa::daemon::Configuration configuration = base_configuration();
  configuration.model.hcs[2].stroke_m = 0.015;  // HCS 3 is shorter
  CHECK_FALSE(rispa::daemon::stroke_problem(regulation({20, 20, 15, 20, 20}), configuration.model));
  const auto target = rispa::daemon::stroke_problem(regulation({20, 20, 16, 20, 20}), configuration.model);
  REQUIRE(target);
  CHECK(target->key == "target_mm");
  CHECK(target->message == "HCS 3: 16 mm is beyond the stroke (0..15 mm)");

  ProgramSpec wave;
  wave.kind = ProgramKind::peristalsis;
  wave.amplitude_mm = 16.0;
  const auto peak = rispa::daemon::stroke_problem(wave, configuration.model);
  REQUIRE(peak);
  CHECK(peak->key == "amplitude_mm");
  CHECK(peak->message == "HCS 3: 16 mm is beyond the stroke (0..15 mm)");
  wave.amplitude_mm = 15.0;
  CHECK_FALSE(rispa::daemon::stroke_problem(wave, configuration.model));

  // build() applies the same rule (the socket and --program go through it).
  const rispa::daemon::ProgramBuilder builder(configuration);
  CHECK_THROWS_WITH(builder.build(regulation({20, 20, 16, 20, 20}), std::vector<double>(5, 0.0)),
                    "program.target_mm: HCS 3: 16 mm is beyond the stroke (0..15 mm)");
}

TEST_CASE("physiological units: occlusion_pct resolves against a0 and meets the stroke rule",
          "[daemon][stroke]") {
  const rispa::daemon::Configuration configuration = base_configuration();
  const double a0_mm = configuration.model.hcs.front().inner_radius_m * 1e3;
  ProgramSpec wave;
  wave.kind = ProgramKind::peristalsis;
  wave.amplitude_mm = 99.0;  // ignored once occlusion_pct is given
  wave.occlusion_pct = 50.0;
  CHECK(rispa::daemon::peristalsis_amplitude_mm(wave, configuration.model) == Approx(0.5 * a0_mm));
  wave.offset_mm = 2.0;  // the peak stays at 50 % of a0: the wave is 2 mm less deep
  CHECK(rispa::daemon::peristalsis_amplitude_mm(wave, configuration.model) == Approx(0.5 * a0_mm - 2.0));
  CHECK_FALSE(rispa::daemon::stroke_problem(wave, configuration.model));

  wave.occlusion_pct = 90.0;  // 23.4 mm with a0 = 26 mm: beyond the 20 mm stroke
  auto problem = rispa::daemon::stroke_problem(wave, configuration.model);
  REQUIRE(problem);
  CHECK(problem->key == "occlusion_pct");
  CHECK(problem->message == "90 % of a0 = 26 mm: 23.4 mm is beyond the stroke (0..20 mm)");
  wave.occlusion_pct = 5.0;  // a peak of 1.3 mm below a 2 mm offset
  problem = rispa::daemon::stroke_problem(wave, configuration.model);
  REQUIRE(problem);
  CHECK(problem->message == "5 % of a0 = 26 mm: the peak 1.3 mm is below offset_mm = 2 mm");
  const rispa::daemon::ProgramBuilder builder(configuration);
  CHECK_THROWS_WITH(builder.build(wave, std::vector<double>(5, 0.0)),
                    Catch::StartsWith("program.occlusion_pct: "));
}

TEST_CASE("plan size: refused with the sample count before anything is allocated", "[daemon][plan]") {
  rispa::daemon::Configuration configuration = base_configuration();
  ProgramSpec slow;
  slow.kind = ProgramKind::peristalsis;
  slow.frequency_hz = 0.001;
  slow.amplitude_mm = 15.0;
  const rispa::daemon::ProgramBuilder builder(configuration);
  CHECK_FALSE(builder.plan_size_problem(slow));      // 50,000 samples at 20 ms
  configuration.controller.sample_period_s = 0.001;  // a 1 ms period: 1,000,000 samples
  const auto problem = builder.plan_size_problem(slow);
  REQUIRE(problem);
  CHECK(problem->key == "frequency_hz");
  CHECK(problem->message.find("needs 1000000 samples (1000 s at 1 ms), above the limit of 100000 samples") !=
        std::string::npos);
  CHECK_THROWS_WITH(builder.build(slow, std::vector<double>(5, 0.0)),
                    Catch::StartsWith("program.frequency_hz: "));
}
