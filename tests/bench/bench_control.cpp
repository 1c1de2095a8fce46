// Per-tick cost of the control law for five HCS (or --hcs N, whole rings of five): Kalman filter + table
// lookup + law (Controller::update), against the online closed-form solve (ZOH discretisation, DARE, Stein,
// closed-form P at the steps to go: what a tick would cost without the table), and the build time of the
// Riccati table for the default 3 s horizon; one JSON object on stdout (targets: tick median < 5 us, build <
// 20 ms).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "rispa/control/controller.hpp"
#include "rispa/control/program_plan.hpp"
#include "rispa/model/reference.hpp"
#include "rispa/model/ring_parameters.hpp"

using namespace rispa;
using Clock = std::chrono::steady_clock;

namespace {

struct Stats {
  double median_us, p99_us, max_us;
};

Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) {
    return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
  };
  return {at(0.5), at(0.99), v.back()};
}

double since_us(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_control: per-tick cost of the FH-SDRE controller"};
  int ticks = 20000;
  int builds = 50;
  std::size_t hcs = model::kHcsPerRing;
  app.add_option("--ticks", ticks, "ticks to time");
  app.add_option("--builds", builds, "plan builds to time");
  app.add_option("--hcs", hcs, "HCS count, a multiple of 5 (whole rings)")
      ->check([](const std::string& value) {
        const auto n = std::stoul(value);
        return n > 0 && n % model::kHcsPerRing == 0 ? std::string()
                                                    : std::string("must be a positive multiple of 5");
      });
  CLI11_PARSE(app, argc, argv);

  const auto ring = model::RingParameters::defaults(hcs / model::kHcsPerRing);
  const control::ControllerConfig config;
  const model::RegulationReference regulation(std::vector<double>(hcs, 0.0), std::vector<double>(hcs, 0.015),
                                              3.0);

  std::vector<double> build_us;
  std::shared_ptr<const control::ProgramPlan> plan;
  for (int b = 0; b < std::max(1, builds); ++b) {
    const auto t0 = Clock::now();
    auto built = control::ProgramPlan::build(ring, config, regulation);
    build_us.push_back(since_us(t0));
    if (!built.plan) {
      std::fprintf(stderr, "plan build failed: %s\n", built.error.c_str());
      return 1;
    }
    plan = built.plan;
  }

  control::Controller controller(hcs);
  std::vector<double> r(hcs, 0.0), p(hcs, 0.0), cmd(hcs, 0.0);
  controller.arm(*plan, r, p);
  std::vector<double> tick_us;
  tick_us.reserve(static_cast<std::size_t>(ticks));
  for (int k = 0; k < ticks; ++k) {
    const double t = 0.02 * (k % 200);  // sweep the horizon and beyond
    for (std::size_t i = 0; i < hcs; ++i)
      r[i] = 7.5 + 7.0 * std::sin(0.01 * k + static_cast<double>(i));  // mm
    const auto t0 = Clock::now();
    controller.update(*plan, t, r, p, cmd);
    tick_us.push_back(since_us(t0));
    p = cmd;
  }

  std::vector<double> online_us;
  const int online_ticks = std::max(10, ticks / 100);
  control::GainRow gain;
  double sink = 0.0;
  for (int k = 0; k < online_ticks; ++k) {
    const auto t0 = Clock::now();
    for (std::size_t i = 0; i < hcs; ++i) {
      control::online_gain(ring.hcs[i], config,
                           1e-3 * (7.5 + 7.0 * std::sin(0.01 * k + static_cast<double>(i))), 0.3,
                           150 - (k % 150), gain);
      sink += gain(0);
    }
    online_us.push_back(since_us(t0));
  }

  const Stats tick = stats(tick_us), online = stats(online_us), build = stats(build_us);
  const auto figures = [](const Stats& s, double scale) {
    return nlohmann::json{
        {"median", s.median_us * scale}, {"p99", s.p99_us * scale}, {"max", s.max_us * scale}};
  };
  const nlohmann::json report = {
      {"benchmark", "bench_control"},
      {"hcs", hcs},
      {"ticks", ticks},
      {"table_tick_us", figures(tick, 1.0)},
      {"online_ticks", online_ticks},
      {"online_tick_us", figures(online, 1.0)},
      {"builds", std::max(1, builds)},
      {"horizon_samples", plan->horizon_samples()},
      {"grid_points", config.grid_points},
      {"table_build_ms", figures(build, 1e-3)},
      {"checksum", sink},
  };
  std::cout << report.dump(2) << "\n";
  return 0;
}
