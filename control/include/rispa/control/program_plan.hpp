#pragma once
// The Riccati table of one program (a reference to follow), built off the control thread.
//
// Per HCS and per point of a uniform grid over r (the scheduling variable of A(x), B(x): I(r)), the plan holds the
// sampled-data design model (ZOH at the loop period, state [r, r', theta, theta', p] with the regulator lag p) and,
// at every loop sample k of the horizon, the feedback gain K_k and the feed-forward u_ff,k of the finite-horizon LQ
// tracker (the reference enters through the backward recursion of g, i.e. with preview over the whole horizon):
//
//     u_k = u_ff,k(r) - K_k(r) x_k - d_k        (controller units, interpolated linearly in r)
//
// After t_f: a non-periodic program (regulation in T, a trajectory) holds P_ss and the steady feed-forward of the
// reference's final value; a periodic program restarts its horizon every period (see PeriodicTerminal). A periodic
// reference with a start-up (a wave that rests, then ramps in) is planned over the start-up followed by one period,
// and only that period repeats: the table wraps from t_f back to the end of the start-up, not to 0.
// The conventional SDRE entries (P_ss gain, present-value feed-forward) are in the same plan.
//
// A plan is immutable once built: the control thread reads it through a const reference, and a program switch is a
// swap of the plan object between two ticks (Controller keeps the estimator state across the swap).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rispa/control/controller_config.hpp"
#include "rispa/model/hcs_parameters.hpp"

namespace rispa::model {
struct RingParameters;
class Reference;
}  // namespace rispa::model

namespace rispa::control {

inline constexpr int kDesignStates = 5;     // [r mm, r' mm/s, theta rad, theta' rad/s, p kPa]
inline constexpr int kEstimatorStates = 6;  // design states + input disturbance d (kPa)
using DesignVector = Eigen::Matrix<double, kDesignStates, 1>;
using DesignMatrix = Eigen::Matrix<double, kDesignStates, kDesignStates>;
using GainRow = Eigen::Matrix<double, 1, kDesignStates>;
using EstimatorVector = Eigen::Matrix<double, kEstimatorStates, 1>;
using EstimatorMatrix = Eigen::Matrix<double, kEstimatorStates, kEstimatorStates>;

// Gains of one tick for one HCS (controller units).
struct TickGains {
  GainRow k = GainRow::Zero();  // kPa per state unit
  double u_ff_kpa = 0.0;        // feed-forward
};

// The design model of one HCS in controller units (continuous time), with the lag state when lag_s > 0
// (otherwise the 5th state is an unused pure integrator-free placeholder: p follows u instantly).
struct DesignModel {
  DesignMatrix a = DesignMatrix::Zero();
  DesignVector b = DesignVector::Zero();
};
DesignModel design_model(const model::HcsParameters& hcs, double r_m, double theta_dot_rad_s, double lag_s);

// Online reference solution (no table): the gain of the sampled-data finite-horizon problem at state (r, theta')
// with `steps_to_go` samples left (<= 0: infinite horizon, P_ss), via the closed form of DiscreteDre. Allocation-free
// but slow (expm, DARE, Stein): the table is tested and benchmarked against it. Returns false on a numerical error.
bool online_gain(const model::HcsParameters& hcs, const ControllerConfig& config, double r_m, double theta_dot_rad_s,
                 int steps_to_go, GainRow& gain) noexcept;

class ProgramPlan;
struct PlanResult {
  std::shared_ptr<const ProgramPlan> plan;  // null on error
  std::string error;                        // one line naming the problem
};

class ProgramPlan {
 public:
  // May allocate and take milliseconds: call it off the control thread. `model` is the controller's model of the
  // ring (one HcsParameters per HCS, as many as reference.hcs_count()). Programs longer than kMaxProgramS are
  // planned up to kMaxProgramS and then held.
  static constexpr double kMaxProgramS = 1800.0;
  // The table holds two feed-forward entries per sample and cell (cell = HCS x grid point); with the work
  // arrays of the build, a plan peaks at about 25 bytes per entry while it is built. Larger plans are refused
  // before anything is allocated: 100,000 samples for the shipped 5 HCS x 9 grid points (2000 s at 50 Hz,
  // more than any program of kMaxProgramS), about 110 MB.
  static constexpr std::int64_t kMaxTableEntries = 4'500'000;
  // The horizon's sample count build() plans for `reference` (start-up plus one period for a periodic
  // reference, else its duration or config.horizon_s, at most kMaxProgramS); 0 for a periodic reference whose
  // start-up plus one period exceeds kMaxProgramS.
  [[nodiscard]] static std::int64_t horizon_samples_for(const ControllerConfig& config,
                                                        const model::Reference& reference) noexcept;
  // The most samples a plan of `hcs_count` HCS may have within kMaxTableEntries.
  [[nodiscard]] static std::int64_t max_samples(std::size_t hcs_count, int grid_points) noexcept;
  static PlanResult build(const model::RingParameters& model, const ControllerConfig& config,
                          const model::Reference& reference);
  // The same from explicit per-HCS parameters (tests, tools).
  static PlanResult build(const std::vector<model::HcsParameters>& hcs, const ControllerConfig& config,
                          const model::Reference& reference);

