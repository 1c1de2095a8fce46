#pragma once
// The Riccati table of one program (a reference to follow), built off the control thread.
//
// Per HCS and per point of a uniform grid over r (the scheduling variable of A(x), B(x): I(r)), the plan
// holds the sampled-data design model (ZOH at the loop period, state [r, r', theta, theta', p] with the
// regulator lag p) and, at every loop sample k of the horizon, the feedback gain K_k and the feed-forward
// u_ff,k of the finite-horizon LQ tracker (the reference enters through the backward recursion of g, i.e.
// with preview):
//
//     u_k = u_ff,k(r) - K_k(r) x_k - d_k        (controller units, interpolated linearly in r)
//
// A non-periodic program (regulation in T, a trajectory, a streamed set-point) of any length is planned in
// chunks of PlanOptions::chunk_samples, built ahead on the plan's own builder thread into a small ring of
// preallocated slots (plan_builder.cpp): memory does not grow with the duration. Chunk [k0, k0 + C) is the
// backward sweep started at k1 = min(k0 + C + L, N) (L: lookahead): from the true terminal (F, F a(N)) when
// k1 = N, else from the stationary (P_ss, P_ss a(k1)); the truncation decays like the closed loop's spectral
// radius^L. After t_f such a plan holds P_ss and the steady feed-forward of the reference's final value. A
// periodic program restarts its horizon every period (see PeriodicTerminal): it is planned whole, over its
// start-up followed by one period, and only that period repeats: the table wraps from t_f back to the end of
// the start-up, not to 0. The conventional SDRE entries (P_ss gain, present-value feed-forward) are in the
// same plan.
//
// The control thread is the ring's single consumer: ready(sample) says whether the builder got there, and
// passing a chunk hands its slot back to the builder (atomics only: no lock, no allocation). A program switch
// is a swap of the plan object between two ticks (Controller keeps the estimator state across the swap).

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "rispa/control/controller_config.hpp"
#include "rispa/control/design_model.hpp"
#include "rispa/control/estimator.hpp"
#include "rispa/model/hcs_parameters.hpp"

namespace rispa::model {
struct RingParameters;
class Reference;
class ReferenceStream;
}  // namespace rispa::model

namespace rispa::control {

struct PlanBuilder;

// Gains of one tick for one HCS (controller units).
struct TickGains {
  GainRow k = GainRow::Zero();  // kPa per state unit
  double u_ff_kpa = 0.0;        // feed-forward
};

// Online reference solution (no table): the gain of the sampled-data finite-horizon problem at state (r,
// theta') with `steps_to_go` samples left (<= 0: infinite horizon, P_ss), via the closed form of DiscreteDre.
// Allocation-free but slow (expm, DARE, Stein): the table is tested and benchmarked against it. Returns false
// on a numerical error.
bool online_gain(const model::HcsParameters& hcs, const ControllerConfig& config, double r_m,
                 double theta_dot_rad_s, int steps_to_go, GainRow& gain) noexcept;

// How a non-periodic plan is built ahead.
struct PlanOptions {
  std::int64_t chunk_samples = 500;      // C: 10 s at 50 Hz
  std::int64_t lookahead_samples = 500;  // L: 10 s; the gains have converged within about 2 s
  int ring_slots = 4;                    // the chunk in use and up to ring_slots - 1 built ahead
  // Called on the builder thread, once, when the reference cannot be read further (a trajectory file changed
  // in place): one line naming the file, the line and the problem. The plan then reports input_failed().
  std::function<void(const std::string&)> on_input_error;
  // Tests: the builder thread waits this long before each chunk (a builder made slow).
  std::chrono::microseconds builder_delay{0};
};

class ProgramPlan;
struct PlanResult {
  std::shared_ptr<const ProgramPlan> plan;  // null on error
  std::string error;                        // one line naming the problem
};

class ProgramPlan {
 public:
  // A periodic plan's table holds start-up plus one period; two feed-forward entries and a gain per sample
  // and cell (cell = HCS x grid point), and the build's work arrays, about 90 bytes per entry. Larger ones
  // are refused before anything is allocated: 100,000 samples for the shipped 5 HCS x 9 grid points (2000 s
  // at 50 Hz).
  static constexpr std::int64_t kMaxTableEntries = 4'500'000;
  // The samples a periodic reference's table holds (start-up plus one period); 0 for a non-periodic one,
  // planned in chunks of bounded size whatever its duration.
  [[nodiscard]] static std::int64_t table_samples_for(const ControllerConfig& config,
                                                      const model::Reference& reference) noexcept;
  // The most samples a table of `hcs_count` HCS may have within kMaxTableEntries.
  [[nodiscard]] static std::int64_t max_samples(std::size_t hcs_count, int grid_points) noexcept;

