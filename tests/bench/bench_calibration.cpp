// Cost of one VCNL4040 counts -> mm lookup (drivers/vcnl4040 Calibration) against the table's size: the
// control thread does one per sensor per period. Prints the median over repetitions of the mean time per
// lookup, for counts spread over the whole table, as one JSON object.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "drivers/vcnl4040/config.hpp"

namespace {

using rispa::drivers::vcnl4040::Calibration;
using rispa::drivers::vcnl4040::CalibrationPoint;

// A table of `points` over 0..25 mm, counts falling as 1/(d + 5 mm)^2 (the sensor's shape).
Calibration table(std::size_t points) {
  std::vector<CalibrationPoint> rows;
  for (std::size_t k = 0; k < points; ++k) {
    const double d_mm = 25.0 * static_cast<double>(k) / static_cast<double>(points - 1);
    rows.push_back({1.5e6 / ((d_mm + 5.0) * (d_mm + 5.0)), d_mm});
  }
  return Calibration(std::move(rows));
}

double lookup_ns(const Calibration& calibration, int lookups, double& checksum) {
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < lookups; ++k) {
    // Spread over the table's whole range of counts (1667 .. 60000), in an order no predictor follows.
    const double counts = 1700.0 + static_cast<double>((static_cast<long long>(k) * 7919) % 58000);
    checksum += calibration.distance_mm(counts);
  }
  const auto stop = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::nano>(stop - start).count() / lookups;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_calibration: time per counts -> mm lookup against the calibration table's size"};
  int lookups = 20000;
  int repetitions = 11;
  app.add_option("--lookups", lookups, "lookups per repetition (default 20000)")
      ->check(CLI::Range(1, 100000000));
  app.add_option("--repetitions", repetitions, "repetitions (default 11)")->check(CLI::Range(1, 10000));
  CLI11_PARSE(app, argc, argv);

  double checksum = 0.0;
  nlohmann::json tables = nlohmann::json::array();
  for (const std::size_t points : {26U, 1000U, 100000U, 1000000U}) {
    const Calibration calibration = table(points);
    std::vector<double> costs;
    for (int r = 0; r < repetitions; ++r) costs.push_back(lookup_ns(calibration, lookups, checksum));
    std::sort(costs.begin(), costs.end());
    tables.push_back({{"points", points}, {"ns_per_lookup", costs[costs.size() / 2]}});
  }
  const nlohmann::json report = {{"benchmark", "bench_calibration"},
                                 {"lookups", lookups},
                                 {"repetitions", repetitions},
                                 {"tables", tables},
                                 {"checksum", checksum}};
  std::cout << report.dump(2) << "\n";
  return 0;
}
