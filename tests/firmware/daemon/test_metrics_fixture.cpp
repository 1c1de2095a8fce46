// The metrics of a telemetry file, as scripts/rispa_metrics.py defines them (RMSE, maximum and terminal
// error, control norm per HCS and its mean), computed here from tests/data/telemetry_regulation.csv with the
// C++ reader and compared with the values pinned in telemetry_regulation.metrics.json, which the Python
// module's tests (tests/python/test_rispa_metrics.py) compare with too: the two definitions cannot drift
// apart.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "telemetry_csv.hpp"

TEST_CASE("metrics: the C++ definitions give the values pinned for the Python module", "[daemon][metrics]") {
  const std::string data = std::string(RISPA_SOURCE_DIR) + "/tests/data/telemetry_regulation";
  const rispa::testing::TelemetryCsv csv(data + ".csv");
  std::ifstream pinned_file(data + ".metrics.json");
  const nlohmann::json pinned = nlohmann::json::parse(pinned_file);
  const double from_s = pinned["window"]["from_s"], to_s = pinned["window"]["to_s"];
  const double scored_from_s = from_s + pinned["window"]["skip_s"].get<double>();
  constexpr std::size_t kHcs = 5;

  std::vector<double> squared(kHcs, 0.0), max_error(kHcs, 0.0), terminal(kHcs, 0.0), norm2(kHcs, 0.0);
  std::size_t scored = 0;
  for (std::size_t row = 0; row < csv.size(); ++row) {
    const double t = csv.number(row, "t");
    if (t < from_s || t > to_s) continue;
    const bool score = t >= scored_from_s;
    scored += score ? 1 : 0;
    for (std::size_t i = 0; i < kHcs; ++i) {
      const std::string k = std::to_string(i + 1);
      const double error = csv.number(row, "true" + k) - csv.number(row, "ref" + k);
      const double command_kpa = csv.number(row, "cmd" + k);
      norm2[i] += command_kpa * command_kpa;
      terminal[i] = std::abs(error);
      if (!score) continue;
      squared[i] += error * error;
      max_error[i] = std::max(max_error[i], std::abs(error));
    }
  }
  REQUIRE(scored > 100);
  double mean_norm = 0.0;
  for (std::size_t i = 0; i < kHcs; ++i) {
    INFO("HCS " << i + 1);
    CHECK(std::sqrt(squared[i] / static_cast<double>(scored)) ==
          Approx(pinned["rmse_mm"][i].get<double>()).epsilon(1e-12));
    CHECK(max_error[i] == Approx(pinned["max_error_mm"][i].get<double>()).epsilon(1e-12));
    CHECK(terminal[i] == Approx(pinned["terminal_mm"][i].get<double>()).epsilon(1e-9));
    CHECK(std::sqrt(norm2[i]) == Approx(pinned["control_norm_kpa"][i].get<double>()).epsilon(1e-12));
    mean_norm += std::sqrt(norm2[i]) / static_cast<double>(kHcs);
  }
  CHECK(mean_norm == Approx(pinned["control_norm"].get<double>()).epsilon(1e-12));
}
