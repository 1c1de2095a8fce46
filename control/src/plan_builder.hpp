#pragma once
// Inside the plan: the design pieces the builder sweeps with (plan_design.cpp), the feasible reference of a
// periodic program (bounded_reference.cpp) and the builder itself (plan_builder.cpp). Not installed.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "rispa/control/program_plan.hpp"
#include "rispa/model/reference.hpp"
#include "rispa/model/reference_stream.hpp"

namespace rispa::control {

// e^{-dt/lag}: the lag state's decay over one period (lag: the HCS's regulator_lag_s).
double lag_factor(const ControllerConfig& c, double lag_s);

// The command-rate weight folded into a standard tracker. With rho = r_rate (1 - alpha)^2 the running cost
// r (u - b)^2 + rho (u - p)^2 equals, for u = u' + sigma p with sigma = rho / R and R = r + rho,
//   R (u' - (r / R) b)^2 + (r rho / R) (p - b)^2:
// a tracker on A + sigma B e_p^T with Q + (r rho / R) e_p e_p^T, input weight R, reference p -> b and b -> (r
// / R) b, whose law u = u_ff - K' x + sigma p has the gain K' - sigma e_p. r_rate = 0 leaves everything as it
// was.
struct RateForm {
  double input_weight = 0.0;  // R
  double sigma = 0.0;         // rho / R
  double p_weight = 0.0;      // r rho / R
};
RateForm rate_form(const ControllerConfig& c, double lag_s);
// The law's gain (on the physical state) from the tracker's.
GainRow law_gain(const GainRow& design_gain, const RateForm& form);

DesignMatrix weight_q(const ControllerConfig& c, double lag_s);  // with the rate form's p weight
DesignMatrix weight_f(const ControllerConfig& c);

// The design model sampled at the loop period (ZOH).
struct Discrete {
  DesignMatrix a;
  DesignVector b;
};
Discrete discretise(const model::HcsParameters& hcs, double r_m, double theta_dot, const ControllerConfig& c);
// The same in the rate form (A + sigma B e_p^T): what the tracker's recursions run on.
Discrete design_discrete(const model::HcsParameters& hcs, double r_m, double theta_dot,
                         const ControllerConfig& c);

// Reference state a = [z, z', theta_ss(p_ref), 0, p_ref] and input b (controller units) from model inversion.
struct RefPoint {
  DesignVector a = DesignVector::Zero();
  double b = 0.0;
  double z_mm = 0.0;
  double clip_kpa = 0.0;  // how far the inversion's input was outside the limits
};
// (a, b) in the rate form (no change when r_rate = 0).
void to_rate_form(const RateForm& form, RefPoint& point);

// One cell (HCS x grid point): its sampled model (rate form, with its HCS's regulator lag) and stationary
// solution (k_ss: the tracker's gain).
struct CellModel {
  RateForm form;
  DesignMatrix q;  // weight_q at its HCS's lag
  Discrete d;
  DesignMatrix p_ss;
  GainRow k_ss;
};

// Periodic programs whose inversion asks for pressures outside the limits: replaces refs[W..N] of HCS `i` by
// the best feasible periodic motion (bounded least squares on the design model), reusing a solution already
// found for an identical HCS whose wave is the same one shifted in time (a travelling wave).
class FeasibleReferences {
 public:
  void apply(std::size_t i, const std::vector<model::HcsParameters>& hcs, const ControllerConfig& c,
             std::vector<RefPoint>& refs, std::size_t wrap_start);

 private:
  struct Solved {
    std::size_t hcs;
    std::vector<double> z, u;
    std::vector<DesignVector> x;
  };
  [[nodiscard]] bool reuse(std::size_t i, const std::vector<model::HcsParameters>& hcs,
                           const std::vector<double>& z, std::vector<double>& u,
                           std::vector<DesignVector>& x) const;
  std::vector<Solved> solved_;
};

// What the plan is built from: a Reference (random access; kept alive by `owner` when the builder thread
// samples it) or a stream read forward.
struct PlanInput {
  std::shared_ptr<const model::Reference> owner;
  const model::Reference* reference = nullptr;
  std::unique_ptr<model::ReferenceStream> stream;
  [[nodiscard]] std::size_t hcs_count() const noexcept;
  [[nodiscard]] double duration_s() const noexcept;
  [[nodiscard]] double period_s() const noexcept {
    return reference != nullptr ? reference->period_s() : 0.0;
  }
  [[nodiscard]] double periodic_from_s() const noexcept {
    return reference != nullptr ? reference->periodic_from_s() : 0.0;
  }
  void sample(double t_s, std::span<model::ReferenceSample> out);
};

// The samples a plan covers: [0, N), a periodic one repeating [W, N) (samples = 0: not plannable).
struct Horizon {
  bool periodic = false;
  std::int64_t wrap_start = 0;  // W
  std::int64_t samples = 0;     // N
};
Horizon horizon_of(const ControllerConfig& c, double duration_s, double period_s,
                   double periodic_from_s) noexcept;

struct PlanBuilder {
  PlanBuilder(std::vector<model::HcsParameters> hcs, const ControllerConfig& c, PlanInput input,
              Horizon horizon, const PlanOptions& options);
  // The stationary solution of every cell; an error names the HCS and grid point.
  std::optional<std::string> prepare();
  [[nodiscard]] const std::vector<CellModel>& cells() const noexcept { return cells_; }

  // A periodic plan's whole table [0, N) into `out`, and the hold entries.
  void fill_periodic(ProgramPlan::Chunk& out, std::vector<double>& hold_uff,
                     std::vector<double>& hold_ref_mm);
  // Chunk [first, first + count) of a non-periodic plan; the hold entries when it reaches N. Samples the
  // input forward (throws what the input throws).
  void fill_chunk(std::int64_t first, std::int64_t count, std::int64_t lookahead, ProgramPlan::Chunk& out,
                  std::vector<double>& hold_uff, std::vector<double>& hold_ref_mm);

 private:
  void sample_through(std::int64_t last);  // the window reaches sample `last`
  void forget_before(std::int64_t first);
  [[nodiscard]] const model::ReferenceSample& planned(std::int64_t k, std::size_t i) const noexcept;
  [[nodiscard]] RefPoint ref_point(std::size_t i, std::int64_t k) const noexcept;
  void points(std::size_t i, std::int64_t first,
              std::int64_t last);        // refs_[k - first] for k in [first, last]
  void rate_form_points(std::size_t i);  // refs_ of HCS i in the rate form (after any feasible-reference fit,
                                         // which is physical)
  void store_references(std::size_t i, std::int64_t first, std::int64_t count, std::int64_t refs_first,
                        ProgramPlan::Chunk& out) const;
  void store_hold(std::size_t i, const RefPoint& final_point, std::vector<double>& hold_uff,
                  std::vector<double>& hold_ref_mm) const;

  std::vector<model::HcsParameters> hcs_;
  ControllerConfig config_;
  PlanInput input_;
  Horizon horizon_;
  const model::RegulationReference* regulation_ = nullptr;
  DesignMatrix f_;
  std::vector<CellModel> cells_;
  // Samples [window_first_, window_first_ + window size) of the reference as planned, and as sampled (mm).
  std::int64_t window_first_ = 0;
  std::vector<model::ReferenceSample> window_;  // [sample][hcs]
  std::vector<double> window_sampled_mm_;       // [sample][hcs]
  std::vector<model::ReferenceSample> buffer_;
  std::vector<RefPoint> refs_;
  FeasibleReferences feasible_;
};

}  // namespace rispa::control