  // May allocate and take milliseconds: call it off the control thread. `model` is the controller's model of
  // the ring (one HcsParameters per HCS, as many as the reference's hcs_count()). Built whole before it
  // returns, no thread: for tests and tools, whose reference need not outlive the plan.
  static PlanResult build(const model::RingParameters& model, const ControllerConfig& config,
                          const model::Reference& reference);
  static PlanResult build(const std::vector<model::HcsParameters>& hcs, const ControllerConfig& config,
                          const model::Reference& reference, const PlanOptions& options = {});
  // Built ahead: the first chunk before it returns, the rest on the plan's builder thread, which keeps
  // `reference` (the daemon's programs; a periodic reference is planned whole as above).
  static PlanResult build(const model::RingParameters& model, const ControllerConfig& config,
                          std::shared_ptr<const model::Reference> reference, const PlanOptions& options = {});
  // The same from a stream (a trajectory file read as the builder needs it).
  static PlanResult build(const model::RingParameters& model, const ControllerConfig& config,
                          std::unique_ptr<model::ReferenceStream> reference, const PlanOptions& options = {});
  ~ProgramPlan();  // stops the builder thread (not on the control thread)
  ProgramPlan(const ProgramPlan&) = delete;
  ProgramPlan& operator=(const ProgramPlan&) = delete;
  ProgramPlan(ProgramPlan&&) = delete;
  ProgramPlan& operator=(ProgramPlan&&) = delete;

  [[nodiscard]] std::size_t hcs_count() const noexcept { return hcs_.size(); }
  [[nodiscard]] const ControllerConfig& config() const noexcept { return config_; }
  [[nodiscard]] double sample_period_s() const noexcept { return config_.sample_period_s; }
  [[nodiscard]] bool periodic() const noexcept { return periodic_; }
  // t_f of the horizon (start-up + one period for a periodic program) and its sample count.
  [[nodiscard]] double horizon_s() const noexcept {
    return static_cast<double>(samples_) * sample_period_s();
  }
  [[nodiscard]] std::int64_t horizon_samples() const noexcept { return samples_; }
  // Periodic programs: the first sample of the repeating period (0 without a start-up).
  [[nodiscard]] std::int64_t wrap_start_samples() const noexcept { return wrap_start_; }
  [[nodiscard]] const model::HcsParameters& hcs(std::size_t i) const noexcept { return hcs_[i]; }
  [[nodiscard]] int grid_points() const noexcept { return config_.grid_points; }
  [[nodiscard]] double grid_r_mm(int grid_index) const noexcept {
    return control::grid_r_mm(config_, grid_index);
  }
  [[nodiscard]] const EstimatorModel& estimator() const noexcept { return estimator_; }

  // round(t / dt): the sample of program time t.
  [[nodiscard]] std::int64_t sample_at(double t_s) const noexcept;
  // Whether gains() can answer for `sample`; hands the slots of the chunks before it back to the builder, so
  // the samples (since the program started) must not decrease from call to call. Control thread only (the
  // consumer).
  [[nodiscard]] bool ready(std::int64_t sample) const noexcept;
  // The builder stopped because its input failed (on_input_error was told why): what is not built never will
  // be.
  [[nodiscard]] bool input_failed() const noexcept { return input_failed_.load(std::memory_order_acquire); }

