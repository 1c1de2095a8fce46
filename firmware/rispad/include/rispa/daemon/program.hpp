#pragma once
// A motility program ready for the control thread: its reference and the Riccati table (plan)
// built for it. Built on a non-RT thread (it allocates and takes milliseconds), handed to the
// control thread by pointer, never modified afterwards, and freed on a non-RT thread.

#include <cstddef>
#include <limits>
#include <memory>
#include <span>
#include <string>

#include "rispa/control/program_plan.hpp"
#include "rispa/daemon/configuration.hpp"
#include "rispa/model/reference.hpp"

namespace rispa::daemon {

struct Program {
  ProgramSpec spec;
  std::unique_ptr<const model::Reference> reference;
  std::shared_ptr<const control::ProgramPlan> plan;
  double end_s = std::numeric_limits<double>::infinity();  // the program ends at t >= end_s
  // After the end with on_end = hold: a periodic program switches to a constant reference at its
  // last value (precomputed here); the others keep their own plan, which holds its final reference.
  std::unique_ptr<const model::Reference> hold_reference;
  std::shared_ptr<const control::ProgramPlan> hold_plan;
  // Taken over while running: `stop` enters hold with this program; otherwise it runs (bumpless).
  bool enter_hold = false;

  [[nodiscard]] bool holds_at_end() const noexcept { return spec.on_end == ProgramEnd::hold; }
};

class ProgramBuilder {
 public:
  explicit ProgramBuilder(const Configuration& configuration);

  // Throws std::runtime_error (or model's TrajectoryError) with one line naming the problem.
  // `start_mm`: where the HCS are now (a regulation starts there).
  [[nodiscard]] std::unique_ptr<Program> build(const ProgramSpec& spec, std::span<const double> start_mm) const;
  // Checks what the program needs besides the controller's plan (a trajectory file, a preset):
  // what `rispad --check-config` runs. Throws like build().
  void validate(const ProgramSpec& spec) const;
  // A transition from `from_mm` to `to_mm` in `time_s`, then held: `rispactl stop` (to = from) and
  // streamed set-points.
  [[nodiscard]] std::unique_ptr<Program> transition(std::span<const double> from_mm, std::span<const double> to_mm,
                                                    double time_s, ProgramKind kind) const;

 private:
  [[nodiscard]] std::unique_ptr<const model::Reference> make_reference(const ProgramSpec& spec,
                                                                       std::span<const double> start_mm) const;
  [[nodiscard]] std::shared_ptr<const control::ProgramPlan> make_plan(const model::Reference& reference) const;
  [[nodiscard]] model::FileLimits trajectory_limits() const;

  const Configuration* configuration_;
};

}  // namespace rispa::daemon
