// The trajectory inputs of tests/fuzz/regressions/trajectory_csv/ (fuzz findings, one HCS each): the loader
// must reject each, or the reference it gives must be finite and inside the stroke at every time.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "reference_checks.hpp"
#include "rispa/model/reference.hpp"

using rispa::model::ReferenceSample;
using rispa::model::TrajectoryError;
using rispa::model::TrajectoryReference;
using rispa::testing::kStrokeM;

TEST_CASE("Trajectory file: fuzz findings are rejected or sample finitely inside the stroke", "[fuzz]") {
  const std::filesystem::path folder =
      std::string(RISPA_SOURCE_DIR) + "/tests/fuzz/regressions/trajectory_csv";
  std::size_t inputs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    ++inputs;
    INFO(entry.path().filename().string());
    try {
      const auto reference = TrajectoryReference::load(entry.path().string(), std::vector<double>{kStrokeM});
      const auto times = reference.times_s();
      for (std::size_t k = 0; k + 1 < times.size(); ++k) {
        std::vector<ReferenceSample> out(1);
        reference.sample(times[k] * 0.5 + times[k + 1] * 0.5, out);
        INFO("t between " << times[k] << " and " << times[k + 1] << " s");
        CHECK(std::isfinite(out[0].z_m));
        CHECK(std::isfinite(out[0].z_dot_m_s));
        CHECK(std::isfinite(out[0].z_ddot_m_s2));
        CHECK((out[0].z_m >= 0.0 && out[0].z_m <= kStrokeM));
      }
    } catch (const TrajectoryError&) {
      // rejected: what the fix should do
    }
  }
  CHECK(inputs >= 2);
}
