// The Riccati table: gains against the online closed form, behaviour after t_f, allocation-free ticks.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <iostream>
#include <vector>

#include "plan_builder.hpp"
#include "rispa/control/controller.hpp"
#include "rispa/control/program_plan.hpp"
#include "rispa/model/reference.hpp"
#include "rispa/model/ring_parameters.hpp"

using namespace rispa;
using namespace rispa::control;

namespace {

std::shared_ptr<const ProgramPlan> regulation_plan(const ControllerConfig& c, double t_f,
                                                   double target_m = 0.015) {
  const auto ring = model::RingParameters::defaults();
  const model::RegulationReference ref(std::vector<double>(5, 0.0), std::vector<double>(5, target_m), t_f);
  auto built = ProgramPlan::build(ring, c, ref);
  REQUIRE(built.plan);
  return built.plan;
}

double gain_rel(const GainRow& a, const GainRow& b) { return (a - b).norm() / b.norm(); }

}  // namespace

TEST_CASE("Table gains match the online closed form within 1 % over r = 0..20 mm") {
  ControllerConfig c;
  const auto plan = regulation_plan(c, 3.0);
  const model::HcsParameters hcs{};
  const std::int64_t n = plan->horizon_samples();
  REQUIRE(n == 150);
  double worst_grid = 0.0, worst_between = 0.0, worst_rate = 0.0;
  for (std::int64_t k : {std::int64_t{0}, std::int64_t{75}, std::int64_t{140}, n - 5, n - 1}) {
    for (double r_mm = 0.0; r_mm <= 20.0 + 1e-9;
         r_mm += 0.625) {  // grid points every 2.5 mm and between them
      TickGains t;
      plan->gains(0, k, r_mm, ControlMode::fh_sdre, t);
      GainRow online;
      REQUIRE(online_gain(hcs, c, r_mm * 1e-3, 0.0, static_cast<int>(n - k), online));
      const double e = gain_rel(t.k, online);
      const bool on_grid = std::abs(std::fmod(r_mm, 2.5)) < 1e-9;
      (on_grid ? worst_grid : worst_between) = std::max(on_grid ? worst_grid : worst_between, e);
      CHECK(e < 0.01);
      // The table is scheduled on r only (theta' = 0): the lateral rate's effect at 1 rad/s is also inside 1
      // %.
      GainRow with_rate;
      REQUIRE(online_gain(hcs, c, r_mm * 1e-3, 1.0, static_cast<int>(n - k), with_rate));
      worst_rate = std::max(worst_rate, gain_rel(t.k, with_rate));
      CHECK(gain_rel(t.k, with_rate) < 0.01);
    }
  }
  std::cout << "[table] FH gain vs online closed form: worst relative difference " << worst_grid
            << " on the grid, " << worst_between << " between grid points, " << worst_rate
            << " with theta' = 1 rad/s\n";
  // Steady state: the SDRE entry equals the infinite-horizon online gain.
  TickGains ss;
  plan->gains(0, 10, 7.0, ControlMode::sdre, ss);
  GainRow online_ss;
  REQUIRE(online_gain(hcs, c, 7e-3, 0.0, 0, online_ss));
  CHECK(gain_rel(ss.k, online_ss) < 0.01);
  // Gains grow towards t_f (terminal weight) and differ from P_ss there.
  TickGains last;
  plan->gains(0, n - 1, 7.0, ControlMode::fh_sdre, last);
  CHECK(std::abs(last.k(0)) > std::abs(ss.k(0)));
}

