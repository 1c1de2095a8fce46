#include "rispa/control/identification.hpp"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <unsupported/Eigen/MatrixFunctions>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

namespace rispa::control {
namespace {

constexpr double kBoundLog = 1.3862943611198906;  // ln 4: each parameter within [prior / 4, 4 prior]
constexpr double kAtBoundShare = 0.99;            // |ln(p / prior)| beyond 99 % of ln 4: "at its bound"
constexpr double kJacobianLogStep = 1e-5;         // central differences in ln p
constexpr std::size_t kMinSamples = 100;
constexpr std::size_t kParameterCount = static_cast<std::size_t>(FittedParameter::count);

using Vector3 = Eigen::Vector3d;

// x = [r mm, r' mm/s, p kPa]; exact zero-order-hold step x+ = phi x + gamma u.
struct Discrete {
  Eigen::Matrix3d phi;
  Vector3 gamma;
};

// Force per kPa over the mass, in mm/s² (A_b · 1e3 Pa/kPa · 1e3 mm/m / m).
double input_gain(const model::HcsParameters& hcs) { return hcs.bellows_area_m2 * 1e6 / hcs.mass_kg; }

Discrete discretize(const RadialModel& model, double h_s) {
  const model::HcsParameters& hcs = model.hcs;
  Eigen::Matrix4d augmented = Eigen::Matrix4d::Zero();
  augmented(0, 1) = 1.0;
  augmented(1, 0) = -hcs.stiffness_n_per_m / hcs.mass_kg;
  augmented(1, 1) = -hcs.damping_n_s_per_m / hcs.mass_kg;
  augmented(1, 2) = input_gain(hcs);
  augmented(2, 2) = -1.0 / model.regulator_lag_s;
  augmented(2, 3) = 1.0 / model.regulator_lag_s;
  const Eigen::Matrix4d e = (augmented * h_s).exp();
  return {e.topLeftCorner<3, 3>(), e.topRightCorner<3, 1>()};
}

double& member(RadialModel& m, FittedParameter p) {
  switch (p) {
    case FittedParameter::stiffness:
      return m.hcs.stiffness_n_per_m;
    case FittedParameter::damping:
      return m.hcs.damping_n_s_per_m;
    case FittedParameter::mass:
      return m.hcs.mass_kg;
    default:
      return m.regulator_lag_s;
  }
}

// The free parameters and how a solver vector z maps onto them: z[i] for free[i], the offset last.
struct Parametrisation {
  RadialModel prior;
  std::vector<FittedParameter> free;

  [[nodiscard]] std::size_t size() const { return free.size() + 1; }
  [[nodiscard]] RadialModel model(const Eigen::VectorXd& z) const {
    RadialModel m = prior;
    for (std::size_t i = 0; i < free.size(); ++i) {
      const double zi = z(static_cast<Eigen::Index>(i));
      member(m, free[i]) = parameter_value(prior, free[i]) * std::exp(kBoundLog * std::tanh(zi / kBoundLog));
    }
    return m;
  }
  [[nodiscard]] static double offset(const Eigen::VectorXd& z) { return z(z.size() - 1); }
  // The solver vector of a model (its parameters inside the bounds).
  [[nodiscard]] Eigen::VectorXd solver_vector(const RadialModel& m, double offset_mm) const {
    Eigen::VectorXd z(static_cast<Eigen::Index>(size()));
    for (std::size_t i = 0; i < free.size(); ++i) {
      const double share =
          std::log(parameter_value(m, free[i]) / parameter_value(prior, free[i])) / kBoundLog;
      z(static_cast<Eigen::Index>(i)) = kBoundLog * std::atanh(std::clamp(share, -0.999999, 0.999999));
    }
    z(z.size() - 1) = offset_mm;
    return z;
  }
};

Eigen::VectorXd residuals(const RadialModel& model, double offset_mm, const IdentificationRecord& record) {
  const std::vector<double> y =
      simulate_position_mm(model, offset_mm, record.sample_period_s, record.command_kpa);
  Eigen::VectorXd r(static_cast<Eigen::Index>(y.size()));
  for (std::size_t k = 0; k < y.size(); ++k) r(static_cast<Eigen::Index>(k)) = y[k] - record.position_mm[k];
  return r;
}

// The output-error residuals as Eigen's NonLinearOptimization functor.
struct OutputError {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;

