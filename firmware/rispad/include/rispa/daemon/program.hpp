#pragma once
// A motility program ready for the control thread: its reference and the Riccati table (plan)
// built for it. Built on a non-RT thread (it allocates and takes milliseconds), handed to the
// control thread by pointer, never modified afterwards (a long plan fills its ring of chunks on its own
// builder thread), and freed on a non-RT thread (which stops that thread).

#include <cstddef>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "rispa/control/program_plan.hpp"
#include "rispa/daemon/configuration.hpp"
#include "rispa/daemon/identification_run.hpp"
#include "rispa/model/reference.hpp"
#include "rispa/model/reference_stream.hpp"

namespace rispa::daemon {

struct Program {
  ProgramSpec spec;
  // Null for a trajectory: its file is streamed by the plan's builder, and the control thread shows the
  // reference the plan sampled (ProgramPlan::sampled_reference_mm).
  std::shared_ptr<const model::Reference> reference;
  std::shared_ptr<const control::ProgramPlan> plan;
  // An identify program: the open-loop commands that replace the controller's (the plan is a rest plan the
  // estimator arms on; the controller is not run).
  std::shared_ptr<const IdentificationRun> identification;
  double end_s = std::numeric_limits<double>::infinity();  // the program ends at t >= end_s
  // After the end with on_end = hold: a periodic program switches to a constant reference at its
  // last value (precomputed here); the others keep their own plan, which holds its final reference.
  std::shared_ptr<const model::Reference> hold_reference;
  std::shared_ptr<const control::ProgramPlan> hold_plan;
  // Taken over while running: `stop` enters hold with this program; otherwise it runs (bumpless).
  bool enter_hold = false;
  // Protocol phases (protocol_runner.hpp); the defaults are a program that takes over at once.
  int64_t start_period = 0;  // taken at the first loop period index >= this (a phase switch at its sample)
  double start_t_s = 0.0;    // program time it starts at: a resumed phase continues where it paused
  uint16_t phase = 0;        // the protocol phase it runs (1-based; 0: none), the telemetry `phase` column
  uint32_t id = 0;           // published when it starts running, so the runner sees which phase runs
  bool vented = false;       // a rest phase: state running, valve_enable low, 0 kPa, the controller disarmed
  bool rearm = false;        // restart the estimator at the measured state when it takes over
  // A protocol's next phase is due this many periods after it starts (-1: none): virtual time waits there
  // for it rather than run past while it is still being built.
  int64_t successor_after_periods = -1;

  [[nodiscard]] bool holds_at_end() const noexcept { return spec.on_end == ProgramEnd::hold; }
};

// A program key whose value breaks a rule, and how ("100 mm is beyond the stroke (0..20 mm)").
struct ProgramKeyProblem {
  std::string key;  // a key of [program] ("target_mm")
  std::string message;
};

// The stroke rule (rispa/model/stroke.hpp) applied to positions in mm, one per HCS or one for every HCS: why
// the first HCS outside its stroke is outside it ("HCS 3: 25 mm is beyond the stroke (0..20 mm)", naming the
// HCS only when the positions or the strokes differ); empty when every position is within its stroke.
[[nodiscard]] std::optional<std::string> outside_stroke(std::span<const double> z_mm,
                                                        const model::RingParameters& model);

// The wave's amplitude: amplitude_mm, or from occlusion_pct: peak = occlusion_pct / 100 * a0 (the ring's
// inner radius, [model] inner_radius_m of the first HCS), amplitude = peak - offset_mm.
[[nodiscard]] double peristalsis_amplitude_mm(const ProgramSpec& spec, const model::RingParameters& model);

// The stroke rule applied to what a program spec defines: regulation targets, the
// peristalsis wave (offset_mm .. offset_mm + amplitude_mm on every HCS), a preset's depth. A trajectory
// file's values are checked as it loads; `stream` holds where the ring is and streamed set-points are checked
// as they arrive. Empty when the whole reference lies within the stroke of every HCS of `model`.
[[nodiscard]] std::optional<ProgramKeyProblem> stroke_problem(const ProgramSpec& spec,
                                                              const model::RingParameters& model);

class ProgramBuilder {
 public:
  explicit ProgramBuilder(const Configuration& configuration);