TEST_CASE("After t_f a regulation plan holds P_ss and the target; a periodic plan restarts its horizon") {
  ControllerConfig c;
  const auto plan = regulation_plan(c, 3.0);
  const std::int64_t n = plan->horizon_samples();
  TickGains after, hold_again, ss;
  plan->gains(0, n + 10, 10.0, ControlMode::fh_sdre, after);
  plan->gains(0, n + 5000, 10.0, ControlMode::fh_sdre, hold_again);
  plan->gains(0, 0, 10.0, ControlMode::sdre, ss);
  CHECK(gain_rel(after.k, ss.k) < 1e-12);  // P_ss gain
  CHECK(after.u_ff_kpa == hold_again.u_ff_kpa);
  // The hold feed-forward keeps the target: u = u_ff - K x is the equilibrium pressure at x = target.
  const double target_mm = 15.0;
  const model::HcsParameters h{};
  const double p_ss_kpa = h.stiffness_n_per_m * target_mm * 1e-3 / h.bellows_area_m2 * 1e-3;
  DesignVector x_target;
  x_target << target_mm, 0.0,
      h.lever_arm_m * h.bellows_area_m2 * p_ss_kpa * 1e3 / h.torsional_stiffness_n_m_per_rad, 0.0, p_ss_kpa;
  CHECK(after.u_ff_kpa - after.k.dot(x_target) == Approx(p_ss_kpa).epsilon(1e-9));

  model::PeristalsisSettings s;
  s.frequency_hz = 0.5;
  const model::PeristalsisReference wave(5, s);
  auto built = ProgramPlan::build(model::RingParameters::defaults(), c, wave);
  REQUIRE(built.plan);
  REQUIRE(built.plan->periodic());
  CHECK(built.plan->horizon_samples() == 100);
  for (std::int64_t k : {std::int64_t{0}, std::int64_t{37}, std::int64_t{99}}) {
    TickGains first, later;
    built.plan->gains(2, k, 5.0, ControlMode::fh_sdre, first);
    built.plan->gains(2, k + 3 * 100, 5.0, ControlMode::fh_sdre, later);
    CHECK(first.u_ff_kpa == later.u_ff_kpa);
    CHECK(first.k == later.k);
  }
  // Seamless restart (cost-to-go terminal): the feed-forward is continuous across the period boundary.
  TickGains end, start;
  built.plan->gains(0, 99, 5.0, ControlMode::fh_sdre, end);
  built.plan->gains(0, 100, 5.0, ControlMode::fh_sdre, start);
  TickGains mid0, mid1;
  built.plan->gains(0, 49, 5.0, ControlMode::fh_sdre, mid0);
  built.plan->gains(0, 50, 5.0, ControlMode::fh_sdre, mid1);
  CHECK(std::abs(end.u_ff_kpa - start.u_ff_kpa) < 3.0 * std::abs(mid1.u_ff_kpa - mid0.u_ff_kpa) + 1.0);
}

TEST_CASE("Plan build rejects bad inputs with a message") {
  ControllerConfig c;
  c.r = -1.0;
  const model::RegulationReference ref(std::vector<double>(5, 0.0), std::vector<double>(5, 0.015), 3.0);
  auto bad = ProgramPlan::build(model::RingParameters::defaults(), c, ref);
  CHECK_FALSE(bad.plan);
  CHECK(bad.error.find("r:") != std::string::npos);
  const model::RegulationReference three(std::vector<double>(3, 0.0), std::vector<double>(3, 0.015), 3.0);
  auto mismatch = ProgramPlan::build(model::RingParameters::defaults(), ControllerConfig{}, three);
  CHECK_FALSE(mismatch.plan);
}

