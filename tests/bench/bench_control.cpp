// Per-tick cost of the control law for five HCS (or --hcs N, whole rings of five): Kalman filter + table lookup + law (Controller::update), against
// the online closed-form solve (ZOH discretisation, DARE, Stein, closed-form P at the steps to go: what a tick
// would cost without the table), and the build time of the Riccati table for the default 3 s horizon.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include <CLI/CLI.hpp>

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
  const auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
  return {at(0.5), at(0.99), v.back()};
}

double since_us(Clock::time_point t0) { return std::chrono::duration<double, std::micro>(Clock::now() - t0).count(); }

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
        return n > 0 && n % model::kHcsPerRing == 0 ? std::string() : std::string("must be a positive multiple of 5");
      });
  CLI11_PARSE(app, argc, argv);

  const auto ring = model::RingParameters::defaults(hcs / model::kHcsPerRing);
  const control::ControllerConfig config;
  const model::RegulationReference regulation(std::vector<double>(hcs, 0.0), std::vector<double>(hcs, 0.015), 3.0);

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
    for (std::size_t i = 0; i < hcs; ++i) r[i] = 1e-3 * (7.5 + 7.0 * std::sin(0.01 * k + static_cast<double>(i)));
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
      control::online_gain(ring.hcs[i], config, 1e-3 * (7.5 + 7.0 * std::sin(0.01 * k + static_cast<double>(i))), 0.3,
                           150 - (k % 150), gain);
      sink += gain(0);
    }
    online_us.push_back(since_us(t0));
  }

  const Stats tick = stats(tick_us), online = stats(online_us), build = stats(build_us);
  std::printf("bench_control: tick (%zu HCS: Kalman filter + table lookup + law): median %.2f us, p99 %.2f us, "
              "max %.2f us (%d ticks)\n", hcs, tick.median_us, tick.p99_us, tick.max_us, ticks);
  std::printf("bench_control: online closed-form solve (%zu HCS: ZOH + DARE + Stein + P(tau)): median %.1f us, "
              "p99 %.1f us, max %.1f us (%d ticks)\n", hcs, online.median_us, online.p99_us, online.max_us, online_ticks);
  std::printf("bench_control: table build, 3 s horizon (150 samples x %d grid points x %zu HCS): median %.2f ms, "
              "p99 %.2f ms (%d builds)\n", config.grid_points, hcs, build.median_us * 1e-3, build.p99_us * 1e-3,
              std::max(1, builds));
  std::printf("bench_control: targets: tick median < 5 us, build < 20 ms (checksum %g)\n", sink);
  return 0;
}
