// A program's plan built ahead while it runs: a builder that falls behind in real time and a trajectory file
// that changes under the run are named faults (vent, latched, logged, in status); in virtual time the loop
// waits.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "process.hpp"
#include "rispa/control/program_plan.hpp"
#include "sim_rig.hpp"

using rispa::daemon::Fault;
using rispa::daemon::State;
using rispa::testing::SimRig;
using namespace std::chrono_literals;

namespace {

// A 60 s regulation whose plan is built 5 samples at a time, `delay` before each.
SimRig::ProgramMaker slow_regulation(std::chrono::microseconds delay) {
  return [delay](const rispa::daemon::Configuration& configuration) {
    const std::size_t n = configuration.hcs_count();
    auto program = std::make_unique<rispa::daemon::Program>();
    program->spec.kind = rispa::daemon::ProgramKind::regulation;
    program->spec.target_mm.assign(n, 8.0);
    program->spec.time_s = 60.0;
    auto reference = std::make_shared<rispa::model::RegulationReference>(std::vector<double>(n, 0.0),
                                                                         std::vector<double>(n, 0.008), 60.0);
    rispa::control::PlanOptions slow;
    slow.chunk_samples = 5;
    slow.lookahead_samples = 50;
    slow.builder_delay = delay;
    program->reference = reference;
    program->plan =
        rispa::control::ProgramPlan::build(configuration.model, configuration.controller, reference, slow)
            .plan;
    REQUIRE(program->plan);
    program->end_s = 60.0;
    return program;
  };
}

bool logged(SimRig& rig, Fault fault) {
  for (const auto& line : rig.log_lines()) {
    if (line.find(std::string("fault ") + rispa::daemon::fault_name(fault)) != std::string::npos) return true;
  }
  return false;
}

void check_safe_and_vented(SimRig& rig, Fault expected) {
  CHECK(rig.loop().state() == State::safe);
  INFO("first fault: " << rispa::daemon::first_fault_name(rig.status().first_fault.get()));
  CHECK(rig.status().first_fault.get() == rispa::daemon::bit(expected));
  CHECK(logged(rig, expected));
  const auto& record = rig.loop().last_record();
  CHECK_FALSE(record.valve_enable);
  CHECK_FALSE(rig.sim().board().valve_enable().value());
  for (std::size_t i = 0; i < rig.configuration().hcs_count(); ++i) CHECK(record.command_kpa[i] == 0.0);
  rig.step(5);  // latched
  CHECK(rig.loop().state() == State::safe);
}

}  // namespace

TEST_CASE("real time: a plan builder that falls behind trips plan_behind and vents", "[daemon][plan]") {
  SimRig rig(slow_regulation(5s), {}, false);
  REQUIRE(rig.step_until(State::running, 200) > 0);
  const int periods = rig.step_until(State::safe, 200);
  INFO("periods until safe: " << periods);
  CHECK(periods > 0);
  CHECK(periods <= 5);  // the first chunk's 5 samples, then the fault in the period that needed the next
  check_safe_and_vented(rig, Fault::plan_behind);
}

TEST_CASE("virtual time: the loop waits for a slow plan builder instead", "[daemon][plan]") {
  SimRig rig(slow_regulation(10ms), {}, true);
  REQUIRE(rig.step_until(State::running, 200) > 0);
  rig.step(100);  // 20 chunks, each 10 ms late
  CHECK(rig.loop().state() == State::running);
  CHECK(rig.status().faults.get() == 0);
}

TEST_CASE("a trajectory file changed in place while it runs trips reference_file and vents",
          "[daemon][plan]") {
  // 30 min at 50 Hz for 5 HCS (about 4 MB): streamed by the plan's builder.
  std::string rows = "t,z1,z2,z3,z4,z5\n";
  for (int k = 0; k <= 90'000; ++k) {
    const double t = 0.02 * k;
    char line[128];
    const double z = 5.0 + 3.0 * std::sin(0.5 * t) + 1.0 * std::sin(0.5 * std::sqrt(2.0) * t);
    std::snprintf(line, sizeof line, "%.2f,%.3f,%.3f,%.3f,%.3f,%.3f\n", t, z, z, z, z, z);
    rows += line;
  }
  const rispa::testing::ScratchDir scratch;
  const std::string path = scratch.write("changing.csv", rows);
  SimRig rig("{\"type\": \"trajectory\", \"file\": \"" + path + "\"}");
  REQUIRE(rig.step_until(State::running, 200) > 0);
  rig.step(500);
  CHECK(rig.loop().state() == State::running);
  { std::ofstream(path, std::ios::app) << "1801,1,1,1,1,1\n"; }
  // The builder reads the file in 64 KB bursts (about 30 s of rows) and runs at most 40 s ahead.
  const int periods = rig.step_until(State::safe, 10'000);
  INFO("periods until safe: " << periods);
  CHECK(periods > 0);
  check_safe_and_vented(rig, Fault::reference_file);
}