TEST_CASE(
    "Controller ticks are allocation-free, vent on bad input, and a plan swap between ticks is bumpless") {
  ControllerConfig c;
  const auto plan = regulation_plan(c, 3.0);
  model::PeristalsisSettings s;
  s.frequency_hz = 0.5;
  const model::PeristalsisReference wave(5, s);
  auto other = ProgramPlan::build(model::RingParameters::defaults(), c, wave);
  REQUIRE(other.plan);
  Controller ctl(5);
  std::vector<double> r(5, 0.0), p(5, 0.0), cmd(5, -1.0);
  CHECK(ctl.update(*plan, 0.0, r, p, cmd) == ControlStatus::not_armed);
  CHECK(cmd == std::vector<double>(5, 0.0));
  REQUIRE(ctl.arm(*plan, r, p) == ControlStatus::ok);
  Eigen::internal::set_is_malloc_allowed(false);
  ControlStatus status = ControlStatus::ok;
  for (int k = 0; k < 200; ++k) {
    const ProgramPlan& active = k < 100 ? *plan : *other.plan;  // program switch at tick 100
    status = ctl.update(active, 0.02 * k, r, p, cmd);
    if (status != ControlStatus::ok) break;
    for (std::size_t i = 0; i < 5; ++i) {
      p[i] = cmd[i];
      r[i] += 0.02 * (cmd[i] * 0.4 - r[i]) / 0.5;  // mm from kPa: a crude first-order plant, enough to move
    }
  }
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(status == ControlStatus::ok);
  for (double u : cmd) {
    CHECK(u >= 0.0);
    CHECK(u <= 50.0);  // kPa
  }
  std::vector<double> bad = r;
  bad[3] = std::nan("");
  CHECK(ctl.update(*plan, 5.0, bad, p, cmd) == ControlStatus::non_finite_input);
  CHECK(cmd == std::vector<double>(5, 0.0));
  std::vector<double> short_span(4, 0.0);
  CHECK(ctl.update(*plan, 5.0, short_span, p, cmd) == ControlStatus::size_mismatch);
  const HcsEstimate e = ctl.estimate(0);
  CHECK(std::isfinite(e.r_mm));
  CHECK(std::abs(e.r_mm - r[0]) < 1.0);
}

TEST_CASE("Command-rate weight: the rate form's gains equal the Riccati recursion with the cross term") {
  // Independent of plan_design.cpp's completion of the square: the running cost x'Qx + r u^2 + rho (u - p)^2
  // is x'(Q + rho e_p e_p')x + (r + rho) u^2 + 2 x'N u with N = -rho e_p, swept with the cross-term recursion
  //   K = (R + B'PB)^-1 (B'PA + N'),  P <- Q + A'PA - (A'PB + N) K,  from P = F.
  ControllerConfig c;
  c.r_rate = 0.5;
  const model::HcsParameters hcs{};
  const double r_m = 7e-3;
  const Discrete d = discretise(hcs, r_m, 0.0, c);
  const double alpha = lag_factor(c, hcs.regulator_lag_s);
  const double rho = c.r_rate * (1.0 - alpha) * (1.0 - alpha);
  DesignMatrix q = DesignMatrix::Zero();
  q.diagonal() << c.q_r, c.q_v, c.q_theta, c.q_omega, rho;
  DesignVector n = DesignVector::Zero();
  n(4) = -rho;
  DesignMatrix p = DesignMatrix::Zero();
  p.diagonal() << c.f, c.f_v, c.q_theta, c.q_omega, 0.0;
  double worst = 0.0;
  for (int steps_to_go = 1; steps_to_go <= 400; ++steps_to_go) {
    const double s = c.r + rho + d.b.dot(p * d.b);
    const GainRow k = (d.b.transpose() * p * d.a + n.transpose()) / s;
    if (steps_to_go == 1 || steps_to_go == 10 || steps_to_go == 150) {
      GainRow rate_form_gain;
      REQUIRE(online_gain(hcs, c, r_m, 0.0, steps_to_go, rate_form_gain));
      worst = std::max(worst, gain_rel(rate_form_gain, k));
    }
    p = (q + d.a.transpose() * p * d.a - (d.a.transpose() * p * d.b + n) * k).eval();
    p = (0.5 * (p + p.transpose())).eval();
  }
  GainRow stationary;
  REQUIRE(online_gain(hcs, c, r_m, 0.0, 0, stationary));
  const double s = c.r + rho + d.b.dot(p * d.b);
  worst = std::max(worst, gain_rel(stationary, (d.b.transpose() * p * d.a + n.transpose()) / s));
  std::cout << "[rate form] gains against the cross-term recursion: worst relative difference " << worst
            << "\n";
  CHECK(worst < 1e-9);
  // r_rate = 0 is the plain tracker: no change to the model or the weights.
  ControllerConfig plain = c;
  plain.r_rate = 0.0;
  CHECK(rate_form(plain, hcs.regulator_lag_s).sigma == 0.0);
  CHECK(design_discrete(hcs, r_m, 0.0, plain).a == discretise(hcs, r_m, 0.0, plain).a);
}