  // Table lookup, allocation-free, for a sample ready() said yes to. `sample` = round(t / dt) since the
  // program started; r in mm. Outside [0, t_f): periodic programs wrap (the horizon restarts), others hold
  // the P_ss entry of the final reference. Returns false (and zero gains) for a sample not built yet or
  // handed back.
  bool gains(std::size_t hcs, std::int64_t sample, double r_mm, ControlMode mode,
             TickGains& out) const noexcept;

  // The reference position the tracker was designed with at a sample, and the reference as sampled (mm; NaN
  // for a sample not in the ring). They differ for a regulation in T, which is planned straight to its
  // targets.
  [[nodiscard]] double reference_r_mm(std::size_t hcs, std::int64_t sample) const noexcept;
  [[nodiscard]] double sampled_reference_mm(std::size_t hcs, std::int64_t sample) const noexcept;

  // Wall time the build took until it returned (s), for the benchmark.
  [[nodiscard]] double build_time_s() const noexcept { return build_time_s_; }

  // The entries of consecutive samples [first, first + count) for every cell (plan_builder.cpp fills them).
  struct Chunk {
    std::int64_t first = 0;
    std::int64_t count = 0;
    std::int64_t capacity = 0;
    std::vector<double> fh_uff;          // [cell][capacity]
    std::vector<GainRow> fh_k;           // [cell][capacity]
    std::vector<double> sdre_uff;        // [cell][capacity]
    std::vector<double> ref_r_mm;        // [hcs][capacity] (designed)
    std::vector<double> ref_sampled_mm;  // [hcs][capacity]
    void allocate(std::size_t cells, std::size_t hcs, std::int64_t samples);
  };

 private:
  ProgramPlan() = default;
  friend struct PlanFactory;
  struct Slot {
    Chunk chunk;
    std::atomic<std::int64_t> index{-1};  // the chunk it holds (published after it is filled), -1: none
  };
  // The slot holding table sample k (wrapped for a periodic plan), null when it is not there.
  [[nodiscard]] const Chunk* chunk_of(std::int64_t k) const noexcept;
  [[nodiscard]] std::int64_t table_index(std::int64_t sample, bool& hold) const noexcept;
  [[nodiscard]] std::size_t cell(std::size_t hcs, int grid) const noexcept {
    return hcs * static_cast<std::size_t>(config_.grid_points) + static_cast<std::size_t>(grid);
  }
  void grid_gains(const Chunk* chunk, std::int64_t k, bool hold, std::size_t cell, ControlMode mode,
                  TickGains& out) const noexcept;
  void run_builder() noexcept;  // the builder thread

  std::vector<model::HcsParameters> hcs_;
  ControllerConfig config_;
  PlanOptions options_;
  bool periodic_ = false;
  std::int64_t samples_ = 0;     // N: samples of the horizon
  std::int64_t wrap_start_ = 0;  // W: a periodic table repeats [W, N)
  std::int64_t chunk_samples_ = 1;
  std::vector<GainRow> k_ss_;        // [cell]
  std::vector<double> hold_uff_;     // [cell] after t_f (P_ss, final reference)
  std::vector<double> hold_ref_mm_;  // [hcs] the final reference
  EstimatorModel estimator_;
  // A Slot holds atomics, so it cannot move: an array of a size fixed at build, not a std::vector.
  std::unique_ptr<Slot[]> slots_;  // NOLINT(cppcoreguidelines-avoid-c-arrays,modernize-avoid-c-arrays)
  std::size_t slot_count_ = 0;
  mutable std::atomic<std::int64_t> consumer_chunk_{0};  // the chunk the control thread is in
  std::atomic<bool> stop_{false};
  std::atomic<bool> input_failed_{false};
  std::atomic<bool> final_ready_{false};  // hold_uff_ and hold_ref_mm_ are written (the last chunk is built)
  std::unique_ptr<PlanBuilder> builder_;
  std::thread builder_thread_;
  double build_time_s_ = 0.0;
};

}  // namespace rispa::control
