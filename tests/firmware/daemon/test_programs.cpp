// Every kind of program runs in the loop against the simulated rig: the presets, a trajectory
// file, and streamed set-points; programs switch without a restart.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <utility>

#include "process.hpp"
#include "rispa/model/reference.hpp"
#include "sim_rig.hpp"

using rispa::daemon::State;

TEST_CASE("the presets run, each reaching its own depth, tracked closely and without a fault",
          "[daemon][programs]") {
  // RMSE bounds (mm) with about 2× margin over the measured figures (0.028 / 1.05 / 0.010 / 0.020 mm): the
  // dumping wave (0.5 Hz, 15 mm) asks more than the 50 kPa bound can give on this rig, 10 % slower than the
  // model.
  const std::pair<const char*, double> presets[] = {
      {"normal", 0.06}, {"dumping", 2.0}, {"gastroparesis", 0.03}, {"dyspepsia", 0.05}};
  for (const auto& [name, max_rmse_mm] : presets) {
    INFO(name);
    const auto preset = rispa::model::preset_from_name(name);
    REQUIRE(preset.has_value());
    const double depth_mm = rispa::model::preset_depth_m(*preset) * 1e3;
    const auto reference = rispa::model::make_preset(*preset, 5);
    // Scored after the start-up and 3 s of settling, over at least 20 s and one whole wave period.
    const int settle_periods = static_cast<int>((reference->periodic_from_s() + 3.0) / 0.02);
    const int periods = static_cast<int>(std::max(20.0, reference->period_s()) / 0.02);

    rispa::testing::SimRig rig(std::string(R"({"type":"preset","name":")") + name + "\"}");
    REQUIRE(rig.step_until(State::running, 100) > 0);
    rig.step(settle_periods);
    double deepest_mm = 0.0, squared_error = 0.0;
    std::array<double, 5> truth{};
    for (int k = 0; k < periods; ++k) {
      rig.step();
      rig.hardware().truth(truth);
      for (std::size_t i = 0; i < 5; ++i) {
        const double ref_mm = rig.status().reference_mm[i].get();
        deepest_mm = std::max(deepest_mm, ref_mm);
        squared_error += (truth[i] - ref_mm) * (truth[i] - ref_mm);
      }
    }
    const double rmse_mm = std::sqrt(squared_error / (5.0 * periods));
    std::printf("[preset %s] depth %.2f mm, deepest reference %.2f mm, RMSE %.3f mm over %d periods\n", name,
                depth_mm, deepest_mm, rmse_mm, periods);
    // The wave goes deep (an irregular preset does not reach its deepest in every 20 s), never deeper than it
    // says.
    CHECK(deepest_mm > 0.7 * depth_mm);
    CHECK(deepest_mm < depth_mm + 1e-6);
    CHECK(rmse_mm < max_rmse_mm);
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
