#include <algorithm>
#include <cmath>

#include "plan_builder.hpp"
#include "rispa/control/riccati.hpp"
#include "rispa/model/hcs_dynamics.hpp"

namespace rispa::control {
namespace {

constexpr double kMinLagS = 1e-4;  // lag_s = 0 is modelled as a 0.1 ms lag (e^{-dt/lag} ~ 0 at 50 Hz)

double effective_lag(double lag_s) { return std::max(lag_s, kMinLagS); }

}  // namespace

RateForm rate_form(const ControllerConfig& c, double lag_s) {
  const double one_minus_alpha = 1.0 - lag_factor(c, lag_s);
  const double rho = c.r_rate * one_minus_alpha * one_minus_alpha;
  RateForm f;
  f.input_weight = c.r + rho;
  f.sigma = rho / f.input_weight;
  f.p_weight = c.r * rho / f.input_weight;
  return f;
}

GainRow law_gain(const GainRow& design_gain, const RateForm& form) {
  GainRow k = design_gain;
  k(4) -= form.sigma;
  return k;
}

void to_rate_form(const RateForm& form, RefPoint& point) {
  if (form.sigma == 0.0) return;
  point.a(4) = point.b;
  point.b *= 1.0 - form.sigma;  // r / R
}

DesignMatrix weight_q(const ControllerConfig& c, double lag_s) {
  DesignVector d;
  d << c.q_r, c.q_v, c.q_theta, c.q_omega, rate_form(c, lag_s).p_weight;
  return d.asDiagonal();
}

DesignMatrix weight_f(const ControllerConfig& c) {
  DesignVector d;
  d << c.f, c.f_v, c.q_theta, c.q_omega, 0.0;
  return d.asDiagonal();
}

DesignModel design_model(const model::HcsParameters& hcs, double r_m, double theta_dot_rad_s) {
  const model::HcsDynamics dyn(hcs);
  model::HcsState x = model::HcsState::Zero();
  x(model::kRadial) = r_m;
  x(model::kAngleRate) = theta_dot_rad_s;
  const model::HcsMatrix a_si = dyn.sdc_a(x);
  const model::HcsInputVector b_si = dyn.sdc_b(x);
  // x_c = S x with S = diag(1e3, 1e3, 1, 1); u_c = 1e-3 u.
  Eigen::Vector4d s(1e3, 1e3, 1.0, 1.0);
  DesignModel m;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) m.a(i, j) = s(i) * a_si(i, j) / s(j);
    m.a(i, 4) = s(i) * b_si(i) * 1e3;
  }
  const double lag = effective_lag(hcs.regulator_lag_s);
  m.a(4, 4) = -1.0 / lag;
  m.b(4) = 1.0 / lag;
  return m;
}

Discrete discretise(const model::HcsParameters& hcs, double r_m, double theta_dot,
                    const ControllerConfig& c) {
  const DesignModel m = design_model(hcs, r_m, theta_dot);
  Discrete d;
  Eigen::Matrix<double, kDesignStates, 1> bd;
  zoh_discretise<kDesignStates, 1>(m.a, m.b, c.sample_period_s, d.a, bd);
  d.b = bd;
  return d;
}

Discrete design_discrete(const model::HcsParameters& hcs, double r_m, double theta_dot,
                         const ControllerConfig& c) {
  Discrete d = discretise(hcs, r_m, theta_dot, c);
  d.a.col(4) += rate_form(c, hcs.regulator_lag_s).sigma * d.b;
  return d;
}

double lag_factor(const ControllerConfig& c, double lag_s) {
  return std::exp(-c.sample_period_s / effective_lag(lag_s));
}

GridPosition grid_position(const ControllerConfig& c, double r_mm) noexcept {
  const double lo = c.grid_r_min_m * 1e3, hi = c.grid_r_max_m * 1e3;
  const double h = (hi - lo) / static_cast<double>(c.grid_points - 1);
  const double pos = std::clamp((std::isfinite(r_mm) ? r_mm : lo) - lo, 0.0, hi - lo) / h;
  const int j = std::min(static_cast<int>(pos), c.grid_points - 2);
  return {j, pos - static_cast<double>(j)};
}

double grid_r_mm(const ControllerConfig& config, int grid_index) noexcept {
  const double lo = config.grid_r_min_m * 1e3, hi = config.grid_r_max_m * 1e3;
  return lo + (hi - lo) * static_cast<double>(grid_index) / static_cast<double>(config.grid_points - 1);
}

bool online_gain(const model::HcsParameters& hcs, const ControllerConfig& config, double r_m,
                 double theta_dot_rad_s, int steps_to_go, GainRow& gain) noexcept {
  const Discrete d = design_discrete(hcs, r_m, theta_dot_rad_s, config);
  const RateForm form = rate_form(config, hcs.regulator_lag_s);
  const Eigen::Matrix<double, 1, 1> r_w = Eigen::Matrix<double, 1, 1>::Constant(form.input_weight);
  const auto dre = DiscreteDre<kDesignStates, 1>::create(d.a, d.b, weight_q(config, hcs.regulator_lag_s), r_w,
                                                         weight_f(config));
  if (!dre.ok()) return false;
  const DesignMatrix p = steps_to_go <= 0 ? dre.value.p_ss() : dre.value.p(steps_to_go - 1);
  const double s = form.input_weight + d.b.dot(p * d.b);
  gain = law_gain((d.b.transpose() * p * d.a) / s, form);
  return gain.allFinite();
}

}  // namespace rispa::control