  // Throws std::runtime_error (or model's TrajectoryError) with one line naming the problem: "program.<key>:
  // ..." for a reference beyond the stroke (stroke_problem()) or a periodic table larger than the limit
  // (plan_size_problem()). A trajectory file is checked whole, then streamed.
  // `start_mm`: where the HCS are now (a regulation starts there).
  [[nodiscard]] std::unique_ptr<Program> build(const ProgramSpec& spec,
                                               std::span<const double> start_mm) const;
  // Checks what the program needs besides building the controller's plan (the stroke, a trajectory file,
  // the plan's size): what `rispad --check-config` and `--program` run. Throws like build(). Returns the
  // reference's own duration (infinite for periodic ones), which a protocol's `until = "end"` takes.
  [[nodiscard]] double validate(const ProgramSpec& spec) const;
  // Empty when the controller's plan for `reference` fits ProgramPlan::kMaxTableEntries, else why not (the
  // sample count against the limit, one line). Only a periodic program's table (start-up plus one period) has
  // a size; the others are planned in chunks whatever their length.
  [[nodiscard]] std::optional<std::string> plan_size_problem(const model::Reference& reference) const;
  // The same for `spec` started from rest, named by the [program] key that sets how long the program is
  // (a trajectory has no size problem; its file is read by validate()).
  [[nodiscard]] std::optional<ProgramKeyProblem> plan_size_problem(const ProgramSpec& spec) const;
  // Where `program` (built by build()) asks the ring to be at its time t_s, in mm per HCS: what a protocol's
  // next phase starts from. A trajectory, whose plan streams its file, reads the file again up to t_s (off
  // the control thread; a pass over the file).
  [[nodiscard]] std::vector<double> reference_mm_at(const Program& program, double t_s) const;
  // A transition from `from_mm` to `to_mm` in `time_s`, then held: `rispactl stop` (to = from) and
  // streamed set-points.
  [[nodiscard]] std::unique_ptr<Program> transition(std::span<const double> from_mm,
                                                    std::span<const double> to_mm, double time_s,
                                                    ProgramKind kind) const;

 private:
  // Every kind but a trajectory (open_trajectory()).
  [[nodiscard]] std::shared_ptr<const model::Reference> make_reference(
      const ProgramSpec& spec, std::span<const double> start_mm) const;
  // make_reference() after the stroke rule, then the plan size checked.
  [[nodiscard]] std::shared_ptr<const model::Reference> checked_reference(
      const ProgramSpec& spec, std::span<const double> start_mm) const;
  // The trajectory file checked whole (throws TrajectoryError), ready to stream.
  [[nodiscard]] std::unique_ptr<model::TrajectoryStream> open_trajectory(const ProgramSpec& spec) const;
  [[nodiscard]] std::shared_ptr<const control::ProgramPlan> make_plan(
      std::shared_ptr<const model::Reference> reference) const;
  [[nodiscard]] std::shared_ptr<const control::ProgramPlan> make_plan(
      std::unique_ptr<model::TrajectoryStream> stream) const;
  [[nodiscard]] static control::PlanOptions plan_options();
  // The model new plans are built from (Configuration::model_in_use).
  [[nodiscard]] std::shared_ptr<const model::RingParameters> model_in_use() const;
  [[nodiscard]] std::shared_ptr<const IdentificationRun> identification_run(const ProgramSpec& spec) const;
  [[nodiscard]] model::FileLimits trajectory_limits() const;

  const Configuration* configuration_;
};

}  // namespace rispa::daemon
