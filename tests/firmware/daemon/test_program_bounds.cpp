// The rules a program spec meets before its plan is built (program.hpp): the stroke rule per HCS and the
// plan's size, through ProgramBuilder as every entry point calls it.

#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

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

TEST_CASE("stroke rule: each HCS's target against its own stroke, the wave against every stroke", "[daemon][stroke]") {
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

TEST_CASE("plan size: refused with the sample count before anything is allocated", "[daemon][plan]") {
  rispa::daemon::Configuration configuration = base_configuration();
  ProgramSpec slow;
  slow.kind = ProgramKind::peristalsis;
  slow.frequency_hz = 0.001;
  slow.amplitude_mm = 15.0;
  const rispa::daemon::ProgramBuilder builder(configuration);
  CHECK_FALSE(builder.plan_size_problem(slow));  // 50,000 samples at 20 ms
  configuration.controller.sample_period_s = 0.001;  // a 1 ms period: 1,000,000 samples
  const auto problem = builder.plan_size_problem(slow);
  REQUIRE(problem);
  CHECK(problem->key == "frequency_hz");
  CHECK(problem->message.find("needs 1000000 samples (1000 s at 1 ms), above the limit of 100000 samples") !=
        std::string::npos);
  CHECK_THROWS_WITH(builder.build(slow, std::vector<double>(5, 0.0)), Catch::StartsWith("program.frequency_hz: "));
}
