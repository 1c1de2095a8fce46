// Cost of simulating the RiSPA plant as the firmware's simulation loop drives it: every 20 ms tick sets
// new pressure set-points, advances the plant one tick and reads every sensor. Prints the median over
// repetitions of the cost of `--duration` simulated seconds and the multiple of real time, as one JSON
// object.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "rispa/model/simulated_plant.hpp"

namespace {

constexpr double kTickS = 0.02;

double simulate_once(std::size_t hcs_count, double duration_s, const rispa::model::PlantRealism& realism,
                     double& checksum) {
  rispa::model::RingParameters ring = rispa::model::RingParameters::defaults(
      (hcs_count + rispa::model::kHcsPerRing - 1) / rispa::model::kHcsPerRing);
  ring.hcs.resize(hcs_count);
  rispa::model::SimulatedPlant plant(ring, realism);
  std::vector<double> setpoints(hcs_count, 0.0);
  const auto ticks = static_cast<long>(std::llround(duration_s / kTickS));
  const auto start = std::chrono::steady_clock::now();
  for (long tick = 0; tick < ticks; ++tick) {
    const double t = static_cast<double>(tick) * kTickS;
    for (std::size_t i = 0; i < hcs_count; ++i) {
      setpoints[i] = 25e3 * (1.0 - std::cos(0.314 * t - 1.2566 * static_cast<double>(i)));
    }
    plant.set_pressure_setpoints_pa(setpoints);
    plant.advance(kTickS);
    for (std::size_t i = 0; i < hcs_count; ++i) checksum += plant.sensor_counts(i);
  }
  const auto stop = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(stop - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_plant: cost of simulating the RiSPA plant at 50 Hz ticks"};
  std::size_t hcs_count = 5;
  double duration_s = 100.0;
  int repetitions = 21;
  rispa::model::PlantRealism realism;
  app.add_option("--hcs", hcs_count, "number of HCS (default 5)")->check(CLI::Range(1, 10000));
  app.add_option("--duration", duration_s, "simulated seconds per repetition (default 100)")
      ->check(CLI::Range(0.02, 1e5));
  app.add_option("--repetitions", repetitions, "repetitions (default 21)")->check(CLI::Range(1, 10000));
  app.add_option("--step", realism.integration_step_s, "plant integration step, s (default 2e-3)")
      ->check(CLI::Range(1e-6, 0.01));
  CLI11_PARSE(app, argc, argv);

  std::vector<double> costs_s;
  double checksum = 0.0;
  for (int k = 0; k < repetitions; ++k)
    costs_s.push_back(simulate_once(hcs_count, duration_s, realism, checksum));
  std::sort(costs_s.begin(), costs_s.end());
  const double median_s = costs_s[costs_s.size() / 2];
  const double ticks = std::round(duration_s / kTickS);
  const nlohmann::json report = {
      {"benchmark", "bench_plant"},
      {"hcs", hcs_count},
      {"simulated_s", duration_s},
      {"ticks", ticks},
      {"integration_step_ms", realism.integration_step_s * 1e3},
      {"repetitions", repetitions},
      {"median_ms", median_s * 1e3},
      {"min_ms", costs_s.front() * 1e3},
      {"max_ms", costs_s.back() * 1e3},
      {"us_per_tick", median_s / ticks * 1e6},
      {"times_real_time", duration_s / median_s},
      {"checksum", checksum},
  };
  std::cout << report.dump(2) << "\n";
  return 0;
}