  [[nodiscard]] std::size_t hcs_count() const noexcept { return hcs_.size(); }
  [[nodiscard]] const ControllerConfig& config() const noexcept { return config_; }
  [[nodiscard]] double sample_period_s() const noexcept { return config_.sample_period_s; }
  [[nodiscard]] bool periodic() const noexcept { return periodic_; }
  // t_f of the horizon (start-up + one period for a periodic program) and its sample count.
  [[nodiscard]] double horizon_s() const noexcept { return static_cast<double>(samples_) * sample_period_s(); }
  [[nodiscard]] std::int64_t horizon_samples() const noexcept { return samples_; }
  // Periodic programs: the first sample of the repeating period (0 without a start-up).
  [[nodiscard]] std::int64_t wrap_start_samples() const noexcept { return wrap_start_; }
  [[nodiscard]] const model::HcsParameters& hcs(std::size_t i) const noexcept { return hcs_[i]; }

  // Table lookup, allocation-free. `sample` = round(t / dt) since the program started; r in mm.
  // Outside [0, t_f): periodic programs wrap (the horizon restarts), others hold the P_ss entry of the final
  // reference.
  void gains(std::size_t hcs, std::int64_t sample, double r_mm, ControlMode mode, TickGains& out) const noexcept;
  // The same at an exact grid point (tests).
  void grid_gains(std::size_t hcs, std::int64_t sample, int grid_index, ControlMode mode, TickGains& out) const noexcept;
  [[nodiscard]] double grid_r_mm(int grid_index) const noexcept;
  [[nodiscard]] int grid_points() const noexcept { return config_.grid_points; }

  // Estimator model (ZOH, controller units) interpolated at r (mm): x+ = phi x + gamma u.
  void estimator_model(std::size_t hcs, double r_mm, EstimatorMatrix& phi, EstimatorVector& gamma) const noexcept;
  [[nodiscard]] const EstimatorMatrix& estimator_process_noise() const noexcept { return kf_q_; }
  [[nodiscard]] double estimator_sensor_variance_mm2() const noexcept { return kf_r_; }

  // The reference position and input the tracker was designed with, at a sample (controller units; tests, logs).
  [[nodiscard]] double reference_r_mm(std::size_t hcs, std::int64_t sample) const noexcept;
  [[nodiscard]] double reference_u_kpa(std::size_t hcs, std::int64_t sample) const noexcept;

  // Wall time the build took (s), for the benchmark.
  [[nodiscard]] double build_time_s() const noexcept { return build_time_s_; }

 private:
  ProgramPlan() = default;
  friend struct PlanBuilder;
  [[nodiscard]] std::int64_t table_index(std::int64_t sample, bool& hold) const noexcept;
  [[nodiscard]] std::size_t cell(std::size_t hcs, int grid) const noexcept {
    return hcs * static_cast<std::size_t>(config_.grid_points) + static_cast<std::size_t>(grid);
  }

  std::vector<model::HcsParameters> hcs_;
  ControllerConfig config_;
  bool periodic_ = false;
  std::int64_t samples_ = 0;     // N: samples of the horizon
  std::int64_t wrap_start_ = 0;  // W: a periodic table repeats [W, N)
  std::int64_t gain_start_ = 0;  // FH gains stored for samples [gain_start_, N); before, K = K[gain_start_]
  // Per cell = (hcs, grid point):
  std::vector<double> fh_uff_;        // [cell][N]
  std::vector<GainRow> fh_k_;         // [cell][N - gain_start_]
  std::vector<double> sdre_uff_;      // [cell][N]
  std::vector<GainRow> k_ss_;         // [cell]
  std::vector<double> hold_uff_;      // [cell] after t_f (P_ss, final reference)
  std::vector<EstimatorMatrix> kf_phi_;  // [cell]
  std::vector<EstimatorVector> kf_gamma_;
  EstimatorMatrix kf_q_ = EstimatorMatrix::Zero();
  double kf_r_ = 0.01;
  std::vector<double> ref_r_mm_, ref_u_kpa_;  // [hcs][N + 1]
  double build_time_s_ = 0.0;
};

}  // namespace rispa::control
