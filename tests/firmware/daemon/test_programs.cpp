// Every kind of program runs in the loop against the simulated rig: the presets, a trajectory
// file, and streamed set-points; programs switch without a restart.

#include <cmath>
#include <fstream>

#include <catch2/catch.hpp>

#include "process.hpp"
#include "sim_rig.hpp"

using rispa::daemon::State;

TEST_CASE("the presets run without a fault", "[daemon][programs]") {
  for (const char* name : {"normal", "dumping", "gastroparesis", "dyspepsia"}) {
    INFO(name);
    rispa::testing::SimRig rig(std::string(R"({"type":"preset","name":")") + name + "\"}");
    REQUIRE(rig.step_until(State::running, 100) > 0);
    rig.step(500);  // 10 s
    CHECK(rig.loop().state() == State::running);
    CHECK(rig.loop().faults() == 0);
  }
}

TEST_CASE("a trajectory file is followed and held at its end", "[daemon][programs]") {
  rispa::testing::ScratchDir scratch;
  const std::string path = scratch.file("ramp.csv");
  {
    std::ofstream csv(path);
    csv << "t,z1,z2,z3,z4,z5\n0,0,0,0,0,0\n2,10,8,6,4,2\n3,10,8,6,4,2\n";
  }
  rispa::testing::SimRig rig(R"({"type":"trajectory","file":")" + path + "\"}");
  REQUIRE(rig.step_until(State::running, 100) > 0);
  CHECK(rig.step_until(State::hold, 200) > 0);  // the file ends at 3 s
  rig.step(50);
  std::array<double, 5> truth{};
  rig.hardware().truth(truth);
  const double expected[] = {10, 8, 6, 4, 2};
  for (std::size_t i = 0; i < 5; ++i) CHECK(std::abs(truth[i] - expected[i]) < 0.2);
}

TEST_CASE("programs switch while running, streamed set-points are followed", "[daemon][programs]") {
  rispa::testing::SimRig rig(R"({"type":"peristalsis","frequency_hz":0.5,"amplitude_mm":15})");
  REQUIRE(rig.step_until(State::running, 100) > 0);
  rig.step(100);
  const auto& configuration = rig.configuration();
  rispa::daemon::ProgramBuilder builder(configuration);
  std::vector<double> here(5);
  for (std::size_t i = 0; i < 5; ++i) here[i] = rig.status().reference_mm[i].get();
  const std::vector<double> target{3, 6, 9, 12, 15};
  rig.mailbox().post_program(builder.transition(here, target, 0.5, rispa::daemon::ProgramKind::stream));
  rig.step();
  CHECK(rig.status().program_kind.get() == rispa::daemon::ProgramKind::stream);
  CHECK(rig.loop().state() == State::running);
  rig.step(100);
  std::array<double, 5> truth{};
  rig.hardware().truth(truth);
  for (std::size_t i = 0; i < 5; ++i) CHECK(std::abs(truth[i] - target[i]) < 0.3);
  CHECK(rig.loop().faults() == 0);
}
