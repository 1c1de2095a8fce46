#pragma once
// Closed-loop simulation harness: Controller (Kalman filter + FH-SDRE/SDRE from a ProgramPlan) against
// model/'s SimulatedPlant at the loop period with zero-order hold. The plant adds what the controller does
// not know: its own parameters (pass a mismatched ring), the regulator lag, DAC quantisation and clamping,
// sensor noise and quantisation (the measured r is the sensor curve's inverse of the noisy counts). The
// controller saturates its commands to [pressure_min_pa, pressure_max_pa].

#include <cstddef>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "rispa/control/controller.hpp"
#include "rispa/control/controller_config.hpp"
#include "rispa/control/program_plan.hpp"
#include "rispa/model/reference.hpp"
#include "rispa/model/ring_parameters.hpp"

namespace rispa::control {

struct ClosedLoopOptions {
  double duration_s = 10.0;
  double metrics_from_s = 0.0;  // RMSE over [metrics_from_s, duration_s] (e.g. after the first period)
  double band_m = 0.3e-3;       // "within" band of time_to_band_s
  double terminal_time_s =
      std::numeric_limits<double>::quiet_NaN();  // when terminal errors are taken (NaN: end)
  bool keep_log = true;
};

// Per-sample logs, flattened [sample * hcs_count + i], SI.
struct ClosedLoopLog {
  std::size_t hcs_count = 0;
  std::vector<double> t_s;
  std::vector<double> reference_m, true_r_m, true_r_dot_m_s, estimate_r_m, estimate_r_dot_m_s, command_pa,
      bellows_pressure_pa, disturbance_estimate_pa;
};

struct ClosedLoopMetrics {
  std::vector<double> rmse_m;            // per HCS, true r against the reference, after metrics_from_s
  double mean_rmse_m = 0.0;              // averaged over the HCS
  std::vector<double> terminal_error_m;  // |r(T) - z(T)| (true state) at terminal_time_s
  std::vector<double> terminal_velocity_m_s;
  std::vector<double> time_to_band_s;    // first time from which |r - z_final| stays within band (inf: never)
  std::vector<double> final_offset_m;    // r - z at the end
  std::vector<double> control_norm_kpa;  // Euclidean norm of the command sequence, kPa
  // Total variation of the command, sum |u_k - u_{k-1}| over the samples after metrics_from_s, kPa (both as
  // scripts/rispa_metrics.py defines them).
  std::vector<double> command_variation_kpa;
  double max_terminal_error_m = 0.0, max_terminal_velocity_m_s = 0.0, max_time_to_band_s = 0.0;
  double mean_control_norm_kpa = 0.0;
  std::size_t failed_ticks = 0;  // update() returned an error
};

struct ClosedLoopResult {
  std::string error;  // plan build failure; empty on success
  ClosedLoopLog log;
  ClosedLoopMetrics metrics;
  double plan_build_s = 0.0;
};

// Builds the plan from the controller's model, runs, measures.
ClosedLoopResult run_closed_loop(const model::RingParameters& controller_model,
                                 const model::RingParameters& plant, const model::PlantRealism& realism,
                                 const ControllerConfig& config, const model::Reference& reference,
                                 const ClosedLoopOptions& options);
// With a prebuilt plan (its config's mode and limits apply).
ClosedLoopResult run_closed_loop(const ProgramPlan& plan, const model::RingParameters& plant,
                                 const model::PlantRealism& realism, const model::Reference& reference,
                                 const ClosedLoopOptions& options);

// A ring with every HCS parameter scaled: the "10 % off" plant of the closed-loop tests (k, A_b, e up by
// `fraction`; c, m, k_t, c_t down by it), alternating sign per HCS so that no two neighbours are the same.
model::RingParameters mismatched_ring(const model::RingParameters& nominal, double fraction);

}  // namespace rispa::control
