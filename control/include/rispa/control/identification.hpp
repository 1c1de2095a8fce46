#pragma once
// Identification of one HCS's radial model from an open-loop record (README.md, "Identifying the
// model"): bounded nonlinear least squares on the simulation error (output error) of
//     m r'' + c r' + k r = A_b p,     tau p' + p = u      (r measured, u the pressure command)
// sampled exactly (zero-order hold of u over each period). Free: k, c, tau and a sensor offset; the mass is
// free only when the record can tell it (at 50 Hz it cannot: m/c ~ 0.2 ms, see identify_hcs()); A_b is the
// model's (only the ratios k/A_b, c/A_b, m/A_b are observable: the model keeps its bellows area).
//
// Solver: Eigen's unsupported Levenberg–Marquardt (MINPACK's lmdif, forward-difference Jacobian).
// Bounds: every physical parameter p is log-parametrised through a tanh, ln p = ln p_prior + L tanh(z / L)
// with L = ln 4, so p stays within [p_prior / 4, 4 p_prior] smoothly (no clamping, no flat regions); a
// result within 1 % of a bound is reported as a failure ("at its bound").

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rispa/model/hcs_parameters.hpp"

namespace rispa::control {

// What identify_hcs() fits: the HCS's parameters and its regulator lag.
struct RadialModel {
  model::HcsParameters hcs;
  double regulator_lag_s = 0.05;
};

// The record of one HCS at a uniform period: command_kpa[k] is held over [t_k, t_k + period), position_mm[k]
// is measured at t_k. The record starts at rest at the equilibrium of its first command.
struct IdentificationRecord {
  double sample_period_s = 0.02;
  std::vector<double> command_kpa;
  std::vector<double> position_mm;
};

// A record sampled at program times `t_s` (increasing) put on the uniform grid of `period_s` that the fit
// needs: a real-time loop that missed a period leaves a gap of two periods or more, where the command is the
// one before the gap (the valve node held it) and the position is interpolated linearly; a sample less than
// half a period after the previous one is left out. `filled` counts the periods filled in.
[[nodiscard]] IdentificationRecord uniform_record(std::span<const double> t_s,
                                                  std::span<const double> command_kpa,
                                                  std::span<const double> position_mm, double period_s,
                                                  std::size_t& filled);

// The model's response to the record's commands (mm, one per sample), plus a sensor offset.
[[nodiscard]] std::vector<double> simulate_position_mm(const RadialModel& model, double offset_mm,
                                                       double sample_period_s,
                                                       std::span<const double> command_kpa);

enum class FittedParameter : std::size_t { stiffness, damping, mass, regulator_lag, count };
inline constexpr std::array<std::string_view, 4> kFittedParameterKeys{
    "stiffness_n_per_m", "damping_n_s_per_m", "mass_kg", "regulator_lag_s"};
// A FittedParameter's value in a model.
[[nodiscard]] double parameter_value(const RadialModel& model, FittedParameter p);

struct ParameterEstimate {
  double value = 0.0;
  double relative_uncertainty = 0.0;  // 1 σ from σ² (JᵀJ)⁻¹ at the optimum, relative to the value
  bool fitted = false;                // false: kept from the prior model (the record cannot tell it)
};

struct IdentificationOptions {
  // A fitted parameter is identifiable when its relative 1 σ uncertainty is at most this.
  double max_relative_uncertainty = 0.02;
  // JᵀJ (columns scaled to unit norm) is near singular below this reciprocal condition number.
  double min_reciprocal_condition = 1e-10;
  int max_function_evaluations = 400;
};

struct HcsIdentification {
  // Empty when the fit is usable; else why not, naming the parameter ("damping_n_s_per_m is not
  // identifiable: relative uncertainty 12 % > 2 %").
  std::string problem;
  RadialModel prior;                             // the model the fit started from
  RadialModel model;                             // the prior with the fitted parameters replaced
  std::array<ParameterEstimate, 4> estimates{};  // by FittedParameter
  double offset_mm = 0.0;                        // fitted sensor offset
  double residual_rms_mm = 0.0;
  double r_squared = 0.0;
  std::size_t samples = 0;
  int function_evaluations = 0;

  [[nodiscard]] bool ok() const noexcept { return problem.empty(); }
  [[nodiscard]] const ParameterEstimate& estimate(FittedParameter p) const noexcept {
    return estimates[static_cast<std::size_t>(p)];
  }
};

// Fits k, c, tau and the offset from `prior`; then checks whether the mass is identifiable at that optimum
// (its uncertainty were it free) and refits with it free if so. Any fitted parameter above the uncertainty
// threshold, a near-singular JᵀJ, a parameter at its bound or a solver failure is reported in `problem`.
[[nodiscard]] HcsIdentification identify_hcs(const IdentificationRecord& record, const RadialModel& prior,
                                             const IdentificationOptions& options = {});

}  // namespace rispa::control