  const Parametrisation* parametrisation;
  const IdentificationRecord* record;

  [[nodiscard]] Eigen::Index inputs() const { return static_cast<Eigen::Index>(parametrisation->size()); }
  [[nodiscard]] Eigen::Index values() const { return static_cast<Eigen::Index>(record->position_mm.size()); }
  int operator()(const Eigen::VectorXd& z, Eigen::VectorXd& fvec) const {
    fvec = residuals(parametrisation->model(z), Parametrisation::offset(z), *record);
    return fvec.allFinite() ? 0 : -1;
  }
};

// dr/d(ln p) for each parameter in `columns`, and dr/d(offset) last, at `model`.
Eigen::MatrixXd log_jacobian(const RadialModel& model, double offset_mm, const IdentificationRecord& record,
                             std::span<const FittedParameter> columns) {
  const auto n = static_cast<Eigen::Index>(record.position_mm.size());
  Eigen::MatrixXd j(n, static_cast<Eigen::Index>(columns.size() + 1));
  for (std::size_t c = 0; c < columns.size(); ++c) {
    RadialModel up = model, down = model;
    member(up, columns[c]) *= std::exp(kJacobianLogStep);
    member(down, columns[c]) *= std::exp(-kJacobianLogStep);
    j.col(static_cast<Eigen::Index>(c)) =
        (residuals(up, offset_mm, record) - residuals(down, offset_mm, record)) / (2.0 * kJacobianLogStep);
  }
  j.col(j.cols() - 1) = Eigen::VectorXd::Constant(n, 1.0);  // the offset adds to every sample
  return j;
}

struct Uncertainty {
  Eigen::VectorXd relative;  // sqrt of the covariance's diagonal (ln p: relative; offset: mm)
  double reciprocal_condition = 0.0;
  Eigen::Index weakest = 0;  // the column most involved in JᵀJ's smallest eigenvalue
};

Uncertainty uncertainty(const Eigen::MatrixXd& j, double residual_variance) {
  const Eigen::VectorXd norms = j.colwise().norm().transpose();
  Uncertainty u;
  u.relative = Eigen::VectorXd::Constant(j.cols(), std::numeric_limits<double>::infinity());
  for (Eigen::Index c = 0; c < norms.size(); ++c)
    if (!(norms(c) > 0.0)) {  // a parameter the record does not depend on at all
      u.weakest = c;
      return u;
    }
  const Eigen::MatrixXd scaled = j * norms.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd normal = scaled.transpose() * scaled;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(normal);
  const Eigen::VectorXd& lambda = eigen.eigenvalues();
  u.reciprocal_condition = lambda.maxCoeff() > 0.0 ? lambda.minCoeff() / lambda.maxCoeff() : 0.0;
  eigen.eigenvectors().col(0).cwiseAbs().maxCoeff(&u.weakest);  // eigenvalues ascend
  if (!(u.reciprocal_condition > 0.0)) return u;
  const Eigen::MatrixXd inverse =
      eigen.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eigen.eigenvectors().transpose();
  u.relative = (residual_variance * inverse.diagonal()).cwiseSqrt().cwiseQuotient(norms);
  return u;
}

std::string percent(double share) {
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%.3g %%", share * 100.0);
  return text.data();
}

std::string scientific(double value) {
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%.2e", value);
  return text.data();
}

std::optional<std::string> record_problem(const IdentificationRecord& record) {
  if (!(record.sample_period_s > 0.0) || !std::isfinite(record.sample_period_s))
    return "the sample period must be positive";
  if (record.command_kpa.size() != record.position_mm.size())
    return "the record has " + std::to_string(record.command_kpa.size()) + " commands but " +
           std::to_string(record.position_mm.size()) + " positions";
  if (record.position_mm.size() < kMinSamples)
    return "the record has " + std::to_string(record.position_mm.size()) + " samples (at least " +
           std::to_string(kMinSamples) + " needed)";
  for (std::size_t k = 0; k < record.position_mm.size(); ++k)
    if (!std::isfinite(record.command_kpa[k]) || !std::isfinite(record.position_mm[k]))
      return "sample " + std::to_string(k + 1) + " is not a finite number";
  return std::nullopt;
}

struct Fit {
  RadialModel model;
  double offset_mm = 0.0;
  int evaluations = 0;
  bool converged = false;
};

Fit fit(const Parametrisation& parametrisation, const IdentificationRecord& record, const RadialModel& start,
        double start_offset_mm, const IdentificationOptions& options) {
  OutputError functor{&parametrisation, &record};
  Eigen::NumericalDiff<OutputError> numerical(functor);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<OutputError>, double> solver(numerical);
  solver.parameters.maxfev = options.max_function_evaluations;
  Eigen::VectorXd z = parametrisation.solver_vector(start, start_offset_mm);
  const Eigen::LevenbergMarquardtSpace::Status status = solver.minimize(z);
  Fit f{parametrisation.model(z), Parametrisation::offset(z), static_cast<int>(solver.nfev), false};
  f.converged = status >= Eigen::LevenbergMarquardtSpace::RelativeReductionTooSmall &&
                status <= Eigen::LevenbergMarquardtSpace::CosinusTooSmall;
  return f;
}

// Why the fit is not usable, naming the parameters (empty when it is).
std::string fit_problem(const HcsIdentification& result, std::span<const FittedParameter> free,
                        const Uncertainty& u, const Fit& best, const IdentificationOptions& options) {
  const auto key = [](FittedParameter p) {
    return std::string(kFittedParameterKeys[static_cast<std::size_t>(p)]);
  };
  if (u.reciprocal_condition < options.min_reciprocal_condition) {
    const bool offset = u.weakest == static_cast<Eigen::Index>(free.size());
    return "JᵀJ is near singular (reciprocal condition " + scientific(u.reciprocal_condition) + "): " +
           (offset ? std::string("the sensor offset") : key(free[static_cast<std::size_t>(u.weakest)])) +
           " is not identifiable from this record";
  }
  for (const FittedParameter p : free)
    if (std::abs(std::log(result.estimate(p).value / parameter_value(result.prior, p))) >
        kAtBoundShare * kBoundLog)
      return key(p) + " is at its bound (a quarter or four times the prior model's)";
  std::string unidentifiable;
  for (const FittedParameter p : free) {
    const double share = result.estimate(p).relative_uncertainty;
    if (share <= options.max_relative_uncertainty) continue;
    unidentifiable += (unidentifiable.empty() ? "" : ", ") + key(p) + " (" + percent(share) + ")";
  }
  if (!unidentifiable.empty())
    return "not identifiable from this record (relative uncertainty above " +
           percent(options.max_relative_uncertainty) + "): " + unidentifiable;
  if (!best.converged)
    return "the solver did not converge in " + std::to_string(best.evaluations) + " evaluations";
  return {};
}

}  // namespace

double parameter_value(const RadialModel& model, FittedParameter p) {
  RadialModel copy = model;  // member() is the one map from FittedParameter to the field
  return member(copy, p);
}

IdentificationRecord uniform_record(std::span<const double> t_s, std::span<const double> command_kpa,
                                    std::span<const double> position_mm, double period_s,
                                    std::size_t& filled) {
  IdentificationRecord out;
  out.sample_period_s = period_s;
  filled = 0;
  const std::size_t n = std::min({t_s.size(), command_kpa.size(), position_mm.size()});
  if (n == 0) return out;
  out.command_kpa.push_back(command_kpa[0]);
  out.position_mm.push_back(position_mm[0]);
  std::size_t last = 0;  // the sample the record ends with
  for (std::size_t k = 1; k < n; ++k) {
    const long periods = std::lround((t_s[k] - t_s[last]) / period_s);
    if (periods < 1) continue;
    for (long j = 1; j < periods; ++j) {
      const double share = static_cast<double>(j) / static_cast<double>(periods);
      out.command_kpa.push_back(command_kpa[last]);
      out.position_mm.push_back(position_mm[last] + share * (position_mm[k] - position_mm[last]));
      ++filled;
    }
    out.command_kpa.push_back(command_kpa[k]);
    out.position_mm.push_back(position_mm[k]);
    last = k;
  }
  return out;
}

std::vector<double> simulate_position_mm(const RadialModel& model, double offset_mm, double sample_period_s,
                                         std::span<const double> command_kpa) {
  std::vector<double> y(command_kpa.size());
  if (command_kpa.empty()) return y;
  const Discrete d = discretize(model, sample_period_s);
  // At rest at the first command's equilibrium: k r = A_b p.
  Vector3 x(model.hcs.bellows_area_m2 * 1e6 * command_kpa[0] / model.hcs.stiffness_n_per_m, 0.0,
            command_kpa[0]);
  for (std::size_t k = 0; k < command_kpa.size(); ++k) {
    y[k] = x(0) + offset_mm;
    x = d.phi * x + d.gamma * command_kpa[k];
  }
  return y;
}

HcsIdentification identify_hcs(const IdentificationRecord& record, const RadialModel& prior,
                               const IdentificationOptions& options) {
  HcsIdentification result;
  result.prior = prior;
  result.model = prior;
  result.samples = record.position_mm.size();
  for (std::size_t p = 0; p < kParameterCount; ++p)
    result.estimates[p].value = parameter_value(prior, static_cast<FittedParameter>(p));
  if (const std::optional<std::string> problem = record_problem(record)) {
    result.problem = *problem;
    return result;
  }

  Parametrisation parametrisation{
      prior, {FittedParameter::stiffness, FittedParameter::damping, FittedParameter::regulator_lag}};
  Fit best = fit(parametrisation, record, prior, record.position_mm.front(), options);
  const auto variance = [&](const Fit& f) {
    const auto dof = static_cast<double>(record.position_mm.size() - parametrisation.size());
    return residuals(f.model, f.offset_mm, record).squaredNorm() / dof;
  };

  // Would the mass be identifiable here? Its uncertainty with it free, at this optimum.
  const std::array<FittedParameter, 4> with_mass{FittedParameter::stiffness, FittedParameter::damping,
                                                 FittedParameter::regulator_lag, FittedParameter::mass};
  const Uncertainty mass_check =
      uncertainty(log_jacobian(best.model, best.offset_mm, record, with_mass), variance(best));
  const double mass_uncertainty = mass_check.relative(3);
  if (mass_uncertainty <= options.max_relative_uncertainty &&
      mass_check.reciprocal_condition >= options.min_reciprocal_condition) {
    parametrisation.free.push_back(FittedParameter::mass);
    best = fit(parametrisation, record, best.model, best.offset_mm, options);
  }

  result.model = best.model;
  result.offset_mm = best.offset_mm;
  result.function_evaluations = best.evaluations;
  const Eigen::VectorXd r = residuals(best.model, best.offset_mm, record);
  const Eigen::Map<const Eigen::VectorXd> y(record.position_mm.data(),
                                            static_cast<Eigen::Index>(record.position_mm.size()));
  result.residual_rms_mm = std::sqrt(r.squaredNorm() / static_cast<double>(r.size()));
  const double total = (y.array() - y.mean()).matrix().squaredNorm();
  result.r_squared = total > 0.0 ? 1.0 - r.squaredNorm() / total : 0.0;

  const Uncertainty u =
      uncertainty(log_jacobian(best.model, best.offset_mm, record, parametrisation.free), variance(best));
  for (std::size_t p = 0; p < kParameterCount; ++p)
    result.estimates[p].value = parameter_value(best.model, static_cast<FittedParameter>(p));
  result.estimates[static_cast<std::size_t>(FittedParameter::mass)].relative_uncertainty = mass_uncertainty;
  for (std::size_t i = 0; i < parametrisation.free.size(); ++i) {
    ParameterEstimate& e = result.estimates[static_cast<std::size_t>(parametrisation.free[i])];
    e.fitted = true;
    e.relative_uncertainty = u.relative(static_cast<Eigen::Index>(i));
  }

  result.problem = fit_problem(result, parametrisation.free, u, best, options);
  return result;
}

}  // namespace rispa::control
