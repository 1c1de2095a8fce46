// bench_loop: the whole control loop of rispad in-process (mock drivers at register and frame level,
// simulated plant, estimator, Riccati table, guard, shaper, telemetry push) on a virtual clock.
// Prints the heap allocations per period after arming, counted by the replaced operator new, and
// the per-period compute of the loop (median, p99), as one JSON object for scripts/bench's figure (e).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "alloc_counter.hpp"
#include "sim_rig.hpp"

int main(int argc, char** argv) {
  CLI::App app{"bench_loop: allocations and compute per period of the whole rispad loop"};
  int periods = 10000;
  app.add_option("--periods", periods, "periods to count after arming")->check(CLI::Range(1, 10000000));
  CLI11_PARSE(app, argc, argv);

  rispa::testing::SimRig rig(R"({"type":"peristalsis","frequency_hz":0.05,"amplitude_mm":15})");
  if (rig.step_until(rispa::daemon::State::running, 100) < 0) {
    std::fprintf(stderr, "bench_loop: the loop never reached 'running'\n");
    return 1;
  }
  std::vector<double> cycle_us(static_cast<std::size_t>(periods));
  uint64_t allocations = 0;
  {
    const rispa::testing::AllocationCounter counter;
    for (auto& us : cycle_us) {
      const auto start = std::chrono::steady_clock::now();
      rig.step();
      us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    }
    allocations = counter.allocations();
  }
  if (rig.loop().state() != rispa::daemon::State::running) {
    std::fprintf(stderr, "bench_loop: the loop left 'running' during the run\n");
    return 1;
  }
  std::sort(cycle_us.begin(), cycle_us.end());
  const double median = cycle_us[cycle_us.size() / 2];
  const double p99 = cycle_us[std::min(cycle_us.size() - 1, cycle_us.size() * 99 / 100)];
  const nlohmann::json report = {
      {"benchmark", "bench_loop"},  {"periods", periods},
      {"allocations", allocations}, {"per_period", static_cast<double>(allocations) / periods},
      {"loop_median_us", median},   {"loop_p99_us", p99},
  };
  std::cout << report.dump(2) << "\n";
  return allocations == 0 ? 0 : 1;
}
