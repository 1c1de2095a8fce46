#pragma once
// Configuration of the FH-SDRE controller, its Riccati table and its estimator.
// Weights are in controller units (mm, mm/s, rad, rad/s, kPa); everything else is SI, as the names say.

#include <optional>
#include <string>

namespace rispa::config {
class SectionReader;
}

namespace rispa::control {

enum class ControlMode {
  fh_sdre,  // finite-horizon SDRE: time-varying gains to t_f, preview feed-forward over the horizon
  sdre,     // conventional infinite-horizon SDRE on the same weights (P_ss, present reference only)
};

// What a periodic program uses as terminal condition when its horizon (one period) restarts.
enum class PeriodicTerminal {
  cost_to_go,  // (P, g) at the end of a period = the start of the next one (periodic solution; seamless
               // restart)
  weight_f,    // P(t_f) = F, g(t_f) = F a(t_f) at every period end (a plain restart of the finite horizon)
};

struct ControllerConfig {
  ControlMode mode = ControlMode::fh_sdre;

  // Running cost (x - x_ref)^T Q (x - x_ref) + r (u - u_ref)^2 in controller units.
  double q_r = 1.0;       // 1/mm^2
  double q_v = 1e-6;      // 1/(mm/s)^2
  double q_theta = 1e-3;  // 1/rad^2
  double q_omega = 1e-3;  // 1/(rad/s)^2
  double r = 0.02;        // 1/kPa^2
  // Command-rate weight: + r_rate (p_{k+1} - p_k)^2, the regulator pressure's change over one period (kPa),
  // i.e. a weight on the valve's flow. Through the lag p_{k+1} - p_k = (1 - e^{-dt/lag}) (u_k - p_k): a cost
  // on how far each command jumps from the pressure already there (lag 0: on u_k - u_{k-1}). 0: none.
  double r_rate = 0.5;  // 1/kPa^2 (control/README.md: the trade-off table)
  // Terminal cost at t_f: F = diag(f, f_v, q_theta, q_omega, 0).
  double f = 100.0;   // 1/mm^2 (control/README.md, "Terminal weight": measured)
  double f_v = 1e-3;  // 1/(mm/s)^2

  // Horizon t_f for programs that do not define one (a regulation program uses its prescribed time T,
  // a periodic program its period, a trajectory its duration).
  double horizon_s = 3.0;
  double sample_period_s = 0.02;  // loop period (50 Hz)
  // The regulator lag of the design model is the model's, per HCS: [model] / [[model.hcs]] regulator_lag_s.
  PeriodicTerminal periodic_terminal = PeriodicTerminal::cost_to_go;
  bool preview = true;  // feed-forward g from the reference over the whole horizon
  // Periodic programs whose model inversion needs pressures outside [pressure_min, pressure_max]: track the
  // bounded least-squares optimal feasible motion of the design model instead (computed when the plan is
  // built).
  bool saturation_aware = true;

  // Scheduling grid of the Riccati table over r (m), uniform.
  double grid_r_min_m = 0.0;
  double grid_r_max_m = 0.020;
  int grid_points = 9;

  // Kalman filter on the SDC model, per HCS, state [r, r', theta, theta', p, d] (d: input-pressure
  // disturbance).
  double kf_sensor_noise_m = 0.05e-3;      // measurement noise std of r
  double kf_position_noise_m = 0.02e-3;    // process noise std on r per sample
  double kf_velocity_noise_m_s = 2e-3;     // process noise std on r' per sample
  double kf_pressure_noise_pa = 200.0;     // process noise std on the regulator pressure per sample
  double kf_disturbance_walk_pa = 1000.0;  // random-walk std of d per sample (0: no disturbance state)

  // Command limits (saturation of the controller's own output).
  double pressure_min_pa = 0.0;
  double pressure_max_pa = 50e3;

  bool operator==(const ControllerConfig&) const = default;
};

// Empty when the configuration is usable; otherwise "key: what is wrong".
std::optional<std::string> validate(const ControllerConfig& config);

// Reads the keys above (names as the members; mode = "fh_sdre" | "sdre", periodic_terminal = "cost_to_go" |
// "weight_f") from one section, defaults for absent keys, then rejects unknown keys. Errors are ConfigErrors
// naming file, line and key.
ControllerConfig load_controller_config(config::SectionReader& section);

}  // namespace rispa::control
